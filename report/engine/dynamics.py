"""8-DOF gear-rotor response of a study (thesis §5): matrices from the generated Lagrange
equations (derive/dynamics.py), the study's TVMS as k_m(t) at fixed input speed, and exact
zero-order-hold stepping in generated C.

Per step of dt = T_mesh / N the mesh stiffness is held at its value at the step's midpoint
angle, so each step is the exact solution of an LTI system: x_{n+1} = e^{A_j dt} x_n + gamma_j
(the augmented-matrix exponential; unconditionally stable, which the printed shaft damping
c_s = 5e5, a 1e9 1/s pole, demands). Only the distinct steps of
one revolution of the faulty member are tabulated. Coordinates are perturbations of the rigid
rotation at the input speed (the rigid mode carries no mesh deflection and, with balanced
torques T_m = F R_1, T_b = F R_2, no load).

Contact (dynamics.contact): linear keeps k_m in every step (the mesh can pull); separation and
backlash are piecewise linear in the deflection delta = g . q (Kahraman & Singh 1990): drive
flank for delta >= 0 (force k_m delta + c_m delta'), no mesh force for -b < delta < 0, back flank
for delta <= -b (force k_b (delta + b) + c_b delta'; separation: b = inf). The state is decided on
delta alone, so the damping term can pull slightly just before a separation. Approximation for
the back flank: it meshes with the study's TVMS (fault included) half a mesh period later,
k_b(theta) = k_m(theta + T_mesh / 2), the phase of the reverse flanks of teeth whose thickness is
half the pitch; the reverse flanks' own TVMS is not computed. Each state has its exact-step
tables; a step that ends in another state is redone in binary sub-steps (tables over dt / 2^l,
l < LEVELS), so each switch is located within dt / 2^(LEVELS-1) and the energy error per switch is
at most 1/2 k (delta' dt / 2^(LEVELS-1))^2; a contact episode shorter than the sub-step that
spans it is missed.

Transmission errors (errors.*, engine/errors.py): the mesh spring and damper see delta - e
(derive/dynamics.py), e(t) taken linear within each step between its values at the step's ends
(first-order hold; for smooth e the interpolation error is at most dt^2/8 max|e''|, and a jump of
e at a change of the pairs in contact is spread over one step, as the held k_m is). The force
k_j (e_n + r tau) + c_j r is stepped exactly (``error_tables``); e is evaluated per step on the
fly, so the hunting period z_1 z_2 / gcd mesh periods costs no tables. In the contact models the
state is decided on delta - e; the back flank sees the drive flank's error (an approximation).

The small dense linear algebra runs on one BLAS thread (``blas.one_blas_thread``): OpenBLAS
threads on 17x17 matrices only cost CPU. The tables of a study (keyed by all its values) and its short
responses are kept for the process, so the report and sweeps never rebuild them. Records are
stepped in chunks of whole revolutions; beyond ``KEEP_STEPS`` they are only streamed to
``on_chunk`` (bounded memory).
"""
import json
import math
import warnings
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import null_space

from gearfault import generated
from gearfault.engine import errors, faults, friction, periodic, tvms
from gearfault.engine.blas import one_blas_thread
from gearfault.engine.exponential import expm
from gearfault.engine.keys import StudyError

#: Parameter sets (Table 6). table6: as printed (the 48T, driving, with m = 2.88 kg and
#: I = 4.3659e-4; the 19T with 0.96 kg and 8.3602e-4; k_r 6.56e7, c_r 1.8e5, c_s 5e5 read as
#: N m s/rad). corrected: inertias consistent with the masses and radii (I_48T = 8.3602e-3,
#: I_19T = 4.3659e-4), k_r = 6.56e8 and c_r = 1.8e3 of the lineage (Mohammed 2015, Meng 2020),
#: a light shaft damping 0.05 N m s/rad.
PRESETS = {
    "table6": dict(m_driving=2.88, I_driving=4.3659e-4, m_driven=0.96, I_driven=8.3602e-4, I_m=0.0021, I_b=0.0105,
                   k_r=6.56e7, c_r=1.8e5, k_s=4.4e4, c_s=5.0e5),
    "corrected": dict(m_driving=2.88, I_driving=8.3602e-3, m_driven=0.96, I_driven=4.3659e-4, I_m=0.0021, I_b=0.0105,
                      k_r=6.56e8, c_r=1.8e3, k_s=4.4e4, c_s=0.05),
}
#: Why the corrected preset differs from the printed Table 6, per parameter.
CORRECTIONS = {
    "I_driving": "the printed I₁ = 4.3659×10⁻⁴ is ½ · 0.96 kg · r² of the 19T: it belongs to the 19T, not to the 2.88 kg gear",
    "I_driven": "the printed I₂ = 8.3602×10⁻⁴ is a ×10 misprint of ½ · 2.88 kg · r² of the 48T = 8.3613×10⁻³",
    "k_r": "6.56×10⁸ N/m in Wu 2008, Mohammed 2015 and later replications",
    "c_r": "1.8×10⁵ gives a damping ratio of 3.6–11 (over-damped); 1.8×10³ in later replications",
    "c_s": "the printed 5×10⁵ “N·s/m” is 6×10⁴ times critical read as N·m·s/rad; the lineage uses a light value",
}
OVERRIDES = {"m_driving": "dynamics.driving_mass_kg", "I_driving": "dynamics.driving_inertia_kgm2",
             "m_driven": "dynamics.driven_mass_kg", "I_driven": "dynamics.driven_inertia_kgm2",
             "I_m": "dynamics.motor_inertia_kgm2", "I_b": "dynamics.load_inertia_kgm2",
             "k_r": "dynamics.bearing_stiffness_N_per_m", "c_r": "dynamics.bearing_damping_Ns_per_m",
             "k_s": "dynamics.shaft_stiffness_Nm_per_rad", "c_s": "dynamics.shaft_damping_Nms_per_rad"}
