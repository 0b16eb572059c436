"""Benchmark (``invoke bench``; not part of the normal test run), CPU time (time.process_time),
ratios asserted: the 2-D FEM of both thesis gears at 22 positions of a mesh period in plane
stress and strain from one assembly per member, against assembling each plane on its own; one
factorisation against re-solving every load case with its own (scipy spsolve); the peak memory
of the report's FEM (``gearfault fem --profile 24``) and its CPU, against the README's bounds."""
import subprocess
import sys

import numpy as np
import pytest
from scipy.sparse.linalg import spsolve

pytest.importorskip("skfem", reason="the FEM benchmark needs the [fem] extra")

from cpu_timing import least_cpu  # noqa: E402
from readme_bounds import stated  # noqa: E402
from gearfault.finite_elements import elasticity, gearmesh, stiffness  # noqa: E402

pytestmark = pytest.mark.bench
def test_both_planes_from_one_assembly(thesis):
    theta = np.linspace(0, thesis.geometry["mesh_period"], 22, endpoint=False)
    stiffness.release()
    stiffness._assembly.cache_clear()
    total, (planes, _) = least_cpu(lambda: stiffness._planes(thesis, theta, "weber", ("stress", "strain"), free=True))
    # the same bodies assembled once per plane (as before: K of each plane from its own assembly)
    v = thesis.values
    E, nu = v["material.youngs_modulus_Pa"], v["material.poisson_ratio"]
    meshes = {i: gearmesh.gear_mesh(stiffness.outline_of(thesis, i), v[f"{name}.hub_bore_radius_mm"] * 1e-3,
                                    stiffness.element_size(thesis)) for i, name in stiffness.MEMBERS.items()}

    def bore(i):
        r = v[f"{stiffness.MEMBERS[i]}.hub_bore_radius_mm"] * 1e-3
        return lambda x: np.hypot(x[0], x[1]) < r * (1 + 1e-9)

    def per_plane():
        for i in meshes:
            for plane in ("stress", "strain"):
                elasticity.PlaneBody(*meshes[i], E, nu, plane, clamped=bore(i))

    def shared():
        for i in meshes:
            assembly = elasticity.Assembly(*meshes[i], clamped=bore(i))
            for plane in ("stress", "strain"):
                elasticity.PlaneBody.on(assembly, E, nu, plane)
    t_bodies, _ = least_cpu(per_plane)
    t_shared, _ = least_cpu(shared)
    print(f"\nFEM both gears, 22 positions, plane stress + strain: {total:.2f} s CPU (Q..P range stress "
          f"{planes['stress']['stiffness'].min() / 1e8:.3f}-{planes['stress']['stiffness'].max() / 1e8:.3f}e8 N/m); "
          f"the four bodies from one assembly per member {t_shared:.2f} s, assembled per plane {t_bodies:.2f} s")
    assert t_shared < t_bodies


def test_one_factorisation_against_one_per_load_case(thesis):
    mem = stiffness.member(thesis, 1, "stress")
    rolls = stiffness.active_rolls(thesis, 1, 6)
    p, n, q = mem.loads(np.zeros(6), rolls)
    body = mem.body
    loads = body.point_functionals(p, n)
    t_one, u = least_cpu(lambda: body.solve(loads))
    a = stiffness._assembly(stiffness.outline_of(thesis, 1), thesis["pinion.hub_bore_radius_mm"] * 1e-3, stiffness.element_size(thesis))
    K = a.stiffness(*elasticity.lame(thesis["material.youngs_modulus_Pa"], thesis["material.poisson_ratio"], "stress"))
    t_each, per_case = least_cpu(lambda: [spsolve(K, loads[i, body.free].toarray().ravel()) for i in range(6)])
    np.testing.assert_allclose(np.array(per_case).T, u[body.free], rtol=1e-8, atol=1e-12 * np.abs(u).max())
    print(f"\npinion, 6 load cases: one factorisation {t_one * 1e3:.1f} ms (solves) vs spsolve per case "
          f"{t_each * 1e3:.0f} ms -> {t_each / t_one:.0f}x")
    assert t_each > 3 * t_one


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the peak from /proc/self/status")
def test_report_fem_peak_memory():
    code = ("import re, resource, sys; from gearfault import cli; code = cli.main(sys.argv[1:]); "
            "r = resource.getrusage(resource.RUSAGE_SELF); "
            "print(r.ru_utime + r.ru_stime, re.search(r'VmHWM:\\s+(\\d+)', open('/proc/self/status').read()).group(1), "
            "file=sys.stderr); sys.exit(code)")
    done = subprocess.run([sys.executable, "-c", code, "fem", "--profile", "24", "--json"], check=True,
                          capture_output=True, text=True)
    used, peak_kB = done.stderr.split()[-2:]
    cpu_bound, peak_bound = stated(r"24 profile points .*? take under ([\d.]+) s CPU and\s+peak under ([\d.]+) MB",
                                   "the cost of the report's FEM (FEM cross-check)")
    print(f"\n`gearfault fem --profile 24` (the report's FEM): {float(used):.1f} s CPU, peak {int(peak_kB) / 1024:.0f} MB "
          f"(README: under {cpu_bound:g} s and {peak_bound:g} MB)")
    assert float(used) < cpu_bound and int(peak_kB) < peak_bound * 1024
