"""Time-varying mesh stiffness of a study: curves, zones, summary values and the model
options used, from the generated ``mesh_stiffness`` function.

Angles are rotations of the driving member (rad inside), measured from the instant a tooth
pair engages (the start of a double-contact zone), as the thesis measures Q and P.
"""
import functools
import math
import warnings

import numpy as np

from gearfault import generated
from gearfault.engine import faults, iso6336, loaded_contact
from gearfault.engine.keys import KEYS

OUTPUTS = generated.spec("mesh_stiffness")["outputs"]
FAULTY_OUTPUTS = generated.spec("faulty_mesh_stiffness")["outputs"]


class SainsotRangeWarning(UserWarning):
    """The Sainsot fillet-foundation fit is used outside the domain it was fitted on."""


def revolution_angles(points):
    """``points`` evenly spaced driving-member angles over one revolution, [0, 2 pi)."""
    if int(points) != points or points < 1:
        raise ValueError(f"--points = {points}: must be an integer >= 1")
    return np.linspace(0.0, 2 * math.pi, int(points), endpoint=False)


def evaluation_angles_deg(study):
    """Healthy evaluation angles (deg): ``evaluation.angles_deg``, or the middle of the double
    zone [0, d] and of the single zone [d, T] of the first mesh period."""
    if study["evaluation.angles_deg"]:
        return list(study["evaluation.angles_deg"])
    d, T = study.geometry["double_zone_angle"], study.geometry["mesh_period"]
    return [math.degrees(d / 2), math.degrees((d + T) / 2)]


def fault_angles_deg(study):
    """Angles (deg) at which a faulty pair is tabulated: ``evaluation.fault_angles_deg``, or the
    middle of the faulty tooth's single zone [d, T] and of the double zone [T, T + d] in which
    it is the leaving pair (tooth 0 of the fault member engages at 0)."""
    if study["evaluation.fault_angles_deg"]:
        return list(study["evaluation.fault_angles_deg"])
    d, T = study.geometry["double_zone_angle"], study.geometry["mesh_period"]
    return [math.degrees((d + T) / 2), math.degrees(T + d / 2)]


def check_foundation_domain(study):
    """Warn where h_f = r_f/r_int or theta_f is outside the Sainsot fit (1.4..7, 0.01..0.12 rad)."""
    (hlo, hhi), (tlo, thi) = (generated.MANIFEST["sainsot_validity"][k] for k in ("h_f", "theta_f"))
    messages = []
    for member, i in (("pinion", 1), ("gear", 2)):
        h = study.geometry[f"root_radius{i}"] / (study[f"{member}.hub_bore_radius_mm"] * 1e-3)
        t = study.geometry[f"theta_f{i}"]
        if h > hhi:
            messages.append(f"{member}: h_f = r_f/r_int = {h:.3f} above {hhi}, evaluated at {hhi} (the bore no longer matters)")
        elif h < hlo:
            messages.append(f"{member}: h_f = r_f/r_int = {h:.3f} outside [{hlo}, {hhi}]")
        if not tlo <= t <= thi:
            messages.append(f"{member}: theta_f = {t:.4f} rad outside [{tlo}, {thi}]")
    if messages:
        warnings.warn("Sainsot fillet-foundation fit extrapolated: " + "; ".join(messages), SainsotRangeWarning, stacklevel=2)
    return messages


def fault_in_mesh(study, angles_rad):
    """Angles whose mesh cycle may involve the faulty tooth (tooth 0 of the fault member, which
    engages at theta = 0): cycles n with n = 0 or n = 1 modulo its tooth count. The generated
    function decides exactly; this superset only spares the fault computation elsewhere."""
    period = study.geometry["mesh_period"]
    z_f = study.fault_teeth
    cycle = np.floor(np.asarray(angles_rad) / period + 1e-9)
    index = cycle - z_f * np.floor(cycle / z_f)
    return (index < 0.5) | (np.abs(index - 1) < 0.5)