DOFS = ("x1", "y1", "theta_m", "theta_1", "x2", "y2", "theta_2", "theta_b")
#: Recorded rows: the output DOF's displacement, velocity, acceleration; the mesh deflection
#: g . q (the dynamic transmission error along the line of action); the mesh force; the
#: acceleration of the output DOF's gear centre along and across the line of action.
OUTPUT_ROWS = ("displacement", "velocity", "acceleration", "deflection", "mesh_force", "acceleration_along",
               "acceleration_across")
#: Binary sub-step levels of the contact tables: a switch is located within dt / 2^(LEVELS - 1).
LEVELS = 9


#: Bearings, shafts, motor and load of the geometry preset (the lineage's values).
LINEAGE = dict(I_m=0.0021, I_b=0.0105, k_r=6.56e8, c_r=1.8e3, k_s=4.4e4, c_s=0.05)


def body(study, member):
    """(mass kg, polar inertia kg m^2) of a gear body as a disc of the face width from the hub
    bore to the pitch circle: m = rho pi (r_p^2 - r_i^2) L, I = m (r_p^2 + r_i^2) / 2."""
    r_p = study["pair.module_mm"] * study[f"{member}.teeth"] / 2 * 1e-3
    r_i = study[f"{member}.hub_bore_radius_mm"] * 1e-3
    m = study["material.density_kg_m3"] * math.pi * (r_p ** 2 - r_i ** 2) * study["pair.face_width_mm"] * 1e-3
    return m, m * (r_p ** 2 + r_i ** 2) / 2


def preset(study):
    """The parameter set of ``dynamics.preset`` for this study (SI)."""
    name = study["dynamics.preset"]
    if name != "geometry":
        return dict(PRESETS[name])
    drive, driven = ("gear", "pinion") if study["pair.driving"] == "gear" else ("pinion", "gear")
    (m1, i1), (m2, i2) = body(study, drive), body(study, driven)
    return dict(m_driving=m1, I_driving=i1, m_driven=m2, I_driven=i2, **LINEAGE)


def parameters(study):
    """The preset with the study's explicit overrides (0 = keep the preset's value)."""
    p = preset(study)
    for name, key in OVERRIDES.items():
        if study[key] != 0.0:
            p[name] = study[key]
    return p


@dataclass
class System:
    """Matrices (SI) of M q'' + (C0 + c_m g g^T) q' + (K0 + k_m g g^T) q = F + (k_m e + c_m e') Fe."""
    M: np.ndarray
    K0: np.ndarray
    C0: np.ndarray
    g: np.ndarray
    F: np.ndarray
    Fe: np.ndarray = None       # the direction of the error force (None: a system without errors)


def system(study):
    """Generated Lagrange matrices for the study: member 1 = the driving member."""
    p = parameters(study)
    geo = study.geometry
    drv, dvn = (2, 1) if study["pair.driving"] == "gear" else (1, 2)
    F = study.line_of_action_load()
    R1, R2 = geo[f"base_radius{drv}"], geo[f"base_radius{dvn}"]
    named = dict(m1=p["m_driving"], m2=p["m_driven"], I_m=p["I_m"], I_1=p["I_driving"], I_2=p["I_driven"], I_b=p["I_b"],
                 k_r=p["k_r"], c_r=p["c_r"], k_s1=p["k_s"], c_s1=p["c_s"], k_s2=p["k_s"], c_s2=p["c_s"], R1=R1, R2=R2,
                 T_m=F * R1, T_b=F * R2,
                 phi=math.radians(study["pair.pressure_angle_deg"]) if study["dynamics.line_of_action"] == "inclined" else 0.0)
    spec = generated.spec("dynamics_matrices")
    out = dict(zip(spec["outputs"], generated.evaluate("dynamics_matrices", [0.0], [named[n] for n in spec["parameters"]])[0]))
    mat = lambda name: np.array([[out[f"{name}_{i}{j}"] for j in range(8)] for i in range(8)])
    vec = lambda name: np.array([out[f"{name}_{i}"] for i in range(8)])
    return System(mat("M"), mat("K0"), mat("C0"), vec("g"), vec("F"), vec("Fe"))


def timing(study):
    """Input speed, mesh period, step, steps per mesh period and the repeat period in steps."""
    z_drv = study.driving_teeth
    f_in = study["dynamics.input_speed_Hz"]
    n = study["dynamics.steps_per_mesh_period"] or automatic_steps(study, z_drv * f_in)
    f_m = z_drv * f_in
    z_fault = study.fault_teeth
    repeat = z_fault if study.fault.any else 1
    return {"input_Hz": f_in, "mesh_Hz": f_m, "dt_s": 1.0 / (f_m * n), "steps_per_mesh": n,
            "repeat_mesh_periods": repeat, "fault_rotation_Hz": f_m / z_fault, "fault_revolution_s": z_fault / f_m}


