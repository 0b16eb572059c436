"""Benchmark (``invoke bench``): synchronous averages and indicators of both members of the
thesis pair from a 60 s record at 50 kHz (3,000,000 samples), in CPU time (time.process_time);
the README's bounds ("Diagnosis"), read from it: at a stated constant speed (refined from the
record) and order-tracked by a tacho (issue 26's bound, 2 s)."""

import numpy as np
import pytest

from cpu_timing import least_cpu
from readme_bounds import stated
from gearfault.api import diagnose
from gearfault.engine import replay

pytestmark = pytest.mark.bench


def readme_bounds_s():
    """{"stated", "tacho"}: the README's bounds on the averages and indicators of a 60 s record
    at 50 kHz (s CPU), at a stated speed and with a tacho."""
    return dict(zip(("stated", "tacho"), stated(r"both members of a 60 s record at 50 kHz take under ([\d.]+) s CPU at "
                                                r"a stated constant speed .*? and under ([\d.]+) s order-tracked by a tacho",
                                                "the cost of a minute's diagnosis (Diagnosis)")))


def test_diagnose_a_minute_at_50_kHz(thesis):
    """A constant 20 Hz stated, refined from the record first (engine.speed_estimate, a
    harmonic-summed chirp-z periodogram: most of the time), then averages and indicators."""
    rate = 50_000.0
    t = np.arange(int(60 * rate)) / rate
    x = np.cos(2 * np.pi * 960 * t) + np.random.default_rng(0).normal(0, 0.1, t.size)
    diagnose(thesis, x[:100_000], rate, 20.0)                  # imports (scipy.fft, scipy.signal) once
    cpu, out = least_cpu(lambda: diagnose(thesis, x, rate, 20.0), 3)
    print(f"diagnose of 60 s at 50 kHz: {cpu:.3f} s CPU")
    assert out["members"]["gear"]["revolutions"] == 1200
    assert cpu < readme_bounds_s()["stated"]


def test_diagnose_a_minute_at_50_kHz_with_a_tacho(thesis):
    """The same minute at a speed varying +-5 % (a 0.5 Hz sine) with its tacho (a pulse per gear
    revolution): pulse times, order tracking of both members, averages and indicators."""
    rate = 50_000.0
    t = np.arange(int(60 * rate)) / rate
    turns = 20.0 * (t + 0.05 / np.pi * (1 - np.cos(np.pi * t)))              # gear revolutions
    x = np.cos(2 * np.pi * 48 * turns) + np.random.default_rng(0).normal(0, 0.1, t.size)
    tacho = replay.pulses(turns)
    diagnose(thesis, x[:100_000], rate, tacho=tacho[:100_000])
    cpu, out = least_cpu(lambda: diagnose(thesis, x, rate, tacho=tacho), 3)
    print(f"diagnose of 60 s at 50 kHz with a tacho: {cpu:.3f} s CPU")
    assert out["members"]["gear"]["revolutions"] == 1199 and out["speed_Hz"] == pytest.approx(20.0, rel=1e-3)
    assert cpu < readme_bounds_s()["tacho"]
