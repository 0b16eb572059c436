"""Benchmark (``invoke bench``; not part of the normal test run): the thesis pair's TVMS over one
revolution of the driving gear at 0.01 deg (36,000 angles), generated C against a plain
scipy.integrate.quad + brentq evaluation of the same sympy formulas, measured side by side in
CPU time (time.process_time; the command line's in its children's getrusage), ratios asserted;
the faulted and many-pit curves against the README's figures ("Pits of their own size"), read
from it, so they cannot go stale."""
import sys

import numpy as np
import pytest

from cpu_timing import children_cpu, least_cpu
from readme_bounds import stated
from gearfault import generated
from gearfault.engine import faults, tvms

pytestmark = pytest.mark.bench


def readme_pit_costs():
    """(faulted curve over the healthy one, 3 random pits over the severe preset, the 33-pit
    curve's CPU s): the README's bounds."""
    return stated(r"a faulted curve of 36 000 angles \(70 % crack \+ severe\) takes less than ([\d.]+)× the healthy one"
                  r".*?3 random pits under ([\d.]+)× the severe preset .*?its curve of 36 000 angles takes under "
                  r"([\d.]+) s CPU", "the pit curves' costs (Pits of their own size)")


def test_tvms_revolution_speed_against_quad(thesis, reference):
    theta = np.radians(np.arange(36000) * 0.01)
    tvms.mesh_stiffness(thesis, theta[:10])                      # compile / load once
    t_gen, curve = least_cpu(lambda: tvms.mesh_stiffness(thesis, theta), 5)
    p = thesis.mesh_parameters()
    step = 36000 // 400
    t_quad = np.inf                     # the reference caches tooth compliances per angle: new angles each time
    for start in range(3):
        sub = theta[start::step]
        t_sub, ref = least_cpu(lambda: np.array([reference["mesh_stiffness"](t, p)[0] for t in sub]), 1)
        np.testing.assert_allclose(curve["stiffness"][start::step], ref, rtol=1e-10)
        t_quad = min(t_quad, t_sub)
    per_gen, per_quad = t_gen / theta.size, t_quad / sub.size
    t_import = children_cpu([sys.executable, "-c", "import gearfault.engine.tvms"])
    t_cli = children_cpu([sys.executable, "-m", "gearfault", "tvms", "--points", "36000", "--json"])
    print(f"\nTVMS, 36,000 angles (0.01 deg, one revolution of the driving {thesis['pair.driving']}):")
    print(f"  generated C      : {t_gen * 1e3:8.1f} ms  ({per_gen * 1e6:.2f} us/angle)")
    print(f"  quad + brentq    : {per_quad * 1e6:8.1f} us/angle on {sub.size} angles (=> {per_quad * theta.size:.1f} s per revolution)")
    print(f"  speed-up per angle: {per_quad / per_gen:.0f}x  (values equal to 1e-10)")
    print(f"  CLI `gearfault tvms --points 36000 --json`: {t_cli:.2f} s CPU, of which interpreter + imports {t_import:.2f} s")
    bound, = stated(r"Per angle the generated TVMS costs more than ([\d.]+) times less CPU than scipy's `quad`",
                    "the TVMS cost against quad (The model)")
    assert per_quad / per_gen > bound          # issue 23's goal 150x is not met


def test_faulted_curve_costs_at_most_twice_the_healthy_one(thesis):
    """One revolution of the driving gear at 0.01 deg with the thesis's worst compound fault
    (70 % crack + severe pitting on the pinion) against the healthy curve."""
    faulted = thesis.with_overrides([("fault.crack_mm", 3.72), ("fault.pitting", "severe")])
    theta = np.radians(np.arange(36000) * 0.01)
    tvms.mesh_stiffness(faulted, theta[:10])
    t_h, _ = least_cpu(lambda: tvms.mesh_stiffness(thesis, theta), 5)
    t_f, _ = least_cpu(lambda: tvms.mesh_stiffness(faulted, theta), 5)
    near = tvms.fault_in_mesh(faulted, theta).mean()
    from gearfault import generated
    from gearfault.engine import faults
    p = faults.faulty_parameters(faulted, faulted.fault)
    t_all, _ = least_cpu(lambda: generated.evaluate("faulty_mesh_stiffness", theta, p), 3)
    print(f"\nfaulted TVMS, 36,000 angles: {t_f * 1e3:.1f} ms vs healthy {t_h * 1e3:.1f} ms = {t_f / t_h:.2f}x "
          f"(faulty-tooth function at {100 * near:.1f} % of the angles; at all angles it would take {t_all * 1e3:.1f} ms "
          f"= {t_all / t_h:.2f}x)")
    assert t_f < readme_pit_costs()[0] * t_h