def mesh_damping(study, mean_k):
    """(mu, c0): c_m(t) = mu k_m(t) + c0, from the damping ratio zeta on the torsional
    equivalent mass m_e = I1 I2 / (I1 R2^2 + I2 R1^2): c = 2 zeta sqrt(k_mean m_e)."""
    p, geo = parameters(study), study.geometry
    drv, dvn = (2, 1) if study["pair.driving"] == "gear" else (1, 2)
    R1, R2 = geo[f"base_radius{drv}"], geo[f"base_radius{dvn}"]
    m_e = p["I_driving"] * p["I_driven"] / (p["I_driving"] * R2 ** 2 + p["I_driven"] * R1 ** 2)
    c = 2 * study["dynamics.mesh_damping_ratio"] * math.sqrt(mean_k * m_e)
    return (c / mean_k, 0.0) if study["dynamics.mesh_damping"] == "proportional" else (0.0, c)


def stiffness_table(study, t):
    """(k values per table entry, entry index of each step of one repeat period)."""
    table, index = mesh_table(study, t)
    return table["stiffness"], index


def mesh_table(study, t, names=("stiffness",)):
    """({TVMS output name: values per table entry}, entry index of each step of one repeat
    period), at the steps' midpoint angles: one mesh period healthy, plus the steps near the
    faulty tooth."""
    n, repeat = t["steps_per_mesh"], t["repeat_mesh_periods"]
    period = study.geometry["mesh_period"]
    theta = (np.arange(n * repeat) + 0.5) * period / n
    if repeat == 1:
        out = tvms.mesh_stiffness(study, theta)
        return {name: out[name] for name in names}, np.arange(n)
    near = tvms.fault_in_mesh(study, theta)
    healthy = tvms.mesh_stiffness(faults.case(study), theta[:n])
    faulty = tvms.mesh_stiffness(study, theta[near])
    index = np.arange(n * repeat) % n
    index[near] = n + np.arange(near.sum())
    return {name: np.concatenate([healthy[name], faulty[name]]) for name in names}, index


def _augmented(sysm, k, c_m, load, dof, kappa=None, direction=None):
    """A_j = [[0, I, 0], [-M^-1 K_j, -M^-1 C_j, M^-1 f_j], [0, 0, 0]] with K_j = K0 + k_j g g^T,
    C_j = C0 + c_j g g^T, f_j = F + load_j d_j (d_j = g, or ``direction[j]``), and the output rows
    H_j, h_j of OUTPUT_ROWS. With ``kappa`` (sliding friction, engine/friction.py) K_j gains
    kappa_j g^T and C_j (c_j / k_j) kappa_j g^T."""
    M_inv = np.linalg.inv(sysm.M)
    G = np.outer(sysm.g, sysm.g)
    n = k.size
    aug = np.zeros((n, 17, 17))
    aug[:, :8, 8:16] = np.eye(8)
    aug[:, 8:16, :8] = -M_inv @ (sysm.K0 + k[:, None, None] * G)
    aug[:, 8:16, 8:16] = -M_inv @ (sysm.C0 + c_m[:, None, None] * G)
    if kappa is not None:
        friction_K = kappa[:, :, None] * sysm.g[None, None, :]
        share = np.divide(c_m, k, out=np.zeros(n), where=k > 0)
        aug[:, 8:16, :8] -= M_inv @ friction_K
        aug[:, 8:16, 8:16] -= M_inv @ (share[:, None, None] * friction_K)
    along = M_inv @ sysm.g if direction is None else direction @ M_inv.T
    aug[:, 8:16, 16] = M_inv @ sysm.F + load[:, None] * along
    d = DOFS.index(dof)
    member = 1 if dof.endswith("1") else 2
    ix, iy = DOFS.index(f"x{member}"), DOFS.index(f"y{member}")
    sin, cos = sysm.g[0], sysm.g[1]
    H, h = np.zeros((n, len(OUTPUT_ROWS), 16)), np.zeros((n, len(OUTPUT_ROWS)))
    H[:, 0, d] = 1.0
    H[:, 1, 8 + d] = 1.0
    H[:, 2] = aug[:, 8 + d, :16]
    h[:, 2] = aug[:, 8 + d, 16]
    H[:, 3, :8] = sysm.g
    H[:, 4, :8], H[:, 4, 8:] = k[:, None] * sysm.g, c_m[:, None] * sysm.g
    h[:, 4] = -load
    for row, (a, b) in ((5, (sin, cos)), (6, (cos, -sin))):
        H[:, row] = a * aug[:, 8 + ix, :16] + b * aug[:, 8 + iy, :16]
        h[:, row] = a * aug[:, 8 + ix, 16] + b * aug[:, 8 + iy, 16]
    return aug, H, h


def transition_tables(sysm, k, mu, c0, dt, dof, kappa=None):
    """Phi_j, gamma_j (exact ZOH step) and output rows H_j, h_j for every stiffness k_j (and
    friction row kappa_j): e^{A_j dt} of the augmented A_j (``_augmented``, c_j = mu k_j + c0),
    assembled for all j at once; exponential.expm, bit for bit scipy.linalg.expm (a different Pade
    evaluation moves the responses by ~1e-9: the static deflection amplifies the round-off of Phi)."""
    aug, H, h = _augmented(sysm, k, mu * k + c0, np.zeros(k.size), dof, kappa)
    E = expm(aug * dt)
    return np.ascontiguousarray(E[:, :16, :16]), np.ascontiguousarray(E[:, :16, 16]), H, h   # as the stepper reads them


