"""Parametric-instability chart of a study: the largest Floquet multiplier of its (linearised)
periodic orbit over input speed and mesh damping ratio.

The mesh stiffness varies with the mesh period T_m, so the linear system is a parametrically
excited one (a Hill / Mathieu system): its orbit loses stability in tongues around
f_m = 2 f_n / k, k = 1, 2, ..., of each mode n the mesh strains, which damping narrows and
closes (Nayfeh & Mook 1979, *Nonlinear Oscillations*, §5.4; Kahraman & Singh 1991, J. Sound Vib.
146, "Interactions between time-varying mesh stiffness and clearance non-linearities in a geared
system"). The map is of the drive-flank (linear) model, contact held: for the contact models it
says where the contact-held orbit exists as a stable state. Each point is the spectral radius
per mesh period, rho = max |mu|^(1 / mesh periods of the excitation period), comparable across
healthy and faulty studies.
"""
import math

import numpy as np

from gearfault.engine import dynamics, tvms

#: Speeds of the default chart: f_m from FROM to TO times the mesh mode's natural frequency.
FROM, TO, SPEEDS = 0.15, 2.4, 64
#: Damping ratios of the default chart (the study's own is added).
RATIOS = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1)


def mesh_mode_Hz(study):
    """Natural frequency (Hz) of the undamped mode that strains the mesh most at the mean mesh
    stiffness: the eigenvector phi of K_mean phi = w^2 M phi with the largest share of mesh
    strain energy, k_mean (g . phi)^2 / phi^T K_mean phi."""
    sysm = dynamics.system(study)
    k_mean = tvms.summary(study)["mean_N_per_m"]
    K = sysm.K0 + k_mean * np.outer(sysm.g, sysm.g)
    w2, phi = np.linalg.eig(np.linalg.solve(sysm.M, K))
    w2, phi = w2.real, phi.real
    energy = np.einsum("ij,ik,kj->j", phi, K, phi)
    share = np.divide(k_mean * (sysm.g @ phi) ** 2, energy, out=np.zeros_like(energy), where=energy > 0)
    return math.sqrt(max(w2[int(np.argmax(share))], 0.0)) / (2 * math.pi)


def default_grid(study):
    """(input speeds Hz, damping ratios) of the default chart: SPEEDS speeds putting f_m from
    FROM to TO times the mesh mode, widened to hold half to 1.5 times the study's own speed
    (bounded to dynamics.input_speed_Hz's range), and RATIOS with the study's own damping ratio."""
    z = study.driving_teeth
    f_n, f_op = mesh_mode_Hz(study), study["dynamics.input_speed_Hz"]
    low, high = min(FROM * f_n / z, 0.5 * f_op), max(TO * f_n / z, 1.5 * f_op)
    speeds = np.clip(np.linspace(low, high, SPEEDS), 0.01, 1000.0)
    return speeds, np.unique(np.append(RATIOS, study["dynamics.mesh_damping_ratio"]))


def chart(study, speeds_Hz=None, damping_ratios=None, progress=None):
    """{"speed_Hz", "mesh_Hz", "damping_ratio", "spectral_radius" (ratios x speeds, per mesh
    period), "unstable" (the same, rho >= 1), "mesh_mode_Hz", "operating_speed_Hz",
    "operating_damping_ratio"} of the study with drive-flank (linear) contact and the automatic
    step (dynamics.steps_per_mesh_period = 0: enough steps for the fastest mode at every speed)."""
    linear = study.with_values({"dynamics.contact": "linear", "dynamics.steps_per_mesh_period": 0})
    default_speeds, default_ratios = default_grid(linear)
    speeds = default_speeds if speeds_Hz is None else np.asarray(speeds_Hz, dtype=float)
    ratios = default_ratios if damping_ratios is None else np.asarray(damping_ratios, dtype=float)
    rho = np.empty((ratios.size, speeds.size))
    for i, zeta in enumerate(ratios):
        for j, f in enumerate(speeds):
            st = linear.with_values({"dynamics.input_speed_Hz": float(f), "dynamics.mesh_damping_ratio": float(zeta)})
            ss = dynamics.steady_state(st)
            periods = ss.period_steps / dynamics.timing(st)["steps_per_mesh"]
            rho[i, j] = ss.spectral_radius ** (1.0 / periods)
        if progress:
            progress(f"damping ratio {zeta:g}: {i + 1} of {ratios.size}")
    z = study.driving_teeth
    return {"speed_Hz": speeds.tolist(), "mesh_Hz": (speeds * z).tolist(), "damping_ratio": ratios.tolist(),
            "spectral_radius": rho.tolist(), "unstable": (rho >= 1.0).tolist(), "mesh_mode_Hz": mesh_mode_Hz(linear),
            "operating_speed_Hz": study["dynamics.input_speed_Hz"],
            "operating_damping_ratio": study["dynamics.mesh_damping_ratio"]}
