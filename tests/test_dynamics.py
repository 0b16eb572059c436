"""8-DOF dynamics: the Lagrange derivation against the hand-written matrices, the ZOH stepper
against solve_ivp, signals and indicators, robustness, and the thesis's trends (Tables 7-10)."""
import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import gearfault_cli
from conftest import reference_cell
from gearfault.derive import dynamics as ddyn
from gearfault.engine import dynamics, signals


def test_lagrange_equations_equal_the_matrix_form_and_are_symmetric():
    M, C, K, F = ddyn.equations_of_motion()
    Mh, Ch, Kh, Fh = ddyn.matrix_form()
    for A, B in ((M, Mh), (C, Ch), (K, Kh), (F, Fh)):
        assert (A - B).applyfunc(sp.simplify) == sp.zeros(*A.shape)
    for A in (M, C, K):
        assert (A - A.T).applyfunc(sp.simplify) == sp.zeros(8)


def test_rigid_rotation_is_free_and_unloaded(thesis):
    s = dynamics.system(thesis)
    R1, R2 = thesis.geometry["base_radius2"], thesis.geometry["base_radius1"]
    phi = np.array([0, 0, 1, 1, 0, 0, R1 / R2, R1 / R2])
    assert np.allclose(s.K0 @ phi, 0) and abs(s.g @ phi) < 1e-15 and abs(phi @ s.F) < 1e-12


def test_zoh_stepper_matches_solve_ivp(thesis):
    """1.5 mesh periods from static equilibrium: peak displacement and acceleration of the
    generated ZOH stepper within 0.1 % of LSODA (rtol 1e-10) on the same piecewise-constant k."""
    st = thesis.with_overrides([("dynamics.settle_s", 0.0)])
    t = dynamics.timing(st)
    sysm = dynamics.system(st)
    k, index = dynamics.stiffness_table(st, t)
    mu, c0 = dynamics.mesh_damping(st, float(k.mean()))
    Phi, gam, H, h = dynamics.transition_tables(sysm, k, mu, c0, t["dt_s"], "y2")
    x0 = dynamics.equilibrium_state(sysm, float(k.mean()))
    steps = np.tile(index, 2)[:540]
    from gearfault import generated
    ours, _ = generated.zoh_simulate(Phi, gam, H, h, index, x0, 540)
    M_inv = np.linalg.inv(sysm.M)
    G = np.outer(sysm.g, sysm.g)
    x, disp, acc = x0.copy(), [], []
    for j in steps:
        A = np.block([[np.zeros((8, 8)), np.eye(8)], [-M_inv @ (sysm.K0 + k[j] * G), -M_inv @ (sysm.C0 + (mu * k[j] + c0) * G)]])
        b = np.concatenate([np.zeros(8), M_inv @ sysm.F])
        disp.append(x[5])
        acc.append((A @ x + b)[13])
        sol = solve_ivp(lambda _, y: A @ y + b, (0, t["dt_s"]), x, method="LSODA", jac=lambda *_: A,
                        rtol=1e-10, atol=1e-18)
        x = sol.y[:, -1]
    disp, acc = np.array(disp), np.array(acc)
    assert np.max(np.abs(ours[:, 0])) == pytest.approx(np.max(np.abs(disp)), rel=1e-3)
    assert np.max(np.abs(ours[:, 2])) == pytest.approx(np.max(np.abs(acc)), rel=1e-3)


def test_healthy_spectrum_has_mesh_harmonics_and_no_sidebands(thesis):
    r = dynamics.simulate(thesis, 2 * dynamics.timing(thesis)["fault_revolution_s"])
    dt, x = signals.sampled(r, thesis)["displacement"]
    f, a = signals.spectrum(x, dt)
    fm, fr = r.timing["mesh_Hz"], r.timing["fault_rotation_Hz"]
    mesh = signals.amplitude_at(f, a, fm)[0]
    side = max(signals.amplitude_at(f, a, fm + s * fr)[0] for s in (-1, 1))
    assert side < 1e-6 * mesh


def test_faulty_spectrum_has_sidebands_at_the_faulty_gears_rotation(thesis):
    st = thesis.with_overrides([("fault.crack_mm", 2.66), ("fault.pitting", "slight")])
    r = dynamics.simulate(st, 2 * dynamics.timing(st)["fault_revolution_s"])
    dt, x = signals.sampled(r, st)["displacement"]
    f, a = signals.spectrum(x, dt)
    fm, fr = r.timing["mesh_Hz"], r.timing["fault_rotation_Hz"]
    assert fr == pytest.approx(960 / 19)
    side = [signals.amplitude_at(f, a, fm + s * fr)[0] for s in (-1, 1)]
    between = signals.amplitude_at(f, a, fm + 0.5 * fr)[0]       # not a line of this record
    assert min(side) > 1e3 * between


def test_indicators_of_known_signals():
    dt = 1e-4
    t = np.arange(10000) * dt
    sine = np.sin(2 * np.pi * 100 * t)
    ind = signals.indicators(sine, dt, 100.0, 10.0)
    assert ind["crest_factor"] == pytest.approx(math.sqrt(2), rel=1e-6)
    assert abs(ind["skewness"]) < 1e-10 and ind["kurtosis"] == pytest.approx(1.5, rel=1e-6)
    assert ind["fm0"] == pytest.approx(2.0, rel=1e-6)
    mod = (1 + 0.2 * np.cos(2 * np.pi * 10 * t)) * sine
    assert signals.indicators(mod, dt, 100.0, 10.0)["sideband_index"] == pytest.approx(0.1, rel=1e-6)


def _by_case(T, key):
    return {(r["crack_mm"], r["pitting"]): r[key]["computed"] for r in T["rows"] if r.get(key) is not None}