def contact_entries(k, mu, c0, gap, damped_gap=False):
    """(stiffness, damping, load) per entry of the contact tables [drive flank k_j | gap | back
    flank k_j]: c_j = mu k_j + c0 in contact; in the gap no spring, and either no damper (one
    entry) or, with the damping kept in the gap (Kahraman & Singh 1990), the damper c_j of the
    held stiffness (one entry per k_j); on the back flank the load -k_j b (b = gap; the back-flank
    entries only when b is finite)."""
    back = math.isfinite(gap)
    n_gap = k.size if damped_gap else 1
    kk = np.concatenate([k, np.zeros(n_gap), k if back else []])
    cc = mu * np.concatenate([k, k if damped_gap else [0.0], k if back else []]) + c0
    if not damped_gap:
        cc[k.size] = 0.0
    load = np.concatenate([np.zeros(k.size + n_gap), -k * gap if back else []])
    return kk, cc, load


def contact_tables(sysm, k, mu, c0, dt, dof, gap, kappa=None, damped_gap=False):
    """Exact steps per contact state, entries as ``contact_entries``: the drive flank as
    ``transition_tables``; in the gap K0, C0 (plus the mesh damper when ``damped_gap``); on the
    back flank the mesh force k_j (delta + b) + c_j delta'. Phi, gamma in LEVELS blocks, block l
    over dt / 2^l: e^{A dt / 2^(LEVELS-1)} by expm, squared up (block 0 is expm over dt itself,
    as the linear model's). Friction rows ``kappa`` act on the drive flank only: none in the gap
    (no contact force), none on the back flank (its contact geometry is not computed)."""
    kk, c_m, load = contact_entries(k, mu, c0, gap, damped_gap)
    if kappa is not None:
        kappa = np.concatenate([kappa, np.zeros((kk.size - k.size, 8))])
    aug, H, h = _augmented(sysm, kk, c_m, load, dof, kappa)
    blocks = [None] * LEVELS
    blocks[0] = expm(aug * dt)
    E = expm(aug * (dt / 2 ** (LEVELS - 1)))
    for level in range(LEVELS - 1, 0, -1):
        blocks[level] = E
        E = E @ E
    E = np.concatenate(blocks)
    return np.ascontiguousarray(E[:, :16, :16]), np.ascontiguousarray(E[:, :16, 16]), H, h


def error_tables(sysm, k, c_m, dt, levels, dof, kappa=None):
    """Transmission-error forcing of the exact steps (gearfault_zoh.c): for each entry j (stiffness
    k_j, damping c_j, friction row kappa_j) and each of ``levels`` step lengths dt / 2^l, beta0_j,
    beta1_j = the state after one step from x = 0 under a unit force along d_j, constant and a ramp
    tau, from the exponential of [[A_j, b_j, 0], [0, 0, 1], [0, 0, 0]] (b_j = [0; M^-1 d_j]; e^{Z h}
    squared up to the longer steps); kc_j = [k_j, c_j]; eta_j = the outputs' direct term of that force
    (the mesh force loses it, accelerations gain M^-1 d_j). d_j = Fe, plus kappa_j / k_j with sliding
    friction: the friction of the pairs' force k_j (delta - e) + c_j (delta' - e') follows it (the
    mesh's composite e for every pair). A force linear within the step is then stepped exactly."""
    direction = np.broadcast_to(sysm.Fe, (k.size, 8)).copy()
    if kappa is not None:
        direction += np.divide(kappa, k[:, None], out=np.zeros_like(kappa), where=k[:, None] > 0)
    aug, _, h = _augmented(sysm, k, c_m, np.zeros(k.size), dof, kappa, direction)
    unit_h = _augmented(sysm, k, c_m, np.ones(k.size), dof, kappa, direction)[2]
    Z = np.zeros((k.size, 18, 18))
    Z[:, :16, :16] = aug[:, :16, :16]
    Z[:, 8:16, 16] = np.linalg.solve(sysm.M, direction.T).T
    Z[:, 16, 17] = 1.0
    E = expm(Z * (dt / 2 ** (levels - 1)))
    blocks = [None] * levels
    for level in range(levels - 1, -1, -1):
        blocks[level] = E
        E = E @ E
    beta = np.concatenate([np.concatenate([b[:, :16, 16], b[:, :16, 17]], axis=1) for b in blocks])
    eta = unit_h - h                        # the outputs' direct term of a unit force along d_j
    return np.column_stack([k, c_m]), np.ascontiguousarray(beta), eta


@dataclass(frozen=True, eq=False)
class ErrorTables:
    """The transmission error of a study (errors.ErrorExcitation) and its forcing tables
    (``error_tables``)."""
    excitation: errors.ErrorExcitation
    kc: np.ndarray
    beta: np.ndarray
    eta: np.ndarray

    def forcing(self, first, count, dt):
        """The stepper's error argument for steps first .. first + count - 1: per step e_n and
        e_{n+1} - e_n (e linear within the step between its node values)."""
        e = self.excitation.at(first, count + 1)
        return np.ascontiguousarray(np.column_stack([e[:-1], np.diff(e)])), self.kc, self.beta, self.eta, dt


#: Longest record (steps) returned as full-rate arrays; longer ones are only streamed (about
#: 40 bytes per step kept: 2**21 steps, 84 MB, 6 s of the thesis study).
KEEP_STEPS = 2 ** 21
#: Steps per call of the stepper (rounded to whole periods of the step index): 5 MB of outputs.
CHUNK_STEPS = 2 ** 17
#: Responses of at most this many steps are kept for the process (two revolutions: 13,680).
CACHE_STEPS = 2 ** 16
_TABLES, _RESPONSES = OrderedDict(), OrderedDict()
_CACHED = 16