def _unlaned(slots, p):
    """The parameter vector p with the slots permuted so that two overlapping pits share a lane
    (the laned instance's condition fails): the same slots, so the same quadrature pieces."""
    names = generated.spec("faulty_mesh_stiffness")["parameters"]
    apart = lambda a, b: a.arc_m + a.profile_semi_m <= b.arc_m - b.profile_semi_m or b.arc_m + b.profile_semi_m <= a.arc_m - a.profile_semi_m
    i, j = next((i, j) for i in range(len(slots)) for j in range(len(slots))
                if slots[i].count and slots[j].count and i % faults.LANES != j % faults.LANES and not apart(slots[i], slots[j]))
    m = next(m for m in range(i % faults.LANES, len(slots), faults.LANES) if m != i)
    q = p.copy()
    for field in ("arc", "profile_semi", "face_semi", "depth", "shape", "count"):
        a, b = names.index(f"pit{j + 1}_{field}"), names.index(f"pit{m + 1}_{field}")
        q[a], q[b] = p[b], p[a]
    return q


def test_many_pit_curve_runs_the_instance_of_its_size(thesis):
    """One revolution at 0.01 deg with random layouts of 3 and of 33 pits (0.5 mm, 15 % of +-1.5 mm
    x the face): 3 pits run the 3-entry instance at the presets' cost, 33 the laned 64-entry one
    (engine.faults.lane_order), against the full 64-entry instance on the same slots."""
    theta = np.radians(np.arange(36000) * 0.01)
    random = lambda percent, d: thesis.with_overrides([
        ("fault.pitting", "random"), ("fault.random_area_percent", percent), ("fault.random_diameter_mm", d),
        ("fault.random_profile_from_mm", -1.5), ("fault.random_profile_to_mm", 1.5), ("fault.random_seed", 0)])
    few, many = random(8.0, 1.6), random(15.0, 0.5)
    assert len(few.fault.slots) <= 3 < 16 < len(many.fault.slots)
    preset = thesis.with_overrides([("fault.crack_mm", 3.72), ("fault.pitting", "severe")])
    times = {}
    for name, st in (("healthy", thesis), ("severe + 3.72 mm", preset), ("3 random pits", few), ("33 random pits", many)):
        tvms.mesh_stiffness(st, theta[:10])
        times[name] = least_cpu(lambda: tvms.mesh_stiffness(st, theta), 1 if st is many else 3)[0]
        print(f"\n  {name:17s}: {times[name] * 1e3:9.1f} ms = {times[name] / times['healthy']:.2f}x healthy", end="")
    # the same 33 pits with two overlapping ones in one lane: the full 64-entry instance (every
    # entry at every node), as all layouts of more than 16 entries ran before the laned instance
    p_full = _unlaned(faults.padded_slots(many.fault.slots), faults.faulty_parameters(many, many.fault))
    near = tvms.fault_in_mesh(many, theta)
    t_laned, laned_k = least_cpu(lambda: generated.evaluate("faulty_mesh_stiffness", theta[near], faults.faulty_parameters(many, many.fault)), 1)
    t_full, full_k = least_cpu(lambda: generated.evaluate("faulty_mesh_stiffness", theta[near], p_full), 1)
    print(f"\n  33 random pits, faulty-tooth angles only: laned {t_laned * 1e3:.1f} ms, full 64-entry instance "
          f"{t_full * 1e3:.1f} ms ({t_full / t_laned:.2f}x); largest relative difference "
          f"{np.max(np.abs(laned_k[:, 0] / full_k[:, 0] - 1)):.1e}")
    _, few_bound, many_bound_s = readme_pit_costs()
    assert times["3 random pits"] < few_bound * times["severe + 3.72 mm"]
    assert times["33 random pits"] < many_bound_s
    assert t_full > 2 * t_laned
    np.testing.assert_allclose(laned_k[:, 0], full_k[:, 0], rtol=1e-13)
