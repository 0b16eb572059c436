"""Benchmark (``invoke bench``): the diagnosis's validation on held-out records of the thesis pair
(200 records at 20 dB: healthy, a 1.6 mm pinion crack, moderate pinion pitting, both; each also
at a stated speed off within 2 %, refined), recomputed and
compared with the run pinned in tests/pinned/diagnosis_validation.json (the README's
table; `invoke diagnosis-validation` writes it for every run of tasks.DIAGNOSIS_RUNS); the check
of issue 26: the fault type right and the 90 % interval holding the true severity in about 90 %
of the records; a diagnosis with the library cached within the README's bound ("Diagnosis"),
read from it."""
import json
from pathlib import Path

import pytest

from readme_bounds import stated
from gearfault.analysis import inference

pytestmark = pytest.mark.bench

PINNED = Path(__file__).resolve().parent / "pinned" / "diagnosis_validation.json"


def readme_cached_bound_s():
    """The README's bound on a diagnosis with the library cached (s CPU)."""
    return stated(r"a diagnosis with the library cached takes at most ([\d.]+) s CPU",
                  "the cost of a cached diagnosis (Diagnosis, Costs)")[0]


def test_thesis_validation_is_the_pinned_one(thesis):
    pinned = json.loads(PINNED.read_text())["thesis pair"]
    v = inference.validate(thesis, records=pinned["records"], snr=20.0, mismatch_records=3)
    print(f"thesis validation: accuracy {v['accuracy']:.3f}, coverage {v['coverage90']:.3f}, {v['cpu_s']:.0f} s CPU "
          f"(library {v['library']['cpu_s']:.0f} s, cached {v['library']['cached']})")
    assert v["confusion"] == pinned["confusion"]
    assert v["coverage90"] == pytest.approx(pinned["coverage90"])
    assert v["severity_mae"]["crack"]["value"] == pytest.approx(pinned["severity_mae"]["crack"]["value"], rel=1e-6)
    assert v["accuracy"] >= 0.95
    assert 0.85 <= v["coverage90_by_kind"]["crack"] <= 0.97
    stated, pinned_stated = v["stated_speed"], pinned["stated_speed"]            # a stated speed off within 2 %
    assert stated["refined"]["confusion"] == pinned_stated["refined"]["confusion"]
    assert stated["speed_error_max"] == pytest.approx(pinned_stated["speed_error_max"], rel=1e-6)
    assert stated["refused"] == stated["speed_wrong"] == 0 and stated["speed_error_max"] < 1e-4


def test_a_cached_diagnosis_takes_seconds(thesis):
    """infer on a 1.6 mm crack record with the thesis library cached (the first diagnosis builds
    it: its CPU time is the pinned run's "library" "cpu_s"): within the README's bound."""
    import time
    from gearfault.analysis import diagnosis_library as library
    st, speed = library.nuisance(thesis.with_values({"fault.crack_mm": 1.6}), 50000.0, (18.0, 22.0),
                                 library.HELD_OUT_SEEDS + 99)
    y, _ = library.record(st, 0.1)                                 # at measurement.sample_rate_Hz = 50 kHz
    inference.infer(thesis, y, 50000.0, speed, 20.0)               # builds or reads the library
    start = time.process_time()
    out = inference.infer(thesis, y, 50000.0, speed, 20.0)
    cpu = time.process_time() - start
    print(f"cached diagnosis: {cpu:.2f} s CPU; library {out['library']}")
    assert out["library"]["cached"] and out["most_probable"] == "crack (pinion)"
    assert cpu <= readme_cached_bound_s()