#: Keys read only where a response is turned into signals (engine.signals, engine.measurement),
#: never by the simulation: left out of ``study_key``.
SIGNAL_KEYS = ("dynamics.acceleration", "dynamics.sample_rate_Hz")


def study_key(study):
    """Every value of the study that may change the response (all but SIGNAL_KEYS and the
    measurement.* keys), as a hashable string: the key of the tables, orbits and responses kept
    for the process."""
    return json.dumps({k: v for k, v in study.values.items() if k not in SIGNAL_KEYS and not k.startswith("measurement.")},
                      sort_keys=True)


def _remember(cache, key, value):
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > _CACHED:
        cache.popitem(last=False)
    return value


@dataclass(frozen=True, eq=False)
class Tables:
    """Everything a simulation of the study steps with: timing, the stepper's tables (one entry
    per distinct held stiffness), the entry index of each step of one period, the mean mesh
    stiffness, the static-equilibrium initial state and the motor torque T_m (N m; with friction
    the one that balances its mean torque)."""
    timing: dict
    Phi: np.ndarray
    gam: np.ndarray
    H: np.ndarray
    h: np.ndarray
    index: np.ndarray
    mean_k: float
    x0: np.ndarray
    contact_index: np.ndarray = None
    gap: float = math.inf
    g: np.ndarray = None
    static_force: float = 0.0
    motor_torque: float = 0.0
    error: ErrorTables = None
    rigid: np.ndarray = None
    momentum: np.ndarray = None
    scale: np.ndarray = None

    def drive_flank(self):
        """The linear model of a contact model's tables: its drive-flank entries over the full
        step (block 0), the mesh held in contact throughout."""
        if self.contact_index is None:
            return self
        n = self.Phi.shape[0] // LEVELS
        err = None if self.error is None else replace(self.error, beta=self.error.beta[:self.error.kc.shape[0]])
        return replace(self, Phi=self.Phi[:n], gam=self.gam[:n], index=self.contact_index[:, 0], contact_index=None,
                       gap=math.inf, error=err)


def gap_m(study):
    """The contact model's clearance (m): backlash_um for backlash, inf for separation (no back
    flank), None for the linear model."""
    mode = study["dynamics.contact"]
    return None if mode == "linear" else (study["dynamics.backlash_um"] * 1e-6 if mode == "backlash" else math.inf)


