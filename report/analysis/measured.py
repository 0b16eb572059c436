"""A measured record resolved once, for every later step of a diagnosis to read: its channel
read (engine.recording) and checked, its driving speed (a tacho's mean, or the stated speed
refined from the record: engine.speed_estimate) and its order tracker (engine.condition); and a
baseline record of the same gearbox resolved beside it (analysis.baseline).

* ``read``: a record (``Record``) of ``--signal`` (or ``--baseline``, whose options are named
  ``--baseline-rate-Hz`` etc.).
* ``read_baseline``: the baseline's ``Record`` and its summary (samples, speed, window, each
  member's revolutions, alignment shift and difference features).
"""
from dataclasses import dataclass

import numpy as np

from gearfault.engine.keys import KEYS, StudyError

#: Largest relative difference between a stated --speed-Hz and the tacho's mean driving speed.
TACHO_SPEED_TOLERANCE = 0.05


@dataclass(frozen=True)
class Record:
    """A checked record: samples ``x`` at ``rate_Hz``, the driving member at ``speed_Hz``;
    order-tracked by ``tracker`` (condition.OrderTracker of the ``tacho_member``'s pulses, whose
    (mean, lowest, highest) driving speeds are ``tacho_speeds``) or at a constant speed refined
    from the stated one (``refinement``: engine.speed_estimate.refine's dict)."""
    x: np.ndarray
    rate_Hz: float
    speed_Hz: float
    tacho_member: str
    tracker: object = None
    tacho_speeds: tuple = None
    refinement: dict = None

    def tracked(self, study):
        """{member: (tracker, z_tacho / z_member: the member's revolutions per tacho revolution)}, or
        None at a constant speed (analysis.inference.infer's ``tracked``)."""
        if self.tracker is None:
            return None
        return {m: (self.tracker, study.teeth[self.tacho_member] / z) for m, z in study.teeth.items()}

    def as_tuple(self, study):
        """(x, rate_Hz, driving speed_Hz, tracked): the form analysis.inference.infer_baseline takes."""
        return self.x, self.rate_Hz, self.speed_Hz, self.tracked(study)


def is_file(source):
    return isinstance(source, (str, bytes)) or hasattr(source, "__fspath__")


def channel(source, column, rate_Hz, option="--signal"):
    """The samples of a record channel: a file's (engine.recording.read) or an array's."""
    from gearfault.engine import recording
    if is_file(source):
        return recording.read(source, column, rate_Hz, option)
    try:
        return np.asarray(source, dtype=float).ravel()
    except (TypeError, ValueError):
        raise StudyError(f"{option} = {' '.join(repr(source).split())[:80]}: must be a file path or an array of "
                         "numbers (the samples)", value=source) from None


