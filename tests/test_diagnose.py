"""gearfault.diagnose and ``gearfault diagnose``: records read from every format give the numbers
of the same samples passed as an array; bad records are refused in one line (exit 2); a simulated
cracked record scores above the healthy one through the command line."""
import json

import numpy as np
import pytest

import gearfault
from gearfault.api import diagnose
from gearfault.engine import recording
from gearfault_cli import assert_one_line_error, run

RATE, SPEED = 20000.0, 20.0                # the thesis pair: 48T gear driving, mesh 960 Hz


def synthetic(seconds=1.0, seed=0):
    """Mesh harmonics, a once-per-pinion-revolution pulse train and noise, in [-1, 1]."""
    t = np.arange(int(seconds * RATE)) / RATE
    f_p = SPEED * 48 / 19
    x = np.cos(2 * np.pi * 960 * t) + 0.3 * np.cos(2 * np.pi * 1920 * t + 1)
    x += 0.5 * np.exp(-0.5 * (((t * f_p) % 1 - 0.3) * 2000) ** 2)
    x += np.random.default_rng(seed).normal(0, 0.05, t.size)
    return x / (1.1 * np.abs(x).max())


def write(path, x):
    suffix = path.suffix
    if suffix == ".csv":
        np.savetxt(path, np.column_stack([np.arange(x.size) / RATE, x]), delimiter=",", header="t_s,acc", comments="")
    elif suffix == ".npz":
        np.savez(path, acc=x)
    elif suffix == ".mat":
        from scipy.io import savemat
        savemat(path, {"acc": x})
    elif suffix == ".wav":
        from scipy.io import wavfile
        wavfile.write(path, int(RATE), (x * 32000).astype(np.int16))
    else:
        pa = pytest.importorskip("pyarrow")
        import pyarrow.parquet as pq
        pq.write_table(pa.table({"acc": x}), path)


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".mat", ".wav", ".parquet"])
def test_every_format_gives_the_numbers_of_its_samples(thesis, tmp_path, suffix):
    x = synthetic()
    path = tmp_path / f"rec{suffix}"
    write(path, x)
    column = {".csv": "acc", ".wav": None}.get(suffix, None)
    got = diagnose(thesis, path, RATE, SPEED, column=column)
    samples = (x * 32000).astype(np.int16) if suffix == ".wav" else x
    want = diagnose(thesis, samples, RATE, SPEED)
    for member in ("pinion", "gear"):
        for name, value in want["members"][member].items():
            assert got["members"][member][name] == pytest.approx(value, rel=1e-9, abs=1e-12), (member, name)
    assert got["members"]["gear"]["revolutions"] == 20 and got["members"]["pinion"]["revolutions"] == 50


def test_the_pulse_member_stands_out(thesis):
    """The pulse once per pinion revolution: the pinion's FM4 far above Gaussian 3; without it, near 3."""
    x = synthetic()
    t = np.arange(x.size) / RATE
    clean = np.cos(2 * np.pi * 960 * t) + np.random.default_rng(1).normal(0, 0.05, t.size)
    assert diagnose(thesis, x, RATE, SPEED)["members"]["pinion"]["fm4"] > 10
    assert diagnose(thesis, clean, RATE, SPEED)["members"]["pinion"]["fm4"] == pytest.approx(3, abs=0.5)


def bad(kind):
    x = synthetic()
    if kind == "nan":
        x[1234] = np.nan
    elif kind == "clipped":
        x[500:504] = x.max()
    elif kind == "short":
        x = x[:int(RATE / (SPEED * 48 / 19) / 2)]
    elif kind == "constant":
        x = np.ones(x.size)
    return x


@pytest.mark.parametrize("kind, rate, needle", [("nan", RATE, "not finite"), ("clipped", RATE, "clipped"),
                                                ("short", RATE, "shorter than one revolution of the slower member"),
                                                ("constant", RATE, "constant"), ("ok", 2000.0, "--rate-Hz = 2000")])
def test_bad_records_one_line_exit_2(tmp_path, kind, rate, needle):
    path = tmp_path / "rec.npz"
    np.savez(path, acc=bad(kind))
    done = run("diagnose", "--signal", str(path), "--rate-Hz", str(rate), "--speed-Hz", str(SPEED))
    assert_one_line_error(done, needle)


