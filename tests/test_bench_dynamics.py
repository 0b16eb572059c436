"""Benchmark (``invoke bench``): the 8-DOF dynamics in CPU time (time.process_time; children's
getrusage for the command line), ratios asserted, figures printed.

* marginal cost per simulated second: the slope over several durations in one process, of the
  ZOH stepper alone, of api.simulate (with every indicator) and of ``gearfault simulate`` end to
  end;
* the strongest scipy baseline on the same piecewise-constant model: LSODA with the analytic
  Jacobian, restarted at every held step (cheaper than one solve across the stiffness jumps, and
  more accurate), at the tightest tolerance that still gains accuracy; its accuracy asserted;
* the 13 thesis cases against their exact-step tables (the exponential of every held stiffness,
  by engine.exponential and by scipy.linalg.expm);
* ``gearfault simulate --duration 100``: peak memory.
"""
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm as scipy_expm

from cpu_timing import children_cpu, least_cpu, per_simulated_second, slope, stream
from readme_bounds import stated
from gearfault import api, generated
from gearfault.analysis import dynamics_tables
from gearfault.engine import dynamics, exponential, faults, tvms

pytestmark = pytest.mark.bench


def cli_peak(*args):
    """(CPU s, peak resident MB) of the command line run in a fresh interpreter."""
    # VmHWM of this process's own memory map (ru_maxrss would carry the forking parent's over exec)
    code = ("import re, resource, sys; from gearfault import cli; code = cli.main(sys.argv[1:]); "
            "r = resource.getrusage(resource.RUSAGE_SELF); "
            "peak = int(re.search(r'VmHWM:\\s+(\\d+)', open('/proc/self/status').read()).group(1)); "
            "print(r.ru_utime + r.ru_stime, peak / 1024, file=sys.stderr); sys.exit(code)")
    done = subprocess.run([sys.executable, "-c", code, *args], check=True, capture_output=True, text=True)
    used, peak = done.stderr.split()[-2:]
    return float(used), float(peak)


def readme_bounds():
    """(stepper ms, command line ms per simulated second, 13 cases s, their tables' CPU as a
    fraction of scipy.linalg.expm's): the README's bounds."""
    return stated(r"Per simulated second the stepper costs\s+under ([\d.]+) ms CPU .*?`gearfault simulate` end to\s+end "
                  r"under ([\d.]+) ms, .*?the 13 thesis\s+cases, computed afresh \(tables, orbits and\s+TVMS\), under "
                  r"([\d.]+) s, issue 23's goal, their exact-step\s+tables in under\s+([\d.]+) of",
                  "the dynamics costs (Dynamics, Speed)")


def test_marginal_cost_per_simulated_second(thesis):
    """Each duration timed for the stepper and api.simulate in turn (the same load on a shared
    machine), least of five; the command line least of five too (its start-up, the imports and
    the orbit, varies with the load more than its slope); bounds from the README."""
    stepper_bound, cli_bound, _, _ = readme_bounds()
    st = thesis.with_values({"fault.crack_mm": 1.6})
    api.simulate(st)
    tab = dynamics.tables(st)
    durations = [1.0, 2.0, 3.0, 4.0]
    stepper, python = [], []
    for d in durations:
        n = sum(dynamics.record_steps(st, d))
        stepper.append(least_cpu(lambda: generated.zoh_simulate(tab.Phi, tab.gam, tab.H, tab.h, tab.index, tab.x0, n), 5)[0])
        python.append(least_cpu(lambda: api.simulate(st, d), 5)[0])
    stepper, python = slope(durations, stepper), slope(durations, python)
    cli_durations = [0.5, 3.0, 5.5, 8.0]
    cli = slope(cli_durations, [min(children_cpu([sys.executable, "-m", "gearfault", "simulate", "--crack-mm", "1.6",
                                                  "--duration", str(d), "--json"]) for _ in range(5))
                                for d in cli_durations])
    print(f"\nper simulated second (CPU): stepper {stepper * 1e3:.1f} ms, api.simulate with indicators {python * 1e3:.1f} ms, "
          f"`gearfault simulate` end to end {cli * 1e3:.1f} ms")
    assert python < 2.0 * stepper and cli < 2.0 * stepper
    assert stepper * 1e3 < stepper_bound and cli * 1e3 < cli_bound


