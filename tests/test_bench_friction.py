"""Benchmark (``invoke bench``): sliding friction (dynamics.friction = constant) beside the
frictionless model, in CPU time (time.process_time), figures printed, the ratio asserted: the
README's bound ("Sliding friction"), read from it (issue 14 item 6 asked for at most 3x per
simulated second)."""

import pytest

from cpu_timing import least_cpu, per_simulated_second, stream
from readme_bounds import stated
from gearfault.engine import dynamics

pytestmark = pytest.mark.bench


@pytest.mark.parametrize("case", [{}, {"fault.crack_mm": 1.6, "fault.pitting": "moderate"},
                                  {"fault.crack_percent": 70.0, "fault.pitting": "severe", "dynamics.contact": "separation"}])
def test_friction_costs_at_most_three_times_per_simulated_second(thesis, case):
    """Per simulated second (slope over durations, each duration timed for both models in turn,
    least of three, tables built first); the exact-step tables built afresh, side by side."""
    base = thesis.with_values(case)
    models = {"none": base, "constant": base.with_values({"dynamics.friction": "constant",
                                                          "dynamics.friction_coefficient": 0.05})}

    def fresh(st):
        dynamics._TABLES.clear()
        dynamics.tables(st)
    build = {name: least_cpu(lambda: fresh(st), 2)[0] for name, st in models.items()}
    for st in models.values():
        dynamics.tables(st)
    per_second = per_simulated_second(models, [0.4, 0.8, 1.2, 1.6], stream)
    ratio = per_second["constant"] / per_second["none"]
    print(f"\n{case or 'healthy'}: per simulated second (CPU) none {per_second['none'] * 1e3:.1f} ms, "
          f"friction {per_second['constant'] * 1e3:.1f} ms ({ratio:.2f}x); tables none {build['none']:.3f} s, "
          f"friction {build['constant']:.3f} s")
    bound, = stated(r"Friction costs under ([\d.]+)× the frictionless model per simulated second",
                    "the cost of friction (Sliding friction)")
    assert ratio < bound