def mesh_stiffness(study, angles_rad):
    """All outputs of the generated mesh function at the given driving-member angles: a dict of
    arrays keyed by output name (SI). With model.contact_extent = extended or a tip relief, the
    load sharing of engine.loaded_contact over the generated pair compliances."""
    theta = np.asarray(angles_rad, dtype=float)
    if loaded_contact.active(study):
        result = loaded_contact.mesh_stiffness(study, theta, generated_mesh)
    else:
        result = generated_mesh(study, theta)
    bad = ~np.isfinite(result["stiffness"]) | (result["stiffness"] <= 0)
    if bad.any():
        raise ArithmeticError(f"mesh stiffness not finite/positive at {bad.sum()} angles "
                              f"(first at {math.degrees(theta[bad][0]):.4f} deg); "
                              "the pair geometry is outside the model's range")
    return result


def generated_mesh(study, theta):
    """The generated mesh function's outputs at the angles theta (rad). With a fault, the
    faulty-tooth function runs only where the faulty tooth can be in mesh (``fault_in_mesh``),
    the healthy one elsewhere. Evaluations of up to CACHED_ANGLES angles are kept per process,
    keyed by everything the generated functions receive (``_outputs``): a report asks for the
    same curve of a case many times (tables, figures, the dynamics at every speed)."""
    theta = np.ascontiguousarray(theta, dtype=float)
    healthy = study.mesh_parameters()
    if not study.fault.any:
        near, faulty, width = np.zeros(theta.size, bool), None, 0.0
    else:
        near, width = fault_in_mesh(study, theta), study["pair.face_width_mm"] * 1e-3
        faulty = faults.faulty_parameters(study, study.fault).tobytes()
    args = (theta.tobytes(), near.tobytes(), healthy.tobytes(), faulty, width)
    out = _outputs(*args) if theta.size <= CACHED_ANGLES else _outputs.__wrapped__(*args)
    return {name: out[:, i].copy() for i, name in enumerate(OUTPUTS if faulty is None else FAULTY_OUTPUTS)}


#: Largest evaluation (angles) kept by ``_outputs``, and how many are kept (at most 60 MB).
CACHED_ANGLES, CACHED_EVALUATIONS = 8192, 32


@functools.lru_cache(maxsize=CACHED_EVALUATIONS)
def _outputs(theta, near, healthy, faulty, width):
    """(angles, outputs) array of the generated mesh functions: ``mesh_stiffness`` at the angles
    not ``near`` the faulty tooth, ``faulty_mesh_stiffness`` (parameters ``faulty``; None: no
    fault) at the others (arguments as bytes, hashable)."""
    theta, near, healthy = np.frombuffer(theta), np.frombuffer(near, bool), np.frombuffer(healthy)
    if faulty is None:
        out = generated.evaluate("mesh_stiffness", theta, healthy)
    else:
        names = FAULTY_OUTPUTS
        out = np.empty((theta.size, len(names)))
        out[~near, :len(OUTPUTS)] = generated.evaluate("mesh_stiffness", theta[~near], healthy)
        extra = {"fault_in_pair1": 0.0, "fault_in_pair2": 0.0, "contact_width_pair1": width, "contact_width_pair2": width}
        out[~near, len(OUTPUTS):] = [extra[n] for n in names[len(OUTPUTS):]]
        out[near] = generated.evaluate("faulty_mesh_stiffness", theta[near], np.frombuffer(faulty))
    out.flags.writeable = False
    return out


def zones(study):
    """Mesh period and double-zone length in driving-member rotation (rad)."""
    g = study.geometry
    return {"mesh_period_rad": g["mesh_period"], "double_zone_rad": g["double_zone_angle"],
            "single_zone_rad": g["mesh_period"] - g["double_zone_angle"], "contact_ratio": g["contact_ratio"]}


