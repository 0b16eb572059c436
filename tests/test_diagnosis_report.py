"""The diagnosis report (document.diagnosis_report; ``gearfault diagnose ... --report DIR``): its
numbers are the diagnosis's, its folder follows the report's output rules (refused before any
work, replaced whole), and with an inference it shows the posterior, the best match simulated
and the validation. The inference and validation dicts here are RENDERING FIXTURES in the
interface of analysis.inference (infer, validate), not results: they test what the report draws
from them."""
import json

import numpy as np
import pytest

from gearfault import api
from gearfault.document import diagnosis_report
from gearfault.engine import replay
from gearfault.engine.keys import StudyError
from gearfault_cli import assert_one_line_error, run
from test_diagnose import RATE, SPEED, synthetic

#: Rendering fixture in the interface of inference.infer (not a result).
INFERENCE = {
    "most_probable": "crack (pinion)", "probability_healthy": 0.04,
    "hypotheses": {
        "healthy": {"probability": 0.04, "kind": "healthy", "member": None, "severity": None, "best_match": {}},
        "crack (pinion)": {"probability": 0.85, "kind": "crack", "member": "pinion",
                           "severity": {"key": "fault.crack_mm", "label": "crack length", "unit": "mm",
                                        "grid": [0.4, 0.8, 1.2, 1.6, 2.0], "density": [0.05, 0.15, 0.5, 0.25, 0.05],
                                        "estimate": 1.25, "interval90": [0.75, 1.75]},
                           "best_match": {"fault.crack_mm": 1.2},
                           "crack_start": {"starts": ["root", "tangent 30 deg", "tangent 60 deg"],
                                           "probabilities": [0.5, 0.3, 0.2], "estimate": "root"},
                           "tooth": {"index": 7, "angle_deg": 7 * 360 / 19, "from_pulse_deg": 7 * 360 / 19,
                                     "confidence": 0.97, "posterior": [0.0] * 7 + [0.97] + [0.03 / 11] * 11}},
        "pitting (pinion)": {"probability": 0.06, "kind": "pitting", "member": "pinion", "severity": None,
                             "best_match": {"fault.pitting": "moderate"}},
        "crack + pitting (pinion)": {"probability": 0.05, "kind": "compound", "member": "pinion",
                                     "severity": {"key": "fault.crack_mm", "label": "crack length (with pitting)",
                                                  "unit": "mm", "grid": [0.4, 1.2, 2.0], "density": [0.2, 0.6, 0.2],
                                                  "estimate": 1.2, "interval90": [0.4, 2.0]},
                                     "pitting": {"levels": ["slight", "moderate", "severe"],
                                                 "probabilities": [0.2, 0.7, 0.1], "estimate": "moderate"},
                                     "best_match": {"fault.crack_mm": 1.2, "fault.pitting": "moderate"}}},
    "drivers": [{"feature": "log fm4", "member": "pinion", "observed": 3.2, "healthy_mean": 1.1, "healthy_sd": 0.2,
                 "z": 10.5},
                {"feature": "log na4", "member": "gear", "observed": 1.2, "healthy_mean": 1.1, "healthy_sd": 0.2,
                 "z": 0.5}],
    "indistinguishable": [["pitting (pinion)", "healthy"]],
    "notes": ["fixture note: slight pits leave the features of the healthy pair"],
    "snr_dB": 20.0, "window_s": 0.1, "method": "rendering fixture (Wood 2010)",
    "library": {"path": "fixture", "cached": True, "draws": 10, "cpu_s": 1.0}}
#: Rendering fixture in the interface of inference.validate (not a result).
VALIDATION = {"records": 30, "labels": ["healthy", "crack (pinion)", "pitting (pinion)"],
              "confusion": [[9, 0, 1], [0, 10, 0], [2, 0, 8]], "accuracy": 27 / 30,
              "severity_mae": {"crack": {"value": 0.21, "unit": "mm", "percent_of_max": 7.0}}, "coverage90": 0.87,
              "mismatch": [{"option": "model.root = trochoid", "most_probable": "crack (pinion)", "estimate": 1.4}],
              "seeds": [1, 2], "snr_dB": 20.0}