def test_file_errors_one_line(tmp_path):
    two = tmp_path / "two.npz"
    np.savez(two, a=synthetic(), b=synthetic())
    assert_one_line_error(run("diagnose", "--signal", str(two), "--rate-Hz", "20000", "--speed-Hz", "20"), "2 channels")
    assert_one_line_error(run("diagnose", "--signal", str(two), "--column", "c", "--rate-Hz", "20000",
                              "--speed-Hz", "20"), "--column = c")
    wav = tmp_path / "r.wav"
    write(wav, synthetic())
    assert_one_line_error(run("diagnose", "--signal", str(wav), "--rate-Hz", "10000", "--speed-Hz", "20"),
                          "sampled at 20000 Hz")
    assert_one_line_error(run("diagnose", "--signal", str(tmp_path / "x.xlsx"), "--rate-Hz", "1e4", "--speed-Hz", "20"),
                          "unknown format")
    assert_one_line_error(run("diagnose", "--signal", str(tmp_path / "none.csv"), "--rate-Hz", "1e4", "--speed-Hz", "20"),
                          "no such file")
    assert_one_line_error(run("diagnose", "--signal", str(two), "--rate-Hz", "1e4", "--speed-Hz", "-3"), "--speed-Hz = -3")


def test_clip_detector_counts_the_longest_extreme_run():
    x = np.array([0.0, 1.0, 1.0, 0.2, -1.0, -1.0, -1.0, 0.0])
    assert recording.clipped_run(x) == 3
    assert recording.clipped_run(np.sin(np.arange(1000) * 0.1)) == 1


def test_simulated_crack_through_the_command_line(thesis, tmp_path):
    """Simulated thesis records saved as .npz and diagnosed by the command line (--json): the
    1.6 mm pinion crack raises the pinion's FM4 and NA4 above the healthy pair's."""
    out = {}
    for crack in (0.0, 1.6):
        study = thesis.with_values({"fault.crack_mm": crack}) if crack else thesis
        acc = gearfault.simulate(study, duration_s=6 * 19 / 960).measured["acceleration"]   # 6 pinion revolutions
        rate = 1.0 / (acc.index[1] - acc.index[0])
        path = tmp_path / f"sim{crack}.npz"
        np.savez(path, acceleration_m_s2=acc.to_numpy())
        done = run("diagnose", "--signal", str(path), "--rate-Hz", repr(float(rate)), "--speed-Hz", "20", "--json")
        assert done.returncode == 0, done.stderr
        out[crack] = json.loads(done.stdout)["members"]["pinion"]
    assert out[1.6]["revolutions"] == out[0.0]["revolutions"] == 6
    assert out[1.6]["fm4"] > 1.2 * out[0.0]["fm4"] and out[1.6]["na4"] > 1.2 * out[0.0]["na4"]


def test_validate_beside_a_record_is_checked_before_any_work(tmp_path):
    """--validate with a record needs --snr-dB, and --records a count: one line, exit 2, nothing read."""
    missing = tmp_path / "none.csv"                      # not read: the options are refused first
    assert_one_line_error(run("diagnose", "--signal", str(missing), "--rate-Hz", "1e4", "--speed-Hz", "20", "--validate"),
                          "--validate: with a record it needs --snr-dB")
    assert_one_line_error(run("diagnose", "--signal", str(missing), "--rate-Hz", "1e4", "--speed-Hz", "20", "--snr-dB",
                              "20", "--validate", "--records", "0"), "--records = 0")


WRONG_VALUES = ("x", ["a"], {"a": 1}, float("nan"), (1, 2), np.array([1.0, 2.0]))


@pytest.mark.parametrize("name", ["signal", "rate_Hz", "speed_Hz", "column", "snr_dB", "draws", "tacho", "tacho_column",
                                  "tacho_member", "report", "validate", "tacho_angle_deg", "workers",
                                  "speed_tolerance_percent", "baseline"])
def test_every_argument_of_the_wrong_type_gives_a_result_or_one_line_naming_it(thesis, name, tmp_path, monkeypatch):
    """api.diagnose with one argument a string, list, dict, NaN, tuple or array where it does not
    belong (a clean 960 Hz mesh line otherwise): a result (the argument is unused, or "x" a valid
    report folder, in a temporary working folder), or a StudyError of one line naming the
    argument's option — never another exception."""
    monkeypatch.chdir(tmp_path)
    rate = 20000.0
    t = np.arange(int(0.2 * rate)) / rate
    x = np.cos(2 * np.pi * 960 * t) + np.random.default_rng(0).normal(0, 0.1, t.size)
    option = "--" + name.replace("_", "-")
    for value in WRONG_VALUES:
        kwargs = {"signal": x, "rate_Hz": rate, "speed_Hz": 20.0, name: value}
        try:
            out = diagnose(thesis, **kwargs)
        except gearfault.StudyError as err:
            message = str(err)
            assert "\n" not in message and message.startswith(option), (name, value, message)
        else:
            assert out["members"], (name, value)