def summary(study, samples=720):
    """Mean, extremes and zone means of the TVMS over one mesh period (healthy) or over one
    revolution of the faulty member (``samples`` per mesh period), and ISO 6336-1 c', c_ga and
    the main resonance n_E1 at the study's input speed."""
    z = zones(study)
    periods = 1
    if study.fault.any:
        periods = study.fault_teeth
    theta = (np.arange(samples * periods) + 0.5) * z["mesh_period_rad"] / samples
    r = mesh_stiffness(study, theta)
    k, double = r["stiffness"], r["double_contact"] > 0.5
    v = study.values
    iso = iso6336.stiffness(
        v["pinion.teeth"], v["gear.teeth"], v["pair.face_width_mm"] * 1e-3, math.radians(v["pair.pressure_angle_deg"]),
        v["pair.addendum_coefficient"] + v["pair.clearance_coefficient"], z["contact_ratio"],
        study.line_of_action_load() * math.cos(math.radians(v["pair.pressure_angle_deg"])))
    iso.update(_resonance(study, iso))
    return {
        "mean_N_per_m": float(k.mean()), "min_N_per_m": float(k.min()), "max_N_per_m": float(k.max()),
        "single_zone_mean_N_per_m": float(k[~double].mean()), "double_zone_mean_N_per_m": float(k[double].mean()),
        "iso6336": iso,
    }


def _resonance(study, iso):
    """ISO 6336-1 main resonance of the study's pair (``iso6336.resonance``) at its input speed:
    ISO's pinion 1 is the member with fewer teeth, d_m1 = r_tip + r_root of it."""
    geo, v = study.geometry, study.values
    one = 1 if v["pinion.teeth"] <= v["gear.teeth"] else 2
    z1, z2 = sorted((v["pinion.teeth"], v["gear.teeth"]))
    z_drive = study.driving_teeth
    return iso6336.resonance(z1, z2, geo[f"tip_radius{one}"] + geo[f"root_radius{one}"], 2 * geo[f"base_radius{one}"],
                             v["material.density_kg_m3"], v["pair.face_width_mm"] * 1e-3,
                             v["dynamics.input_speed_Hz"] * z_drive / z1, iso)


def lambda_origin(study):
    """Where the lambda in force comes from, in words (a fitted value says so)."""
    if study["model.lambda_source"] == "fem":
        return "implied by the 2-D FEM coupling of two teeth (model.lambda_source = fem)"
    return study["model.lambda_origin"] or ("classical (no correction)" if study["model.lambda"] == 1.0 else "given value")


#: Keys that choose the model besides the ``model.*`` ones.
MODEL_KEYS_BESIDES = ("pair.driving", "pair.cutter_tip_radius_coefficient")


def options_in_force(study):
    """Every model option in force, in key-table order: key, value (lambda as used, also when it
    comes from the FEM), meaning and source, both taken from keys.KEYS."""
    rows = []
    for name, key in KEYS.items():
        if name.startswith("model.") or name in MODEL_KEYS_BESIDES:
            value = study.fillet_lambda() if name == "model.lambda" else study.values[name]
            rows.append({"key": name, "value": value, "meaning": key.doc, "source": key.source})
    return rows


def model_options(study):
    """The modelling choices in force, for JSON output and reports: the main ones by short name
    and every one of them with its source (``in_force``, options_in_force)."""
    v = study.values
    return {
        "driving": v["pair.driving"], "hertz": v["model.hertz"], "fillet_uf": v["model.fillet_uf"],
        "fillet_foundation": v["model.fillet_foundation"], "root": v["model.root"],
        "plane": v["model.plane"], "lambda": study.fillet_lambda(), "lambda_source": v["model.lambda_source"],
        "lambda_origin": lambda_origin(study),
        "cutter_tip_radius_coefficient": v["pair.cutter_tip_radius_coefficient"],
        "line_of_action_load_N": study.line_of_action_load(),
        "angle_origin": "driving-member rotation from the engagement of a tooth pair (start of a double zone)",
        "quadrature": generated.MANIFEST["quadrature"], "source_hash": generated.SOURCE_HASH,
        "in_force": options_in_force(study),
    }