def test_report_of_a_record_without_inference(thesis, tmp_path):
    """HTML and JSON (the PDF: tests/test_condition_tacho.py, through the command line); the JSON
    holds the diagnosis's numbers; a second report replaces the first."""
    x = synthetic()
    out = tmp_path / "diag"
    d = api.diagnose(thesis, x, RATE, SPEED)
    d["report"] = str(diagnosis_report.write(out, thesis, d, x, formats=("html",), progress=lambda m: None))
    assert d["report"] == str(out)
    numbers = json.loads((out / "diagnosis.json").read_text())
    assert numbers["members"]["pinion"]["fm4"] == pytest.approx(d["members"]["pinion"]["fm4"], rel=1e-12)
    assert numbers["members"]["gear"]["revolutions"] == 20
    html = (out / "index.html").read_text()
    assert "No inference was requested" in html and html.count("<figure") == 2
    assert "longest run at an extreme value: 1" in html and "20 revolutions averaged" in html
    assert f"{d['members']['pinion']['fm4']:.4g}" in html
    assert "Fyfe, E. D. S. Munck (1997)" in html
    again = api.diagnose(thesis, 2 * x, RATE, SPEED)
    diagnosis_report.write(out, thesis, again, 2 * x, formats=("html",), progress=lambda m: None)
    assert json.loads((out / "diagnosis.json").read_text())["members"]["pinion"]["rms"] == pytest.approx(
        2 * d["members"]["pinion"]["rms"])


def test_report_with_inference_and_validation(thesis, tmp_path, monkeypatch):
    """With an inference (the fixture, through api.diagnose) and a validation: the best match
    re-simulated at the record's rate beside the record, the posterior, the drivers, the
    indistinguishable pair and the validation figures."""
    from gearfault.analysis import inference
    monkeypatch.setattr(inference, "infer", lambda *a, **k: INFERENCE)
    turns = SPEED * np.arange(int(0.3 * RATE)) / RATE
    x = synthetic(0.3)
    d = api.diagnose(thesis, x, RATE, snr_dB=20.0, tacho=replay.pulses(turns))
    d["validation"] = VALIDATION
    simulated = api._best_match(thesis, d)
    label, y, rate = simulated
    assert label == "crack (pinion) (fault.crack_mm = 1.2)"
    assert rate == pytest.approx(RATE, rel=0.01) and y.size == pytest.approx(2 / SPEED * rate, rel=0.02)
    out = diagnosis_report.write(tmp_path / "diag", thesis, d, x, "fixture", simulated, formats=("html",),
                                 progress=lambda m: None)
    html = (out / "index.html").read_text()
    assert not (out / "report.pdf").exists()
    assert "Most probable: <b>crack (pinion)</b>" in html and "0.75 – 1.75" in html and "7 (p 0.97)" in html
    assert "the best-matching simulated one (crack (pinion) (fault.crack_mm = 1.2), right)" in html
    assert "pitting (pinion) and healthy" in html and "fixture note" in html
    assert "; pitting moderate (p slight 0.20 moderate 0.70 severe 0.10)" in html     # the level's whole posterior
    assert "; start root (p root 0.50 tangent 30 deg 0.30 tangent 60 deg 0.20)" in html
    assert "90.0 %" in html and "87.0 %" in html and "model.root = trochoid" in html
    assert html.count("<figure") == 5                          # records, averages, posterior, drivers, confusion
    assert "order-tracked by its tacho" in html and "largest change" in html


def test_report_with_a_baseline(thesis, tmp_path):
    """The baseline section: its samples, each member's revolutions and alignment shift (the
    synthetic record's baseline is the same record 1234 samples later), the difference figure and
    features; the JSON holds the shifts."""
    x = synthetic(seconds=1.2)
    record, base = x[1234:], x[:-1234]
    out = tmp_path / "diag"
    d = api.diagnose(thesis, record, RATE, SPEED, baseline=base)
    diagnosis_report.write(out, thesis, d, record, formats=("html",), progress=lambda m: None)
    html = (out / "index.html").read_text()
    numbers = json.loads((out / "diagnosis.json").read_text())
    shift = numbers["baseline"]["members"]["pinion"]["shift_deg"]
    assert shift == pytest.approx(d["baseline"]["members"]["pinion"]["shift_deg"], rel=1e-12)
    assert shift == pytest.approx(360 * ((-1234 * SPEED * 48 / 19 / RATE) % 1), abs=0.05)
    assert "Against the baseline record" in html and f"{base.size} samples" in html and f"{shift:.3f}" in html
    assert "difference of the averages" in html and "residual_level (pinion)" in html
    assert html.count("<svg") == 3                       # record, averages, difference


def test_report_folder_refused_before_any_work(tmp_path):
    """A folder of the user's is refused in one line (exit 2) before the record is read."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    done = run("diagnose", "--signal", str(tmp_path / "missing.npz"), "--rate-Hz", "20000", "--speed-Hz", "20",
               "--report", str(mine))
    assert_one_line_error(done, "--report")
    assert (mine / "notes.txt").read_text() == "keep"
    with pytest.raises(StudyError, match="--report"):
        diagnosis_report.check(mine)