def test_exact_step_against_lsoda_with_the_analytic_jacobian(thesis):
    st = thesis.with_values({"dynamics.settle_s": 0.0, "fault.crack_mm": 1.6})
    tab = dynamics.tables(st)
    t = tab.timing
    sysm = dynamics.system(st)
    k, index = dynamics.stiffness_table(st, t)
    mu, c0 = dynamics.mesh_damping(st, tab.mean_k)
    M_inv, G = np.linalg.inv(sysm.M), np.outer(sysm.g, sysm.g)
    b = np.concatenate([np.zeros(8), M_inv @ sysm.F])
    n = t["steps_per_mesh"]                                         # one mesh period
    matrices = {j: np.block([[np.zeros((8, 8)), np.eye(8)],
                             [-M_inv @ (sysm.K0 + k[j] * G), -M_inv @ (sysm.C0 + (mu * k[j] + c0) * G)]]) for j in set(index[:n])}

    def lsoda():
        x, disp = tab.x0.copy(), [tab.x0[5]]
        for j in index[:n]:
            A = matrices[j]
            x = solve_ivp(lambda _, y: A @ y + b, (0, t["dt_s"]), x, method="LSODA", jac=lambda *_: A,
                          rtol=1e-12, atol=1e-12 * np.abs(x).max()).y[:, -1]
            disp.append(x[5])
        return np.array(disp)
    t_lsoda = least_cpu(lsoda, 1)[0]
    disp = lsoda()
    reps = 200                                                      # the stepper needs repeats to be timed
    t_zoh = least_cpu(lambda: [generated.zoh_simulate(tab.Phi, tab.gam, tab.H, tab.h, tab.index, tab.x0, n + 1) for _ in range(reps)], 3)[0] / reps
    ours = generated.zoh_simulate(tab.Phi, tab.gam, tab.H, tab.h, tab.index, tab.x0, n + 1)[0][:, 0]
    err = np.max(np.abs(disp - ours)) / np.ptp(ours)
    print(f"\none mesh period ({n} held steps): exact step {t_zoh * 1e6:.0f} us, LSODA + analytic Jacobian (rtol 1e-12, "
          f"restarted per step) {t_lsoda * 1e3:.0f} ms = {t_lsoda / t_zoh:.0f}x; they differ by {err:.1e} of the range")
    bound, = stated(r"the exact step over one mesh period more than\s+(\d+)× cheaper\s+than LSODA",
                    "the exact step against LSODA (Dynamics, Speed)")
    assert err < 3e-9
    assert t_lsoda / t_zoh > bound


def test_thirteen_thesis_cases_against_their_exact_step_tables(thesis, monkeypatch):
    """Everything but the tables (TVMS, periodic orbits, stepping, indicators) costs at most three
    times the tables as scipy.linalg.expm builds them; engine.exponential builds the same tables
    (bit for bit) in at most the README's fraction of scipy's time, each case timed both ways in turn; a second run
    in the process reuses the tables and responses (only the indicators again). Each fresh run
    computes every case anew: tables, orbits and TVMS cleared."""
    def fresh():
        dynamics._TABLES.clear()
        dynamics._RESPONSES.clear()
        dynamics._STEADY.clear()
        tvms._outputs.cache_clear()                   # the TVMS of the cases anew too
        dynamics_tables.tables(thesis)
    t_all = least_cpu(fresh, 2)[0]
    t_cached = least_cpu(lambda: dynamics_tables.tables(thesis), 2)[0]
    t_tables = {"engine.exponential": 0.0, "scipy.linalg.expm": 0.0}
    for mm, level in dynamics_tables.cases(thesis):
        st = faults.case(thesis, mm, level)
        t = dynamics.timing(st)
        sysm = dynamics.system(st)
        k, index = dynamics.stiffness_table(st, t)
        mu, c0 = dynamics.mesh_damping(st, float(np.mean(k[index])))
        built = {}
        for name, expm in (("engine.exponential", exponential.expm), ("scipy.linalg.expm", scipy_expm)):
            monkeypatch.setattr(dynamics, "expm", expm)
            with dynamics.one_blas_thread():
                cost, built[name] = least_cpu(lambda: dynamics.transition_tables(sysm, np.unique(k), mu, c0, t["dt_s"], "y2"), 2)
            t_tables[name] += cost
        for ours, theirs in zip(*built.values()):
            np.testing.assert_array_equal(ours, theirs)
    ours, theirs = t_tables.values()
    *_, cases_bound, tables_fraction = readme_bounds()
    print(f"\n13 thesis cases (healthy + 12 compound), simulate + indicators: {t_all:.2f} s CPU, of which their "
          f"exact-step tables {ours:.2f} s (by scipy.linalg.expm {theirs:.2f} s); again in the same process {t_cached:.3f} s")
    assert t_all < 3.0 * theirs and ours < tables_fraction * theirs and t_cached < 0.4 * t_all
    assert t_all < cases_bound


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the peak from /proc/self/status")
def test_a_hundred_seconds_stream_in_bounded_memory():
    """`gearfault simulate --duration 100` streams: its CPU and peak memory within the README's
    bounds (Command line)."""
    cpu_bound, peak_bound = stated(r"gearfault simulate --duration 100 +# under ([\d.]+) s CPU and ([\d.]+) MB",
                                   "the cost of a 100 s simulation (Command line)")
    used, peak = cli_peak("simulate", "--duration", "100", "--json")
    print(f"\n`gearfault simulate --duration 100`: {used:.1f} s CPU, peak {peak:.0f} MB "
          f"(README: under {cpu_bound:g} s and {peak_bound:g} MB)")
    assert used < cpu_bound and peak < peak_bound


