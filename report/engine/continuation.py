"""Frequency response from periodic steady states, continued along the input speed.

The linear model's orbit is unique at every speed (engine/periodic.linear_orbit). A contact
model can have several orbits, or none that is stable, at one speed; a physical run-up follows
the orbit it is on until that branch ends or loses stability, and then the motion jumps. The
sweep here does the same (natural-parameter continuation with jumps; Nayfeh & Balachandran
1995, "Applied Nonlinear Dynamics", ch. 6): each speed's orbit is shot from the previous
speed's, and where that fails the drive-flank orbit or a marched motion is tried.
"""
import numpy as np

from gearfault.engine import dynamics

#: Excitation periods marched from the previous orbit when neither continuation nor the orbit
#: from the drive-flank solution gives a stable orbit (the motion's jump, simulated).
JUMP_PERIODS = 200

#: The response's columns per way, with their unit suffix.
COLUMNS = (("rms_dte", "_m"), ("max_mesh_force", "_N"), ("separations", ""), ("largest_multiplier", ""),
           ("state", ""))


def continued_orbit(study, previous):
    """(orbit, state of motion) at the study's speed, continued from ``previous`` (the state of
    motion at phase 0 at the previous speed, or None): the linear model's unique orbit; for a
    contact model the orbit shot from ``previous``; where that fails or is unstable (the branch
    ends: the motion jumps), the orbit shot from the drive-flank solution, and if that is not
    stable either, the orbit shot from where JUMP_PERIODS periods of motion from ``previous``
    lead. The state of motion passed on is the stable orbit's start, else that marched state
    (the motion a physical sweep carries on), else None."""
    if study["dynamics.contact"] == "linear":
        return dynamics.steady_state(study), None
    ss = dynamics.steady_state(study, previous)
    if ss.stable:
        return ss, ss.x0
    if previous is None:
        return ss, None
    alternative = dynamics.steady_state(study)
    if alternative.stable:
        return alternative, alternative.x0
    t = dynamics.timing(study)
    duration = max(t["fault_revolution_s"], JUMP_PERIODS * ss.period_steps * t["dt_s"])
    moved = dynamics.simulate(study, duration, x0=previous).final_state
    marched = dynamics.steady_state(study, moved)
    return marched, (marched.x0 if marched.stable else moved)


def response(study, speeds_Hz, revolutions, progress=None):
    """The response of the study at ``speeds_Hz`` (increasing), swept up and then down (api.response
    documents the returned lists): per speed and way, on the stable orbit over ``revolutions``
    revolutions of the faulty member, the rms dynamic transmission error about its mean
    sqrt(mean((delta - mean delta)^2)) with delta = g . q, the peak mesh force and the
    separations, with the largest Floquet multiplier and the orbit's state; None where there is
    no stable periodic orbit."""
    out = {"speed_Hz": list(speeds_Hz), "contact": study["dynamics.contact"]}
    orbit = None
    for way, order in (("up", speeds_Hz), ("down", speeds_Hz[::-1])):
        rows = []
        for i, f in enumerate(order):
            st = study.with_values({"dynamics.input_speed_Hz": float(f)})
            ss, orbit = continued_orbit(st, orbit)
            if ss.stable:
                r = dynamics.simulate(st, revolutions * dynamics.timing(st)["fault_revolution_s"], x0=ss.x0)
                rows.append((float(np.std(r.deflection)), r.max_mesh_force_N, r.separations, ss.spectral_radius, "stable"))
            else:
                rows.append((None, None, None, ss.spectral_radius if ss.converged else None,
                             "unstable" if ss.converged else "no periodic orbit"))
            if progress:
                progress(f"{way} {i + 1}/{len(order)}: {f:.4g} Hz, {dynamics.describe_stability(ss)}")
        rows = rows if way == "up" else rows[::-1]
        for (name, unit), values in zip(COLUMNS, zip(*rows)):
            out[f"{name}_{way}{unit}"] = list(values)
    out["static_mesh_force_N"] = study.line_of_action_load()
    return out
