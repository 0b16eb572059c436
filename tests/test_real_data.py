"""The real-data path: a record in the text layout of the SpectraQuest gearbox records (OpenEI
"Gearbox Fault Diagnosis Data": tab-separated, a tab at each line's end, four accelerometer
columns, no header) is read column by column; engine.replay's record at a varying speed agrees
with the exact Fourier series of the periodic record it replays."""
import numpy as np
import pytest

from gearfault.api import diagnose
from gearfault.engine import recording, replay
from test_diagnose import RATE, SPEED, synthetic


def test_spectraquest_text_layout(thesis, tmp_path):
    x = synthetic()
    table = np.column_stack([x, -x, 2 * x, 0.5 * x])
    path = tmp_path / "b30hz90.txt"
    path.write_text("\n" + "".join("".join(f"{v:.17g}\t" for v in row) + "\n" for row in table) + "\n")
    assert sorted(recording.channels(path)) == ["0", "1", "2", "3"]
    assert np.array_equal(recording.read(path, "2"), 2 * x)
    got = diagnose(thesis, path, RATE, SPEED, column="0")["members"]["pinion"]
    assert got == pytest.approx(diagnose(thesis, x, RATE, SPEED)["members"]["pinion"], rel=1e-12)
    spaced = tmp_path / "named.txt"
    spaced.write_text("acc tacho\n" + "".join(f"{a:.17g} {b:.17g}\n" for a, b in zip(x, -x)))
    assert np.array_equal(recording.read(spaced, "tacho"), -x)


def test_replay_matches_the_fourier_series():
    """At constant speed the replay is the record repeated (sample for sample); at a varying one
    it is the record's Fourier series at the warped times within the linear reading's bound."""
    rate, n = 1000.0, 200
    rng = np.random.default_rng(3)
    period = np.fft.irfft(rng.normal(size=n // 2 + 1) * (np.arange(n // 2 + 1) < 0.4 * n), n=n)
    t = np.linspace(0, 1, 100001)
    speed = np.gradient(replay.warp(t, 0.05, 2.0), t)                        # tau' = 1 + a sin(2 pi f_v t)
    assert speed == pytest.approx(1 + 0.05 * np.sin(2 * np.pi * 2.0 * t), abs=1e-4)
    x, tacho = replay.replay(period, rate, 1.0, 5.0, variation=0.0)
    assert np.allclose(x, np.tile(period, 5), atol=1e-12)
    x, tacho = replay.replay(period, rate, 1.0, 5.0, variation=0.05, variation_Hz=2.0)
    tau = replay.warp(np.arange(x.size) / rate, 0.05, 2.0)
    k = np.arange(n // 2 + 1)
    c = np.fft.rfft(period) / n * np.where((k == 0) | (2 * k == n), 1, 2)
    exact = (np.exp(2j * np.pi * np.outer(tau * rate / n, k)) * c).real.sum(axis=1)
    bound = 0.5 * (np.pi * 0.4 / replay.OVERSAMPLE) ** 2 * np.abs(c).sum()
    assert np.max(np.abs(x - exact)) < bound
    rising = np.flatnonzero((tacho[:-1] < 0.5) & (tacho[1:] >= 0.5))
    assert rising.size == 5 and replay.warp(rising[-1] / rate, 0.05, 2.0) * 5 == pytest.approx(5 - 0.0118, abs=0.006)