def test_contact_models_cost_at_most_three_times_the_linear_one(thesis):
    """Per simulated second (slope over durations, tables built first, each duration timed for
    the three models in turn, least of three), on the 70 % crack with severe pitting, which loses
    contact: separation and backlash (a 0.01 um gap: back-flank impacts too) beside linear, within
    the README's ratio (Dynamics, Contact)."""
    base = thesis.with_values({"fault.crack_percent": 70.0, "fault.pitting": "severe"})
    models = {"linear": base, "separation": base.with_values({"dynamics.contact": "separation"}),
              "backlash": base.with_values({"dynamics.contact": "backlash", "dynamics.backlash_um": 0.01})}
    for st in models.values():
        dynamics.tables(st)
    per_second = per_simulated_second(models, [0.4, 0.8, 1.2, 1.6], stream)
    counts = {name: dynamics.simulate(st, 0.4, on_chunk=lambda out: None) for name, st in models.items()}
    print("\nper simulated second (CPU), 70 % crack + severe pitting: " + ", ".join(
        f"{name} {per_second[name] * 1e3:.1f} ms ({counts[name].separations} separations, "
        f"{counts[name].back_contacts} back impacts in 0.4 s)" for name in models))
    assert counts["separation"].separations > 0 and counts["backlash"].back_contacts > 0
    bound, = stated(r"The contact models cost under ([\d.]+)× the linear one per simulated second", "the cost ratio (Contact)")
    assert per_second["separation"] < bound * per_second["linear"] and per_second["backlash"] < bound * per_second["linear"]


def test_transmission_errors_cost_per_simulated_second(thesis):
    """Per simulated second (slope over durations, tables first, timed in turn, least of three):
    the healthy thesis study without errors, with ISO grade 6 tooth errors and eccentricities
    (e evaluated per step on the fly over the 0.95 s hunting period), linear and separation, within
    the README's ratio (Transmission errors); the error tables' build time beside the plain tables'."""
    errs = {"errors.iso1328_grade": 6, "errors.eccentricity_pinion_um": 5.0, "errors.eccentricity_gear_um": 5.0}
    models = {"linear": thesis, "linear + errors": thesis.with_values(errs),
              "separation": thesis.with_values({"dynamics.contact": "separation"}),
              "separation + errors": thesis.with_values({"dynamics.contact": "separation", **errs})}
    build = {}
    for name, st in models.items():
        dynamics._TABLES.clear()
        build[name] = least_cpu(lambda: dynamics.tables(st), 1)[0]
    per_second = per_simulated_second(models, [0.95, 1.9, 2.85], stream)
    print("\nper simulated second (CPU), healthy thesis study: " + ", ".join(
        f"{name} {per_second[name] * 1e3:.1f} ms (tables {build[name] * 1e3:.0f} ms)" for name in models))
    bound, = stated(r"the errors make a simulated second at most ([\d.]+)× as expensive",
                    "the cost ratio (Transmission errors)")
    assert per_second["linear + errors"] <= bound * per_second["linear"]
    assert per_second["separation + errors"] <= bound * per_second["separation"]