def read(study, signal, column, rate_Hz, speed_Hz, tacho, tacho_column, member, option="--signal", tolerance=0.0):
    """The ``Record`` of a signal checked (engine.recording.check; ``option``: the record's
    option, --signal or --baseline, whose rate, speed and tacho options are named
    ``option``-rate-Hz etc. unless it is --signal): with a tacho (``tacho`` samples or file, or
    ``tacho_column`` of the signal's file) of ``member`` order-tracked, its speed the tacho's mean
    (a stated speed must agree within TACHO_SPEED_TOLERANCE); without one the stated speed refined
    within ``tolerance`` % (engine.speed_estimate.refine)."""
    from gearfault.engine import condition, recording, speed_estimate
    name = lambda flag: recording.option_name(option, flag)
    low, high = KEYS["dynamics.input_speed_Hz"].low, KEYS["dynamics.input_speed_Hz"].high
    given = ((name("--rate-Hz"), rate_Hz, 1.0, 1e9),) + (((name("--speed-Hz"), speed_Hz, low, high),)
                                                        if speed_Hz is not None else ())
    for label, value, lo, hi in given:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
            raise StudyError(f"{label} = {value!r}: must be a number in [{lo:g}, {hi:g}] Hz", value=value)
    teeth = study.teeth
    if not (isinstance(member, str) and member in teeth):
        raise StudyError(f"--tacho-member = {member!r}: one of pinion, gear", value=member)
    x = channel(signal, column, rate_Hz, option)
    driving = study["pair.driving"]
    speeds = None
    if tacho is not None or tacho_column is not None:
        if tacho is None and not is_file(signal):
            raise StudyError(f"{name('--tacho-column')}: names a channel of the signal's file, but the signal is an "
                             "array; pass its tacho's samples or a file")
        pulses = channel(signal if tacho is None else tacho, tacho_column, rate_Hz, name("--tacho"))
        recording.check_tacho(pulses, x, name("--tacho"))
        times = condition.pulse_times(pulses, rate_Hz, name("--tacho"))
        speeds = tuple(f * teeth[member] / teeth[driving] for f in condition.tacho_speed_Hz(times))
        if speed_Hz is not None and abs(speed_Hz / speeds[0] - 1) > TACHO_SPEED_TOLERANCE:
            raise StudyError(f"{name('--speed-Hz')} = {speed_Hz:g}: the tacho's pulses give a driving speed of "
                             f"{speeds[0]:.6g} Hz (mean); they must agree within {100 * TACHO_SPEED_TOLERANCE:g} % (is "
                             f"the tacho on the {member}?)", value=speed_Hz)
        speed_Hz = speeds[0]
    elif speed_Hz is None:
        raise StudyError(f"{name('--speed-Hz')}: needed without a tacho ({name('--tacho')}): the driving member's "
                         "rotation frequency (Hz)")
    recording.check(x, rate_Hz, min(speed_Hz * teeth[driving] / z for z in teeth.values()), teeth[driving] * speed_Hz,
                    option)
    if speeds is not None:
        return Record(x, rate_Hz, speed_Hz, member, condition.OrderTracker(x, rate_Hz, times), speeds)
    refined = speed_estimate.refine(x, rate_Hz, speed_Hz, teeth[driving], tolerance)
    return Record(x, rate_Hz, refined["refined_Hz"], member, refinement=refined)


def read_baseline(study, record, baseline, column, rate_Hz, speed_Hz, tacho, tacho_column, signal_tacho_column,
                  tolerance):
    """(the baseline's ``Record``, its summary {"samples", "rate_Hz", "speed_Hz", "duration_s",
    "window_s", "members": analysis.baseline.features' per member (its "difference" popped into
    "differences"), "features", "speed" (its refinement, without a tacho)}, "differences"
    {member: samples}): the baseline read and checked as ``record`` (``read``, its options
    --baseline-*), its speed by default the record's (``speed_Hz`` None, without a tacho; refined
    within ``tolerance`` % as the record's); a tacho for both or for neither
    (``signal_tacho_column``: the record's tacho channel of its own file, looked for in the
    baseline's file when no baseline tacho is given)."""
    from gearfault.analysis import baseline as bl, inference
    tracked = record.tracker is not None
    if tracked and tacho is None and tacho_column is None and signal_tacho_column is not None and is_file(baseline):
        tacho_column = signal_tacho_column
    if tracked != (tacho is not None or tacho_column is not None):
        raise StudyError("--baseline-tacho: " + ("the record is order-tracked by its tacho, the baseline has none; give "
                                                 "--baseline-tacho (or both records at a constant speed)" if tracked else
                                                 "the baseline has a tacho, the record none; give --tacho too (or "
                                                 "neither)"))
    speed_Hz = speed_Hz if speed_Hz is not None or tracked else record.speed_Hz
    base = read(study, baseline, column, rate_Hz, speed_Hz, tacho, tacho_column, record.tacho_member, "--baseline",
                tolerance)
    window = inference.baseline_window(study, record.as_tuple(study), base.as_tuple(study))
    features, info = bl.features(record.as_tuple(study), base.as_tuple(study), study, window,
                                 record.tacho_member if tracked else None)
    differences = {m: i.pop("difference") for m, i in info.items()}
    summary = {"samples": int(base.x.size), "rate_Hz": float(rate_Hz), "speed_Hz": float(base.speed_Hz),
               "duration_s": base.x.size / rate_Hz, "window_s": window, "members": info,
               "features": dict(zip(bl.feature_names(), features.tolist()))}
    if base.refinement is not None:
        summary["speed"] = base.refinement
    return base, summary, differences