def test_a_cached_diagnosis_with_a_tacho_locates_the_tooth(thesis):
    """A 1.6 mm pinion crack on tooth 5 (the tooth-0 record 5 mesh periods later: tests/test_tooth_location.py),
    replayed at +-2 % speed with 20 dB noise and a tacho on the pinion, diagnosed through api.diagnose
    with the library cached: the crack, on tooth 5, within the README's bound."""
    import time

    import numpy as np

    from gearfault.analysis import diagnosis_library as library
    from gearfault.api import diagnose
    from gearfault.engine import replay
    f_p = 20.0 * 48 / 19
    y, rate = library.record(thesis.with_values({**library.HEALTHY, "fault.crack_mm": 1.6,
                                                 "measurement.sample_rate_Hz": 50000.0}), 1 / f_p)
    Y = np.fft.rfft(y)
    Y[-1] = 0.0
    y5 = np.fft.irfft(Y * np.exp(-2j * np.pi * np.fft.rfftfreq(y.size, 1 / rate) * 5 / (19 * f_p)), n=y.size)
    x, tacho = replay.replay(y5, rate, 1.0, f_p, variation=0.02, variation_Hz=1.0, snr_dB=20, seed=3)
    diagnose(thesis, x, rate, tacho=tacho, tacho_member="pinion", snr_dB=20)      # builds or reads the library
    start = time.process_time()
    inf = diagnose(thesis, x, rate, tacho=tacho, tacho_member="pinion", snr_dB=20)["inference"]
    cpu = time.process_time() - start
    print(f"cached diagnosis with a tacho: {cpu:.2f} s CPU")
    assert inf["library"]["cached"] and inf["most_probable"] == "crack (pinion)"
    assert inf["hypotheses"]["crack (pinion)"]["tooth"]["index"] == 5
    assert cpu <= readme_cached_bound_s()


BASELINE_RUN = "thesis pair, ISO 1328 grade 6 teeth, with a baseline record"


def test_baseline_validation_is_the_pinned_one(thesis):
    """The grade 6 thesis pair with a baseline record (analysis.baseline; tasks.DIAGNOSIS_RUNS):
    held-out pairs recomputed on the (cached) library of pairs give the pinned confusion matrix,
    coverage and crack MAE."""
    pinned = json.loads(PINNED.read_text())[BASELINE_RUN]
    st = thesis.with_values({"errors.iso1328_grade": 6})
    v = inference.validate(st, records=pinned["records"], snr=20.0, mismatch_records=0, draws=6, baseline=True)
    print(f"baseline validation: accuracy {v['accuracy']:.3f}, coverage {v['coverage90']:.3f}, {v['cpu_s']:.0f} s CPU "
          f"(library {v['library']['cpu_s']:.0f} s, cached {v['library']['cached']})")
    assert v["confusion"] == pinned["confusion"]
    assert v["coverage90"] == pytest.approx(pinned["coverage90"])
    assert v["severity_mae"]["crack"]["value"] == pytest.approx(pinned["severity_mae"]["crack"]["value"], rel=1e-6)


def test_a_cached_diagnosis_against_a_baseline_takes_seconds(thesis):
    """A held-out 1.6 mm pinion crack pair of grade 6 teeth (analysis.baseline.pair) diagnosed
    through api.diagnose with its baseline, the library of pairs cached: a fault of the pinion (the
    validation confuses pinion cracks and pitting: README), within the README's bound."""
    import time

    from gearfault.analysis import baseline as bl
    from gearfault.analysis import diagnosis_library as library
    from gearfault.api import diagnose
    st = thesis.with_values({**library.HEALTHY, "errors.iso1328_grade": 6})
    window = bl.window(st, 20.0)
    (rec, speed), (base, base_speed), (start, base_start) = bl.pair(
        st.with_values({"fault.crack_mm": 1.6}), 50000.0, library.snr_bin(20.0), library.HELD_OUT_SEEDS + 77)
    from scipy import signal
    # a little longer than the library's window (its records are cut to it), resampled from the simulation's rate
    # (commensurate with its time step) to 50 kHz exactly, as a measured record: the library's setting
    (x, rate), (xb, rate_b) = bl.started(rec, window + 0.01, start), bl.started(base, window + 0.01, base_start)
    x, xb = signal.resample(x, round(x.size * 50000.0 / rate)), signal.resample(xb, round(xb.size * 50000.0 / rate_b))
    kwargs = dict(snr_dB=20, draws=6, baseline=xb, baseline_speed_Hz=base_speed)
    diagnose(st, x, 50000.0, speed, **kwargs)                                      # builds or reads the library
    begin = time.process_time()
    inf = diagnose(st, x, 50000.0, speed, **kwargs)["inference"]
    cpu = time.process_time() - begin
    print(f"cached diagnosis against a baseline: {cpu:.2f} s CPU, most probable {inf['most_probable']}")
    assert inf["library"]["cached"] and inf["most_probable"] in ("crack (pinion)", "pitting (pinion)")
    assert cpu <= readme_cached_bound_s()