def tables(study, t=None):
    """The study's Tables, built once per process (keyed by all its values; t: its timing)."""
    key = study_key(study)
    if key in _TABLES:
        _TABLES.move_to_end(key)
        return _TABLES[key]
    with one_blas_thread():
        t = timing(study) if t is None else t
        sysm = system(study)
        if friction.coefficient(study) is None:
            k, index = stiffness_table(study, t)
            kappa = None
            distinct, entry = np.unique(k, return_inverse=True)
        else:
            table, index = mesh_table(study, t, friction.table_outputs(study))
            k = table["stiffness"]
            kappa = friction.friction_rows(study, table, sysm.g, study.geometry["mesh_period"] / t["steps_per_mesh"])
            unique, entry = np.unique(np.column_stack([k, kappa]), axis=0, return_inverse=True)
            distinct, kappa, entry = unique[:, 0], unique[:, 1:], entry.reshape(-1)
        mean_k = float(np.mean(k[index]))
        mu, c0 = mesh_damping(study, mean_k)
        _check_step(study, sysm, k.max(), t)
        gap, step_entry = gap_m(study), entry[index].astype(np.int64)
        if kappa is not None:
            sysm = _balanced(sysm, distinct[step_entry], kappa[step_entry])
        err = None
        if gap is None:
            Phi, gam, H, h = transition_tables(sysm, distinct, mu, c0, t["dt_s"], study["dynamics.output_dof"], kappa)
            rows = None
            if errors.active(study):
                err = ErrorTables(errors.ErrorExcitation(study, t),
                                  *error_tables(sysm, distinct, mu * distinct + c0, t["dt_s"], 1, study["dynamics.output_dof"],
                                                kappa))
        else:
            damped = study["dynamics.gap_damping"] == "kept"
            Phi, gam, H, h = contact_tables(sysm, distinct, mu, c0, t["dt_s"], study["dynamics.output_dof"], gap, kappa,
                                            damped)
            n = distinct.size
            gap_entry = n + step_entry if damped else np.full_like(step_entry, n)
            n_gap = n if damped else 1
            back = np.roll(step_entry, -(t["steps_per_mesh"] // 2)) + n + n_gap if math.isfinite(gap) else gap_entry
            rows = np.ascontiguousarray(np.column_stack([step_entry, gap_entry, np.broadcast_to(back, step_entry.shape)]))
            if errors.active(study):
                kk, cc, _ = contact_entries(distinct, mu, c0, gap, damped)
                drive_kappa = None if kappa is None else np.concatenate([kappa, np.zeros((kk.size - n, 8))])
                err = ErrorTables(errors.ErrorExcitation(study, t),
                                  *error_tables(sysm, kk, cc, t["dt_s"], LEVELS, study["dynamics.output_dof"], drive_kappa))
        x0 = equilibrium_state(sysm, mean_k, None if kappa is None else kappa[step_entry].mean(axis=0))
        rigid, scale = rigid_mode(sysm), state_scale(sysm, study.line_of_action_load() / mean_k, t["mesh_Hz"])
        momentum = None if rigid is None else sysm.M @ rigid
    arrays = [Phi, gam, H, h, step_entry, x0] + ([] if rows is None else [rows])
    for a in arrays:
        a.flags.writeable = False
    return _remember(_TABLES, key, Tables(t, *arrays[:5], mean_k, arrays[5], rows, math.inf if gap is None else gap,
                                          sysm.g, study.line_of_action_load(), float(sysm.F[2]), err, rigid, momentum,
                                          scale))


@dataclass
class Response:
    """Recorded signals (SI) of the chosen DOF and of the mesh (None beyond KEEP_STEPS: the record
    was only streamed); ``steps`` recorded; contact_loss_steps: steps with a negative mesh force
    (linear model) or without drive-flank contact (contact models); separations and
    back_contacts: drive-flank losses and back-flank impacts in the record. ``steady``: the
    periodic orbit the record starts on (dynamics.steady_state = periodic), or in transient mode
    the stability of the linearised orbit; ``settle_s``: the transient discarded before the
    record (transient mode)."""
    t: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    deflection: np.ndarray
    mesh_force: np.ndarray
    acceleration_along: np.ndarray
    acceleration_across: np.ndarray
    timing: dict
    contact_loss_steps: int
    steps: int
    separations: int = 0
    back_contacts: int = 0
    max_mesh_force_N: float = 0.0
    static_mesh_force_N: float = 0.0
    final_state: np.ndarray = None
    steady: periodic.SteadyState = None
    settle_s: float = 0.0

    @property
    def dynamic_factor(self):
        """Peak dynamic over static mesh force, max F_mesh / (T_driving / R_b)."""
        return self.max_mesh_force_N / self.static_mesh_force_N


class SteadyStateError(StudyError):
    """No periodic steady state could be computed at the study's operating point (shooting did
    not converge), or a transient of an unstable operating point was asked to settle."""


def record_steps(study, duration_s, settle_s=0.0, t=None):
    """(settling steps, recorded steps): the settling rounded up to whole periods of the step
    index, the record to whole revolutions of the faulty member (t: the study's timing)."""
    t = timing(study) if t is None else t
    revolution = t["fault_revolution_s"]
    if duration_s < revolution * (1 - 1e-9):
        raise StudyError(f"--duration = {duration_s:g}: shorter than one revolution of the faulty member "
                         f"({revolution:.4f} s); must be at least that")
    period = t["steps_per_mesh"] * t["repeat_mesh_periods"]
    return int(math.ceil(settle_s / t["dt_s"] / period)) * period, int(round(duration_s / revolution)) * revolution_steps(t)


def revolution_steps(t):
    """Steps of one revolution of the faulty member (t: the study's timing), a whole number of
    periods of the step index: the length of the stepper's chunks and of the record's folds."""
    return t["steps_per_mesh"] * int(round(t["fault_revolution_s"] * t["mesh_Hz"]))


def _march(tab, t, x, n, first=0, sink=None, free=False, progress=None, record=None):
    """Step ``n`` steps from state x, the first being step ``first`` of the run (``first`` a whole
    number of index periods: the step index restarts with every call, the transmission error
    runs on from ``first``), in chunks of whole revolutions; each chunk's outputs (rows
    OUTPUT_ROWS, valid during the call) go to ``sink(out, offset)``, written straight into
    ``record`` (n rows) when given. ``free``: the homogeneous part only (no load, no error;
    linear model). (final state, contact counts: separations, back impacts, steps in each state;
    zeros for the linear model)."""
    revolution = revolution_steps(t)
    chunk = max(1, CHUNK_STEPS // revolution) * revolution        # a multiple of the index period too
    x = np.array(x, dtype=float)
    counts, done, said = np.zeros(5, int), 0, 0
    buffer = np.empty((min(chunk, n), len(OUTPUT_ROWS))) if record is None else None
    gam = np.zeros_like(tab.gam) if free else tab.gam
    while done < n:
        m = min(chunk, n - done)
        forcing = None if tab.error is None or free else tab.error.forcing(first + done, m, t["dt_s"])
        into = buffer[:m] if record is None else record[done:done + m]
        if tab.contact_index is None:
            out, x = generated.zoh_simulate(tab.Phi, gam, tab.H, tab.h, tab.index, x, m, out=into, error=forcing)
        else:
            out, x, c = generated.zoh_contact(tab.Phi, gam, tab.H, tab.h, tab.contact_index, tab.g, tab.gap, x, m,
                                              into, LEVELS, error=forcing)
            counts += c
        if sink is not None:
            sink(out, done)
        done += m
        if progress is not None:
            said = progress(done, said)
    return x, counts


def period_steps(tab, t):
    """(steps of the excitation period, how many periods of the step index it holds): the index
    period (one mesh period healthy, one revolution of the faulty member), or with transmission
    errors their hunting period, lcm(z_1, z_2) mesh periods."""
    index = len(tab.index)
    if tab.error is None:
        return index, 1
    mesh_periods = tab.error.excitation.teeth[0] * tab.error.excitation.teeth[1] // math.gcd(*tab.error.excitation.teeth)
    steps = mesh_periods * t["steps_per_mesh"]
    return steps, steps // index


_STEADY = OrderedDict()


def steady_state(study, guess=None):
    """The periodic steady state of the study (periodic.SteadyState): exactly for the linear
    model; for the contact models by Newton shooting from ``guess`` (a state at phase 0) or from
    the drive-flank model's orbit (the orbit itself when contact holds throughout). Cached per
    study (without a guess)."""
    key = study_key(study)
    if guess is None and key in _STEADY:
        _STEADY.move_to_end(key)
        return _STEADY[key]
    t = timing(study)
    tab = tables(study, t)
    steps, repeats = period_steps(tab, t)
    V, W = periodic.coordinates(tab.rigid, tab.momentum, tab.scale)
    with one_blas_thread():
        if tab.contact_index is None or guess is None:
            linear = tab.drive_flank()
            x_lin, mu_lin, res_lin = periodic.linear_orbit(lambda x: _march(linear, t, x, steps)[0],
                                                           lambda x: _march(linear, t, x, len(linear.index), free=True)[0],
                                                           V, W, repeats)
        if tab.contact_index is None:
            ss = periodic.SteadyState(x_lin, steps, mu_lin, res_lin, "linear")
        else:
            start = x_lin if guess is None else np.asarray(guess, dtype=float)
            x1, counts = _march(tab, t, start, steps)
            if guess is None and counts[3] == counts[4] == 0 and np.abs(W @ (x1 - start)).max() <= periodic.SHOOTING_TOL:
                ss = periodic.SteadyState(x_lin, steps, mu_lin, res_lin, "linear (contact held throughout)")
            else:
                x0, mu, res, it, ok = periodic.shoot(lambda x: _march(tab, t, x, steps)[0], V, W, start)
                ss = periodic.SteadyState(x0, steps, mu, res, "shooting", it, ok)
    x0 = ss.x0.copy()
    x0[np.abs(x0) < 1e-12 * tab.scale] = 0.0          # round-off of the basis in states nothing excites
    x0.flags.writeable = False
    ss = replace(ss, x0=x0)
    return ss if guess is not None else _remember(_STEADY, key, ss)


def settle_time(study):
    """Transient mode: dynamics.settle_s, or when it is 0 the time after which the slowest
    disturbance of the (linearised) periodic orbit has decayed to dynamics.settle_fraction (whole
    excitation periods). A SteadyStateError when the operating point is not stable."""
    if study["dynamics.settle_s"] > 0:
        return study["dynamics.settle_s"]
    ss = steady_state(study)
    periods = ss.decay_periods(study["dynamics.settle_fraction"])
    if not math.isfinite(periods):
        raise SteadyStateError(f"dynamics.settle_s = 0: the operating point is {describe_stability(ss)}, so a transient "
                               f"never settles; set dynamics.settle_s > 0 to simulate it anyway")
    return math.ceil(periods) * ss.period_steps * timing(study)["dt_s"]


def describe_stability(ss):
    """One phrase: stable or unstable with the largest Floquet multiplier, or not converged."""
    if not ss.converged:
        return f"without a periodic steady state (shooting residual {ss.residual:.2g} > {periodic.SHOOTING_TOL:g})"
    return f"{'stable' if ss.stable else 'unstable'} (largest Floquet multiplier |mu| = {ss.spectral_radius:.6g})"


def simulate(study, duration_s, settle_s=None, progress=None, on_chunk=None, x0=None, keep=True):
    """Record ``duration_s`` (whole revolutions of the faulty member) of the study's response, in
    chunks of whole revolutions: each recorded chunk (rows: OUTPUT_ROWS; valid during the call
    only) goes to ``on_chunk``; ``progress(message)`` every tenth of a long run (over KEEP_STEPS).
    The signals are kept up to KEEP_STEPS steps (``keep`` False: never, only streamed).
    The record starts on the periodic steady state (dynamics.steady_state = periodic, the
    default: no transient simulated; SteadyStateError where there is none), or in transient
    mode after ``settle_s`` (default ``settle_time``) from static equilibrium; from the state
    ``x0`` (not cached) after ``settle_s`` (default 0). The transmission error starts at its
    t = 0 value in every call."""
    t = timing(study)
    periodic_mode = x0 is None and study["dynamics.steady_state"] == "periodic"
    ss = steady_state(study) if x0 is None else None
    if periodic_mode and not ss.converged:
        raise SteadyStateError(f"dynamics.steady_state = periodic: no periodic orbit found at "
                               f"{t['input_Hz']:g} Hz (shooting residual {ss.residual:.2g} after {ss.iterations} "
                               f"iterations, tolerance {periodic.SHOOTING_TOL:g}); dynamics.steady_state = transient "
                               f"simulates the motion instead")
    settle = 0.0 if periodic_mode else (settle_s if settle_s is not None else (settle_time(study) if x0 is None else 0.0))
    steps_settle, steps_record = record_steps(study, duration_s, settle, t)
    key = (study_key(study), steps_settle, steps_record)
    if on_chunk is None and x0 is None and key in _RESPONSES:
        return _RESPONSES[key]
    tab = tables(study, t)
    if tab.error is not None and steps_record * t["dt_s"] < errors.hunting_period_s(study, t["mesh_Hz"]) * (1 - 1e-9):
        warnings.warn(f"transmission errors repeat every {errors.hunting_period_s(study, t['mesh_Hz']):.4g} s (the hunting "
                      f"period); the {steps_record * t['dt_s']:.4g} s record holds a slice of them", errors.ShortRecordWarning,
                      stacklevel=2)
    keep = keep and steps_record <= KEEP_STEPS
    total = steps_settle + steps_record

    def tell(done, said, offset=0):
        if progress and not keep and 10 * (offset + done) // total > said:
            said = 10 * (offset + done) // total
            progress(f"simulated {(offset + done) * t['dt_s']:.4g} of {total * t['dt_s']:.4g} s")
        return said

    start = ss.x0 if periodic_mode else (tab.x0 if x0 is None else np.asarray(x0, dtype=float))
    if steps_settle:
        start = _march(tab, t, start, steps_settle, progress=tell)[0]
    rec = np.empty((steps_record, len(OUTPUT_ROWS))) if keep else None
    loss, first_loss, peak = 0, None, -np.inf

    def sink(out, offset):
        nonlocal loss, first_loss, peak
        force = out[:, 4]
        if tab.contact_index is None and force.min() < 0:
            negative = force < 0
            if first_loss is None:
                first_loss = offset + int(np.argmax(negative))
            loss += int(np.count_nonzero(negative))
        peak = max(peak, float(force.max()))
        if on_chunk is not None:
            on_chunk(out)

    x, counts = _march(tab, t, start, steps_record, first=steps_settle, sink=sink,
                       progress=lambda done, said: tell(done, said, steps_settle), record=rec)
    if loss and study["dynamics.contact_loss"] == "error":
        raise ArithmeticError(f"loss of tooth contact: the mesh force is negative at {loss} steps (first at "
                              f"t = {first_loss * t['dt_s']:.5f} s into the record); the linear model does not hold there")
    if tab.contact_index is not None:
        loss = int(counts[3] + counts[4])
    if keep:
        signals = [np.arange(steps_record) * t["dt_s"]] + [rec[:, i] for i in range(len(OUTPUT_ROWS))]
    else:
        signals = [None] * (1 + len(OUTPUT_ROWS))
    response = Response(*signals, dict(t), loss, steps_record, int(counts[0]), int(counts[1]), peak, tab.static_force, x,
                        ss, steps_settle * t["dt_s"])
    if keep and steps_record <= CACHE_STEPS and x0 is None:
        for a in signals + [x]:
            a.flags.writeable = False
        _remember(_RESPONSES, key, response)
    return response


def rigid_mode(sysm):
    """The rigid rotation r of the drive line (K0 r = C0 r = 0, g . r = 0: no spring, damper or
    mesh feels it), normalised; None where the model has none."""
    r = null_space(np.vstack([sysm.K0, sysm.C0, sysm.g[None, :]]))
    return r[:, 0] if r.shape[1] == 1 else None


def state_scale(sysm, deflection, mesh_Hz):
    """Characteristic sizes of the 16 states: the static mesh deflection for translations, it
    over the base radius of the member for rotations (motor with the driving, load with the
    driven member), and 2 pi f_m times those for the velocities."""
    R1, R2 = abs(sysm.g[DOFS.index("theta_1")]), abs(sysm.g[DOFS.index("theta_2")])
    radius = dict(theta_m=R1, theta_1=R1, theta_2=R2, theta_b=R2)
    q = np.array([deflection / radius[d] if d in radius else deflection for d in DOFS])
    return np.concatenate([q, 2 * math.pi * mesh_Hz * q])


def equilibrium_state(sysm, mean_k, mean_kappa=None):
    """x0 = [q0, 0] with (K0 + k_mean g g^T) q0 = F: the static equilibrium under the mean mesh
    stiffness (plus the mean friction stiffness kappa_mean g^T when given; least squares then),
    minimum norm (the rigid mode stays at 0), round-off below 1e-12 of its size zeroed."""
    K_mean = sysm.K0 + mean_k * np.outer(sysm.g, sysm.g)
    if mean_kappa is not None:
        K_mean = K_mean + np.outer(mean_kappa, sysm.g)
    q0 = np.linalg.lstsq(K_mean, sysm.F, rcond=1e-13)[0]
    q0[np.abs(q0) < 1e-12 * np.abs(q0).max()] = 0.0
    return np.concatenate([q0, np.zeros(8)])


def _balanced(sysm, k, kappa):
    """The system with the motor torque (F_2) that balances the mean friction torque
    (friction.input_torque; k, kappa per step of one period)."""
    F = sysm.F.copy()
    F[2] = friction.input_torque(sysm.F[2], -sysm.F[7], sysm.g[3], -sysm.g[6], k, kappa)
    return replace(sysm, F=F)


def fastest_mode_Hz(study, sysm=None, k_max=None):
    """The highest natural frequency (Hz) of the undamped system at the stiffest mesh."""
    sysm = system(study) if sysm is None else sysm
    if k_max is None:
        k_max = tvms.summary(faults.case(study))["max_N_per_m"]
    K = sysm.K0 + k_max * np.outer(sysm.g, sysm.g)
    w2 = np.linalg.eigvals(np.linalg.solve(sysm.M, K)).real
    return math.sqrt(max(w2.max(), 0.0)) / (2 * math.pi)


def automatic_steps(study, f_mesh):
    """Steps per mesh period when the study leaves it at 0: 360, or enough to hold the fastest
    mode at 8 steps per period (twice the bound ``_check_step`` enforces), rounded up to 360s."""
    need = 8 * fastest_mode_Hz(study) / f_mesh
    return int(360 * max(1, math.ceil(need / 360)))


def _check_step(study, sysm, k_max, t):
    """The step must resolve the fastest oscillating mode (exact ZOH is stable at any step, but
    a step beyond half its period would alias it)."""
    f_max = fastest_mode_Hz(study, sysm, k_max)
    if t["dt_s"] * f_max > 0.25:
        need = math.ceil(4 * f_max / t["mesh_Hz"])
        raise StudyError(f"dynamics.steps_per_mesh_period = {t['steps_per_mesh']}: the step {t['dt_s'] * 1e6:.2f} us "
                         f"does not resolve the {f_max:.0f} Hz mode; must be >= {need}")
