"""Computed order tracking (engine.condition.pulse_times, OrderTracker; ``diagnose --tacho``): a
simulated cracked thesis record at constant speed, time-warped to a speed varying +-5 % and
diagnosed with its tacho, gives the pinion's synchronous average and indicators of the unwarped
record, evaluated exactly (its Fourier series) at the same shaft angles; without the tacho the
average is smeared. Bad tachos are refused in one line (exit 2)."""
import json

import numpy as np
import pytest

import gearfault
from gearfault.api import diagnose
from gearfault.engine import condition, replay
from gearfault.engine.keys import StudyError
from gearfault_cli import assert_one_line_error, run

SPEED, WARP_HZ, WARP = 20.0, 1.0, 0.05      # the gear (driving, 48T) at 20 Hz +- 5 %, a 1 Hz sine
F_P = SPEED * 48 / 19                       # the pinion's mean speed
PULSE_WIDTH = 0.01                          # the tacho's Gaussian pulse, standard deviation in revolutions


def warp(t):
    """tau(t): the time of the constant-speed record at time t of the warped one."""
    return replay.warp(t, WARP, WARP_HZ)


def pulses(turns):
    return replay.pulses(turns, PULSE_WIDTH)


@pytest.fixture(scope="module")
def record(thesis):
    """(rate, exact(tau), warped record, its tacho): one simulated pinion revolution of the 1.6 mm
    pinion crack (periodic: a steady state), its Fourier series evaluated at any time."""
    study = thesis.with_values({"fault.crack_mm": 1.6, "measurement.sample_rate_Hz": 20000.0})
    acc = gearfault.simulate(study, duration_s=1 / F_P).measured["acceleration"]
    y = acc.to_numpy()
    rate = 1.0 / (acc.index[1] - acc.index[0])
    k = np.arange(y.size // 2 + 1)
    weights = np.where((k == 0) | (2 * k == y.size), 1.0, 2.0) * np.fft.rfft(y) / y.size

    def exact(tau):
        return np.concatenate([(np.exp(2j * np.pi * np.outer(c * F_P % 1.0, k)) * weights).real.sum(axis=1)
                               for c in np.array_split(tau, 40)])
    t = np.arange(int(1.0 * rate)) / rate                # one warp period: 20 gear revolutions
    return rate, exact, exact(warp(t)), pulses(SPEED * warp(t))


def test_the_tacho_undoes_a_varying_speed(thesis, record):
    rate, exact, x, tacho = record
    tracked = diagnose(thesis, x, rate, tacho=tacho)
    assert tracked["tacho"]["speed_min_Hz"] < 0.96 * SPEED and tracked["tacho"]["speed_max_Hz"] > 1.04 * SPEED
    assert tracked["speed_Hz"] == pytest.approx(SPEED, rel=0.002)
    average = tracked["signals"]["pinion"]["average"]
    q = average.size
    origin = warp(tracked["tacho"]["first_pulse_s"])     # the constant-speed time of the first pulse
    want = exact(origin + np.arange(q) / (q * F_P))       # the unwarped pinion revolution from there
    rms = np.std(want)
    assert np.sqrt(np.mean((average - want) ** 2)) < 0.01 * rms
    reference = condition.metrics(want, 19)
    got = tracked["members"]["pinion"]
    for name in ("rms", "crest_factor", "kurtosis", "fm4", "na4", "m6a", "m8a", "energy_ratio",
                 "sideband_level_factor"):
        assert got[name] == pytest.approx(reference[name], rel=0.01), name
    assert reference["fm4"] > 5                           # the crack stands out
    flat = diagnose(thesis, x, rate, SPEED)["members"]["pinion"]      # constant speed assumed: smeared
    assert flat["rms"] < 0.5 * reference["rms"] and flat["fm4"] < 0.5 * reference["fm4"]


def test_at_constant_speed_tracking_is_the_synchronous_average(thesis, record):
    """Two implementations: at a constant speed the order-tracked average (pulse times, splines) is
    the FFT path's (condition.synchronous_average), turned to the angle of the first pulse."""
    rate, exact, x, _ = record
    t = np.arange(x.size) / rate
    steady = exact(t)
    tracked = diagnose(thesis, steady, rate, tacho=pulses(SPEED * t))
    fft_path = diagnose(thesis, steady, rate, SPEED)
    a, b = (d["signals"]["pinion"]["average"] for d in (fft_path, tracked))
    assert a.size == b.size
    k = np.arange(a.size // 2 + 1)
    turned = np.fft.irfft(np.fft.rfft(a) * np.exp(2j * np.pi * k * F_P * tracked["tacho"]["first_pulse_s"]), n=a.size)
    error = np.sqrt(np.mean((turned - b) ** 2)) / np.std(a)
    assert error < 0.01
    assert tracked["speed_Hz"] == pytest.approx(SPEED, rel=1e-6)


def test_a_tacho_on_the_pinion_gives_the_same_average(thesis, record):
    """The stated member: pulses once per pinion revolution give the pinion's average of the gear's
    tacho, shifted by the pinion angle between their first pulses."""
    rate, exact, x, tacho = record
    t = np.arange(x.size) / rate
    by_gear = diagnose(thesis, x, rate, tacho=tacho)
    by_pinion = diagnose(thesis, x, rate, tacho=pulses(F_P * warp(t)), tacho_member="pinion")
    assert by_pinion["speed_Hz"] == pytest.approx(by_gear["speed_Hz"], rel=1e-3)
    a, b = (d["signals"]["pinion"]["average"] for d in (by_gear, by_pinion))
    shift = (warp(by_pinion["tacho"]["first_pulse_s"]) - warp(by_gear["tacho"]["first_pulse_s"])) * F_P
    k = np.arange(a.size // 2 + 1)
    a_shifted = np.fft.irfft(np.fft.rfft(a) * np.exp(2j * np.pi * k * shift), n=a.size)
    assert np.sqrt(np.mean((a_shifted - b) ** 2)) < 0.01 * np.std(a)


def test_pulse_times_sub_sample():
    """A tacho of triangular pulses: each rising crossing of the mid level is on a straight flank,
    so the linear interpolation is exact; a dip below the mid level (not below the lower quarter)
    on a pulse's top does not count twice."""
    rate = 1000.0
    starts = np.array([100.3, 1100.7, 2101.1, 3100.2])       # pulse starts, in samples
    i = np.arange(4000.0)
    p = np.zeros(i.size)
    for s in starts:
        p += np.clip(1 - np.abs(i - s - 10) / 10, 0, None)     # rises from s to s + 10
    level = 0.5 * p.max()
    p[int(starts[1]) + 13] = 0.4                                 # the dip: a second rising crossing after it
    assert np.sum((p[:-1] < level) & (p[1:] >= level)) == 5
    got = condition.pulse_times(p, rate)
    assert got == pytest.approx((starts + 10 * level) / rate, abs=1e-12)


def test_tacho_refusals_one_line(thesis, tmp_path, record):
    """Each refusal is one line naming the option (StudyError); one through the command line (exit 2)."""
    rate, _, x, tacho = record
    turns = SPEED * warp(np.arange(x.size) / rate)
    missing = np.where((turns > 9.5) & (turns < 10.5), 0.0, tacho)     # the pulse of one revolution lost
    for bad, needle in ((np.zeros(x.size), "--tacho: 0 pulses"), (tacho * (turns < 2.5), "--tacho: 2 pulses"),
                        (missing, "irregular pulses: revolution 9 lasts 0.0995"), (tacho[:-10], "both channels must be sampled"),
                        (np.where(turns > 5, np.nan, tacho), "not finite")):
        with pytest.raises(StudyError, match=needle) as err:
            diagnose(thesis, x, rate, tacho=bad)
        assert "\n" not in str(err.value)
    for kwargs, needle in (({"speed_Hz": 50.0}, "--speed-Hz = 50"), ({}, "--speed-Hz: needed without a tacho"),
                           ({"tacho_column": "tacho"}, "--tacho-column: names a channel of the signal's file")):
        with pytest.raises(StudyError, match=needle):
            diagnose(thesis, x, rate, **({"tacho": tacho} if "speed_Hz" in kwargs else {}), **kwargs)
    for member in ("ring", ["pinion"], 1):                                           # a name, not a hashable look-alike
        with pytest.raises(StudyError, match=r"--tacho-member = .*: one of pinion, gear"):
            diagnose(thesis, x, rate, tacho=tacho, tacho_member=member)
    with pytest.raises(StudyError, match="--signal: 1 samples are not finite"):      # the record checked first
        diagnose(thesis, np.where(np.arange(x.size) == 7, np.nan, x), rate, tacho=tacho)
    path = tmp_path / "rec.npz"
    np.savez(path, acc=x, missing=missing)
    assert_one_line_error(run("diagnose", "--signal", f"{path}", "--column", "acc", "--rate-Hz", repr(float(rate)),
                              "--tacho", f"{path}:nope"), "--tacho-column = nope")


def test_tacho_through_the_command_line(thesis, tmp_path, record):
    """--tacho FILE:COLUMN and --tacho-column (a channel of the signal's file) give the numbers of
    the API with the arrays; --speed-Hz, optional, is the tacho's mean; --report writes the
    diagnosis report."""
    rate, _, x, tacho = record
    rec, tac = tmp_path / "rec.npz", tmp_path / "tacho.npz"
    np.savez(rec, acc=x, tacho=tacho)
    np.savez(tac, keyphasor=tacho)
    want = diagnose(thesis, x, rate, tacho=tacho)
    assert diagnose(thesis, rec, rate, column="acc", tacho_column="tacho")["members"] == want["members"]
    done = run("diagnose", "--signal", f"{rec}", "--column", "acc", "--rate-Hz", repr(float(rate)), "--json",
               "--tacho", f"{tac}:keyphasor", "--speed-Hz", "20", "--report", f"{tmp_path / 'report'}")
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    assert got["report"] == f"{tmp_path / 'report'}"
    assert json.loads((tmp_path / "report" / "diagnosis.json").read_text())["tacho"]["pulses"] == got["tacho"]["pulses"]
    pypdf = pytest.importorskip("pypdf")
    text = " ".join(p.extract_text() for p in pypdf.PdfReader(tmp_path / "report" / "report.pdf").pages)
    assert "Diagnosis of a vibration record" in text and "order-tracked by its tacho" in " ".join(text.split())
    assert got["speed_Hz"] == pytest.approx(want["speed_Hz"], rel=1e-12)
    assert got["members"]["pinion"]["fm4"] == pytest.approx(want["members"]["pinion"]["fm4"], rel=1e-9)


def test_the_inference_reads_the_order_tracked_features(thesis, record):
    """The inference's features of the warped record with its tacho (two gear revolutions, as the
    library's window: five pinion revolutions) are the constant-speed record's over as long a
    window; the warped record read at a constant speed gives others. The pinion's features are
    compared: the record repeats every pinion revolution, so the gear's average of two gear
    revolutions depends on where it starts (the first pulse, or t = 0)."""
    from gearfault.analysis import diagnosis_library as library
    rate, exact, x, tacho = record
    study = thesis.with_values({"fault.crack_mm": 1.6})
    window = 2 / SPEED
    tracker = condition.OrderTracker(x, rate, condition.pulse_times(tacho, rate))
    tracked = library.windowed({"pinion": (tracker, 48 / 19), "gear": (tracker, 1.0)}, study, SPEED, window)
    assert {m: t[2] for m, t in tracked.items()} == {"pinion": 5, "gear": 2}
    steady = exact(np.arange(x.size) / rate)
    want = library.features(library.first(steady, rate, window), rate, study, SPEED)
    got = library.features(library.first(x, rate, window), rate, study, SPEED, tracked)
    smeared = library.features(library.first(x, rate, window), rate, study, SPEED)
    pinion = slice(0, len(library.FEATURES))
    assert library.MEMBERS[0] == "pinion"
    assert np.abs(got - want)[pinion].max() < 0.08
    assert np.abs(smeared - want)[pinion].max() > 0.5
