"""The faulty tooth located with a tacho (analysis.tooth_location): a simulated 1.6 mm crack of
the thesis pinion (or gear) on tooth k — the tooth-0 record k mesh periods later, which a crack
on tooth k is (the periodic steady state of a model whose only angle dependence is k_m; no tooth
errors) — replayed at a speed varying +-5 % with 20 dB noise and a tacho on the faulty member,
is located on tooth k; a stated tacho angle moves the index by as many teeth; the other member
is not located, no tooth without a tacho. The signature's origin is checked against the
stiffness model's: its envelope peaks while tooth 0 is in mesh (engine.tvms.fault_in_mesh)."""
import numpy as np
import pytest

from gearfault.analysis import diagnosis_library as lib_mod
from gearfault.analysis import tooth_location
from gearfault.api import diagnose
from gearfault.engine import condition, replay, tvms
from gearfault.engine.keys import StudyError
from gearfault_cli import assert_one_line_error, run

SPEED = 20.0                 # the gear (driving, 48T)
F_P = SPEED * 48 / 19        # the pinion (19T)
CRACK = {**lib_mod.HEALTHY, "fault.gear": "pinion", "fault.crack_mm": 1.6}
WIDTH = 0.01                 # the tacho's Gaussian pulse (revolutions): it triggers at its mid level,
TRIGGER_DEG = 360.0 * (1 - WIDTH * np.sqrt(2 * np.log(2)))     # this far past the pulse's centre (tooth 0)


def hyps():
    """inference.posterior's entries (no probabilities yet), as tooth_location reads them."""
    return {"crack (pinion)": {"kind": "crack", "member": "pinion", "best_match": CRACK},
            "crack (gear)": {"kind": "crack", "member": "gear", "best_match": {**CRACK, "fault.gear": "gear"}},
            "healthy": {"kind": "healthy", "member": None, "best_match": dict(lib_mod.HEALTHY)}}


def with_probability(entries, probable):
    for name, h in entries.items():
        h["probability"] = float(name == probable)
    return entries


@pytest.fixture(scope="module")
def period(thesis):
    """(study, one pinion revolution of the 1.6 mm crack on tooth 0, its rate)."""
    study = thesis.with_values({"measurement.sample_rate_Hz": 20000.0})
    y, rate = lib_mod.record(study.with_values(CRACK), 1 / F_P)
    return study, y, rate


def on_tooth(y, rate, k):
    """The record of the crack on tooth k: y k mesh periods later (Fourier shift of the period)."""
    Y = np.fft.rfft(y)
    Y[-1] = 0.0
    return np.fft.irfft(Y * np.exp(-2j * np.pi * np.fft.rfftfreq(y.size, 1 / rate) * k / (48 * SPEED)), n=y.size)


def tracked(y, rate, k, seed, member="pinion"):
    """{member: (tracker, ratio)} of the crack record on tooth k replayed with a tacho on ``member``."""
    f = F_P if member == "pinion" else SPEED
    x, tacho = replay.replay(on_tooth(y, rate, k), rate, 1.0, f, variation=0.05, variation_Hz=1.0, snr_dB=20,
                             seed=seed, width=WIDTH)
    tracker = condition.OrderTracker(x, rate, condition.pulse_times(tacho, rate))
    ratio = {"pinion": 1.0, "gear": 19 / 48} if member == "pinion" else {"pinion": 48 / 19, "gear": 1.0}
    return {m: (tracker, r) for m, r in ratio.items()}


@pytest.mark.parametrize("k", [3, 11])
def test_the_crack_is_located_on_its_tooth(period, k):
    study, y, rate = period
    entries = with_probability(hyps(), "crack (pinion)")
    at = tracked(y, rate, k, seed=k)
    teeth, notes = tooth_location.hypotheses(study, entries, rate, at, "pinion", TRIGGER_DEG)
    tooth = teeth["crack (pinion)"]
    assert tooth["index"] == k and tooth["confidence"] > 0.9, tooth
    assert tooth["angle_deg"] == pytest.approx(360 * k / 19) and len(tooth["posterior"]) == 19
    assert teeth["crack (gear)"]["index"] is None and "tacho is on the pinion" in teeth["crack (gear)"]["reason"]
    assert "healthy" not in teeth and "located on the pinion only" in notes[0]
    # a tacho pulsing 4 teeth past tooth 0's engagement: the same burst is 4 teeth further on
    shifted, _ = tooth_location.hypotheses(study, entries, rate, at, "pinion", (TRIGGER_DEG + 360 * 4 / 19) % 360)
    assert shifted["crack (pinion)"]["index"] == (k + 4) % 19


def test_a_gear_crack_is_located_with_a_tacho_on_the_gear(thesis):
    study = thesis.with_values({"measurement.sample_rate_Hz": 20000.0})
    gear = {**CRACK, "fault.gear": "gear"}
    y, rate = lib_mod.record(study.with_values(gear), 1 / SPEED)
    entries = with_probability(hyps(), "crack (gear)")
    teeth, _ = tooth_location.hypotheses(study, entries, rate, tracked(y, rate, 30, 7, member="gear"), "gear",
                                         TRIGGER_DEG)
    assert teeth["crack (gear)"]["index"] == 30 and teeth["crack (gear)"]["confidence"] > 0.9, teeth["crack (gear)"]
    assert teeth["crack (pinion)"]["index"] is None


def test_without_a_tacho_no_tooth(period):
    study, _, rate = period
    teeth, notes = tooth_location.hypotheses(study, with_probability(hyps(), "healthy"), rate, None, "pinion")
    assert all(t["index"] is None and "no tacho" in t["reason"] for t in teeth.values()) and len(teeth) == 2
    assert notes == ["The faulty tooth is not identified: no tacho: the synchronous average has no angle origin "
                     "(--tacho locates the tooth)."]


def test_a_healthy_record_is_said_to_be_healthy(period):
    study, y, rate = period
    _, notes = tooth_location.hypotheses(study, with_probability(hyps(), "healthy"), rate, tracked(y, rate, 0, 1),
                                         "pinion")
    assert any("most probable hypothesis is healthy" in n for n in notes)


def test_the_signature_peaks_while_tooth_0_is_in_mesh(period):
    """Independent of the locator: the stiffness model says where tooth 0 meshes (mesh cycles 0 and
    1 of the pinion's revolution); the signature's envelope peaks there."""
    study, _, rate = period
    s = tooth_location.signature(study, CRACK, "pinion", rate, 1024)
    pitch = study.with_values(CRACK).geometry["mesh_period"]
    angle = np.argmax(s) / 1024 * 19 * pitch                       # as a driving-member (mesh cycle) angle
    assert tvms.fault_in_mesh(study.with_values(CRACK), [angle])[0]
    assert np.argmax(s) / 1024 * 19 < 2.0


def test_a_bad_tacho_angle_is_refused(thesis):
    with pytest.raises(StudyError, match=r"--tacho-angle-deg = 400: must be a number in \[0, 360\)"):
        diagnose(thesis, np.zeros(10), 1000.0, 20.0, tacho_angle_deg=400)
    assert_one_line_error(run("diagnose", "--signal", "x.csv", "--rate-Hz", "1000", "--tacho-angle-deg", "-1"),
                          "--tacho-angle-deg = -1")
