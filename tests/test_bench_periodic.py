"""Benchmarks of the periodic steady state (issue 22's cost bounds, 1x and 3x, with a tenth for
timing noise): a linear case's orbit plus its two-revolution record against the fixed-settle
transient it replaces (0.05 s of settling from static equilibrium, then the record); a
separating (shooting) case; and the cost per speed of `response` against the time-marched sweep
of earlier versions (each speed marched 0.02 s from the previous state, then recorded). The
bounds are the README's ("Steady state and stability"), read from it. CPU time, the tables
built in every run (caches cleared), the better of 3 runs."""
import time

import numpy as np
import pytest

from readme_bounds import stated
from gearfault import api
from gearfault.engine import dynamics

pytestmark = pytest.mark.bench


def readme_bounds():
    """{"linear", "shooting", "response"}: the README's cost ratios of the steady state."""
    return dict(zip(("linear", "shooting", "response"), stated(
        r"a linear case's orbit and record cost at most ([\d.]+)× the fixed-settle transient .*?"
        r"a shooting case at most ([\d.]+)× it; a `response` speed on continued orbits costs under "
        r"([\d.]+)× a time-marched one", "the steady state's cost (Steady state and stability)")))


def _clear():
    for cache in (dynamics._TABLES, dynamics._RESPONSES, dynamics._STEADY):
        cache.clear()


def _cpu(fn, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        _clear()
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


@pytest.mark.parametrize("name, values, kind", [
    ("linear, 2.66 mm crack", {"fault.crack_mm": 2.66}, "linear"),
    ("separation, 3.72 mm crack + moderate pits", {"fault.crack_mm": 3.72, "fault.pitting": "moderate",
                                                   "dynamics.contact": "separation"}, "shooting")])
def test_steady_state_costs_no_more_than_the_settled_transient(thesis, name, values, kind):
    bound = readme_bounds()[kind]
    st = thesis.with_values(values)
    duration = 2 * dynamics.timing(st)["fault_revolution_s"]
    old = st.with_values({"dynamics.steady_state": "transient", "dynamics.settle_s": 0.05})
    new_cpu = _cpu(lambda: dynamics.simulate(st, duration))
    old_cpu = _cpu(lambda: dynamics.simulate(old, duration))
    a, b = dynamics.simulate(st, duration), dynamics.simulate(old, duration)
    print(f"\n{name}: periodic steady state {new_cpu * 1e3:.1f} ms, 0.05 s settle + record {old_cpu * 1e3:.1f} ms "
          f"CPU ({new_cpu / old_cpu:.2f}x; bound {bound}x); records differ by "
          f"{np.abs(a.displacement - b.displacement).max() / np.abs(a.displacement).max():.1e} of the peak")
    assert new_cpu <= bound * old_cpu
    assert np.allclose(a.displacement, b.displacement, rtol=0, atol=1e-3 * np.abs(a.displacement).max())


def test_response_cost_per_speed_against_the_time_marched_sweep(thesis):
    st = thesis.with_values({"dynamics.preset": "corrected", "load.driving_torque_Nm": 10.0,
                             "dynamics.mesh_damping_ratio": 0.02, "dynamics.contact": "backlash",
                             "dynamics.backlash_um": 20.0})
    speeds = list(np.linspace(50.0, 80.0, 8))

    def marched():
        x = None
        for f in speeds + speeds[::-1]:
            s = st.with_values({"dynamics.input_speed_Hz": float(f)})
            x = dynamics.simulate(s, 4 * dynamics.timing(s)["fault_revolution_s"], settle_s=0.02, x0=x).final_state

    new_cpu = _cpu(lambda: api.response(st, 50.0, 80.0, 8), 1) / 16
    old_cpu = _cpu(marched, 1) / 16
    print(f"\nresponse, backlash at light load: {new_cpu * 1e3:.1f} ms per speed on periodic orbits, "
          f"{old_cpu * 1e3:.1f} ms time-marched ({new_cpu / old_cpu:.2f}x)")
    assert new_cpu < readme_bounds()["response"] * old_cpu