def test_thesis_trends(thesis_dynamics):
    """Tables 7-10 trends: displacement grows with crack depth at every pitting level and from
    slight to moderate pitting; moderate and severe are close; displacement crest factor
    grows with the crack. Values: see the README (Table 7 healthy within 2 %)."""
    d7 = _by_case(thesis_dynamics, "max_displacement_m")
    assert d7[(0.0, "none")] == pytest.approx(0.06e-6, rel=0.02)
    for level in ("slight", "moderate", "severe"):
        seq = [d7[(mm, level)] for mm in (0.53, 1.60, 2.66, 3.72)]
        assert all(a < b for a, b in zip(seq, seq[1:])), level
        assert seq[0] > d7[(0.0, "none")]
    for mm in (0.53, 1.60, 2.66, 3.72):
        assert d7[(mm, "slight")] < d7[(mm, "moderate")]
        assert d7[(mm, "severe")] == pytest.approx(d7[(mm, "moderate")], rel=0.1)
    cf = _by_case(thesis_dynamics, "crest_factor_change_displacement_percent")
    for level in ("slight", "moderate", "severe"):
        seq = [cf[(mm, level)] for mm in (0.53, 1.60, 2.66, 3.72)]
        assert seq[-1] > seq[0] > 0


def run(*args):
    return gearfault_cli.run("simulate", *args)


def test_simulate_json_and_save(tmp_path):
    done = run("--crack-mm", "1.6", "--pitting", "moderate", "--json", "--save", str(tmp_path / "s.mat"))
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    for name, unit in (("displacement", "m"), ("acceleration", "m_s2")):
        for key in (f"max_{name}_{unit}", f"probe_amplitude_{name}_{unit}", f"crest_factor_{name}",
                    f"skewness_{name}", f"sideband_index_{name}"):
            assert np.isfinite(out[key]), key
    from scipy.io import loadmat
    assert loadmat(tmp_path / "s.mat")["displacement_m"].size > 1000
    for suffix in (".npz", ".csv"):
        assert run("--save", str(tmp_path / f"s{suffix}")).returncode == 0
        assert (tmp_path / f"s{suffix}").stat().st_size > 1000


@pytest.mark.parametrize("args,needle", [
    (["--duration", "0.01"], "--duration = 0.01: shorter than one revolution"),
    (["--set", "dynamics.steps_per_mesh_period=8"], "dynamics.steps_per_mesh_period = 8"),
    (["--set", "dynamics.bearing_stiffness_N_per_m=-1"], "dynamics.bearing_stiffness_N_per_m = -1"),
    (["--set", "dynamics.driven_mass_kg=-0.5"], "dynamics.driven_mass_kg = -0.5"),
    (["--save", "x.txt"], "--save x.txt"),
    (["--crack-mm", "3.72", "--set", "dynamics.contact_loss=error", "--set", "load.driving_torque_Nm=0.001"], "loss of tooth contact"),
])
def test_bad_dynamics_input_gives_one_line_and_exit_2(args, needle):
    gearfault_cli.assert_one_line_error(run(*args), needle, ignore_warnings=True)


def test_tables7_to_10_deviation_bands(thesis_dynamics):
    """Regression bands of the reconstruction (every cell; README, note): Table 7 displacement
    healthy within 2 %, faults between -80 % and -5 % of the printed value (the 70 % crack gives
    4.5x the healthy displacement here, 10.8x in the thesis); Table 8 amplitudes at the bin
    nearest 1857 Hz within a factor 10 below the printed ones; Table 9-10 crest-factor changes
    positive for every combination. Each cell carries exactly one reference of the study."""
    rows = thesis_dynamics["rows"]
    assert thesis_dynamics["probe_Hz"] == 1857.0 and len(rows) == 13
    assert abs(reference_cell(rows[0]["max_displacement_m"])["deviation_percent"]) < 2.0
    for row in rows[1:]:
        assert -80.0 < reference_cell(row["max_displacement_m"])["deviation_percent"] < -5.0, row["case"]
    for row in rows[1:]:
        for key in ("amplitude_displacement_m", "amplitude_acceleration_m_s2"):
            ratio = row[key]["computed"] / reference_cell(row[key])["value"]
            assert 0.05 < ratio < 1.0, (row["case"], key, ratio)
        for key in ("crest_factor_change_displacement_percent", "crest_factor_change_acceleration_percent"):
            assert row[key]["computed"] > 0
            reference_cell(row[key])


def test_the_signal_keys_leave_the_simulation_unchanged(thesis):
    """dynamics.study_key (the key of the tables, orbits and responses kept per process) leaves
    out the keys only the signal processing reads (dynamics.SIGNAL_KEYS, measurement.*): a
    response simulated from scratch under other values of them is bit for bit the same."""
    base = thesis.with_values({"fault.crack_mm": 1.6})
    other = base.with_values({"measurement.sensor": "accelerometer", "measurement.bandwidth_Hz": 3000.0,
                              "measurement.sample_rate_Hz": 10000.0, "dynamics.acceleration": "differenced",
                              "dynamics.sample_rate_Hz": 4000.0})
    assert dynamics.study_key(base) == dynamics.study_key(other)
    assert dynamics.study_key(base) != dynamics.study_key(base.with_values({"dynamics.mesh_damping_ratio": 0.05}))
    runs = []
    for st in (base, other):
        for cache in (dynamics._TABLES, dynamics._STEADY, dynamics._RESPONSES):
            cache.clear()
        runs.append(dynamics.simulate(st, dynamics.timing(st)["fault_revolution_s"]))
    for name in ("displacement", "acceleration", "mesh_force", "final_state"):
        assert np.array_equal(getattr(runs[0], name), getattr(runs[1], name)), name
    assert np.array_equal(runs[0].steady.x0, runs[1].steady.x0)
