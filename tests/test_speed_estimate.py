"""engine.speed_estimate: the driving speed refined from a record's mesh harmonics. A simulated
thesis record at a known speed (the independent truth: the simulation's input), stated 1.5 % off,
is refined to within 1e-5 (measured: 2e-6), with grade 6 tooth errors to 1e-4; a stated speed
that agrees is kept; a record
without mesh lines, and a tolerance out of its range, are refused in one line; through
gearfault.diagnose a stated speed 1.5 % off gives the indicators of the exact speed."""
import numpy as np
import pytest

from gearfault.analysis import diagnosis_library as library
from gearfault.engine import speed_estimate
from gearfault.engine.keys import StudyError

TRUE_HZ = 20.13                                   # the thesis pair's 48T gear driving: mesh 966 Hz


@pytest.fixture(scope="module")
def record(thesis):
    """0.1 s of a 1.6 mm pinion crack at TRUE_HZ, 50 kHz, 20 dB white noise (periodic steady state)."""
    st = thesis.with_values({"fault.crack_mm": 1.6, "dynamics.input_speed_Hz": TRUE_HZ,
                             "measurement.sample_rate_Hz": 50000.0, "measurement.noise": "white",
                             "measurement.snr_dB": 20.0, "measurement.seed": 7})
    y, rate = library.record(st, 0.1)
    return library.first(y, rate, 0.1), rate


@pytest.mark.parametrize("off", [1.015, 1 / 1.015])
def test_a_stated_speed_one_and_a_half_percent_off_is_refined(record, off):
    x, rate = record
    out = speed_estimate.refine(x, rate, TRUE_HZ * off, 48)
    assert not out["kept"] and out["stated_Hz"] == pytest.approx(TRUE_HZ * off)
    assert abs(out["refined_Hz"] / TRUE_HZ - 1) < 1e-5          # the issue asks 1e-4; measured 2e-6
    assert out["prominence"] > 100


def test_teeth_with_errors_are_refined_too(thesis):
    """ISO 1328 grade 6 teeth: their pitch and profile errors fill the spectrum between the mesh
    lines, which still stand out (a peak over the band's median alone would not: about 2 times)."""
    st = thesis.with_values({"errors.iso1328_grade": 6, "errors.seed": 5, "dynamics.input_speed_Hz": TRUE_HZ,
                             "measurement.sample_rate_Hz": 50000.0, "measurement.noise": "white",
                             "measurement.snr_dB": 20.0, "measurement.seed": 7})
    y, rate = library.record(st, 0.1)
    out = speed_estimate.refine(library.first(y, rate, 0.1), rate, TRUE_HZ * 1.015, 48)
    assert abs(out["refined_Hz"] / TRUE_HZ - 1) < 1e-4


def test_a_stated_speed_that_agrees_is_kept_and_tolerance_zero_is_exact(record):
    x, rate = record
    assert speed_estimate.refine(x, rate, TRUE_HZ, 48)["refined_Hz"] == TRUE_HZ
    assert speed_estimate.refine(x, rate, TRUE_HZ * 1.015, 48, 0.0)["refined_Hz"] == TRUE_HZ * 1.015


def test_no_mesh_line_in_the_band_is_refused_in_one_line(record):
    x, rate = record
    noise = np.random.default_rng(3).normal(size=x.size)
    with pytest.raises(StudyError, match="--speed-tolerance-percent = 2: no mesh line stands out"):
        speed_estimate.refine(noise, rate, TRUE_HZ, 48)
    with pytest.raises(StudyError, match=r"--speed-tolerance-percent = 20: must be a number in \[0, 10\] %"):
        speed_estimate.refine(x, rate, TRUE_HZ, 48, 20)


def test_diagnose_at_a_stated_speed_off_gives_the_exact_speeds_indicators(thesis, record):
    from gearfault.api import diagnose
    x, rate = record
    exact = diagnose(thesis, x, rate, TRUE_HZ, speed_tolerance_percent=0.0)
    refined = diagnose(thesis, x, rate, TRUE_HZ * 1.015)
    unrefined = diagnose(thesis, x, rate, TRUE_HZ * 1.015, speed_tolerance_percent=0.0)
    assert refined["speed"]["stated_Hz"] == pytest.approx(TRUE_HZ * 1.015)
    assert refined["speed_Hz"] == refined["speed"]["refined_Hz"] == pytest.approx(TRUE_HZ, rel=1e-4)
    for name in ("fm4", "na4", "m6a"):
        assert refined["members"]["pinion"][name] == pytest.approx(exact["members"]["pinion"][name], rel=0.02)
    assert unrefined["members"]["pinion"]["fm4"] < 0.8 * exact["members"]["pinion"]["fm4"]      # smeared


def test_the_cli_refuses_a_tolerance_out_of_range(tmp_path, record):
    from gearfault_cli import assert_one_line_error, run
    x, rate = record
    path = tmp_path / "rec.npz"
    np.savez(path, acc=x)
    assert_one_line_error(run("diagnose", "--signal", str(path), "--rate-Hz", repr(rate), "--speed-Hz", "20",
                              "--speed-tolerance-percent", "-1"), "--speed-tolerance-percent = -1")


def test_harmonic_sum_is_the_direct_transform(rng):
    """S(f) at grid points against the windowed record's DTFT summed over the mesh harmonics
    directly (each phase reduced modulo one turn before the exponential), to 1e-9: the chirp of
    scipy's general czt (w to the power k^2/2) was off by up to 4e-8 on a minute at 50 kHz."""
    rate, teeth = 20000.0, 19
    t = np.arange(200000) / rate
    x = np.sin(2 * np.pi * teeth * 25.1 * t) + 0.3 * np.cos(2 * np.pi * 2 * teeth * 25.1 * t) + rng.normal(size=t.size)
    speeds, S = speed_estimate.harmonic_sum(x, rate, teeth, 24.5, 25.5, 4001)
    y, n = speed_estimate._windowed(x), np.arange(t.size)
    harmonics = speed_estimate.mesh_harmonics(rate, teeth, 25.5)
    for i in (0, 1234, int(np.argmax(S)), 4000):
        direct = sum(abs(np.sum(y * np.exp(-2j * np.pi * ((h * teeth * speeds[i] / rate * n) % 1.0)))) ** 2
                     for h in range(1, harmonics + 1))
        assert S[i] == pytest.approx(direct, rel=1e-9), i
