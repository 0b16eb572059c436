"""Sweep specs, read strictly: every section, key, type and value is checked before any work,
and every mistake is one ``SweepError`` line naming the key, the value and what is allowed.

Types follow TOML's: a number key takes an integer or a float (never a boolean), an integer key
(``sweep.samples``, ``sweep.seed``, ``measurement.revolutions``) only an integer, a choice a
string. Study keys take what ``gearfault keys`` says. Shown values are cut to about 60
characters.
"""
import itertools
import math
import tomllib
from pathlib import Path

import numpy as np

from gearfault.engine import dynamics, signals, study as study_mod
from gearfault.engine.keys import KEYS, StudyError

#: The measurement keys: kind, lowest and highest allowed value (both included).
MEASUREMENT = {"sample_rate_Hz": ("float", 1.0, 1e7), "revolutions": ("int", 1, 1000), "snr_dB": ("float", -20.0, 200.0)}
MEASUREMENT_DEFAULTS = {"sample_rate_Hz": 20000.0, "revolutions": 2, "snr_dB": 40.0}
#: The sensor's study keys a [measurement] section may also set (as measurement.<key> of `gearfault keys`),
#: and what the indicators are taken on.
SENSOR = ("sensor", "bandwidth_Hz", "filter_order", "resonance_Hz", "resonance_damping", "indicators")
#: Most samples a spec may make (a grid's combinations, or a random design's samples).
MAX_SAMPLES = 100_000
#: Largest spec file read (bytes).
MAX_SPEC_BYTES = 1_000_000
SEED_MAX = 2 ** 64 - 1
SECTIONS = ("sweep", "vary", "measurement")
HEAD_KEYS = ("study", "design", "samples", "seed")
DESIGNS = ("grid", "random")


class SweepError(StudyError):
    """A sweep (spec, flag, folder or cluster) that cannot run; the message is one line naming
    the key, flag or file, the value and what is allowed."""


def show(value, width=60):
    """repr of a value for a one-line message, cut to about ``width`` characters."""
    text = repr(value).replace("\n", " ")
    return text if len(text) <= width else text[:width - 3] + "..."


def cut(text, width=60):
    """A name (key, path, address) for a one-line message, without quotes, cut to ``width`` in
    the middle: a path keeps its root and its last, distinguishing, folders."""
    text = " ".join(str(text).split())
    head = (width - 3) // 2
    return text if len(text) <= width else text[:head] + "..." + text[len(text) - (width - 3 - head):]


def _kind(value):
    """The TOML name of a value's type, for messages."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _allowed(kind, lo, hi):
    return f"{'an integer' if kind == 'int' else 'a number'} in [{lo:g}, {hi:g}]"


def check_measurement(name, key, value, where=""):
    """A measurement value in its canonical type (int or float), or SweepError naming ``name``."""
    kind, lo, hi = MEASUREMENT[key]
    ok = (isinstance(value, int) if kind == "int" else is_number(value)) and not isinstance(value, bool)
    if ok:
        ok = math.isfinite(value) and lo <= value <= hi
    if not ok:
        raise SweepError(f"{name} = {show(value)}{where}: must be {_allowed(kind, lo, hi)}",
                         key=name, value=value, allowed=_allowed(kind, lo, hi))
    return int(value) if kind == "int" else float(value)


def _integer(name, value, lo, hi):
    if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
        allowed = f"an integer in [{lo}, {hi}]" if hi < 10 ** 9 else f"an integer >= {lo}, below 2^64"
        raise SweepError(f"{name} = {show(value)}: must be {allowed}", key=name, value=value, allowed=allowed)
    return value


def _table(spec, name, what):
    value = spec.get(name, {})
    if not isinstance(value, dict):
        raise SweepError(f"{name} = {show(value)}: must be a table ([{name}] with {what}), not {_kind(value)}",
                         key=name, value=value)
    return value


def read(path):
    """The spec file's TOML table; SweepError naming the file when it cannot be read."""
    path = Path(path)
    shown = cut(path, 80)
    try:
        found = path.is_file()
    except OSError as err:           # e.g. a name too long
        raise SweepError(f"{shown}: not a usable path ({err.strerror})") from None
    if not found:
        raise SweepError(f"{shown}: no such sweep spec (a TOML file)")
    try:
        size = path.stat().st_size
        if size > MAX_SPEC_BYTES:
            raise SweepError(f"{shown}: {size} bytes; a sweep spec must be under {MAX_SPEC_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SweepError(f"{shown}: not a text (UTF-8) file") from None
    except OSError as err:
        raise SweepError(f"{shown}: cannot be read ({err.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SweepError(f"{shown}: not valid TOML ({err})") from None


def check(spec):
    """(design, head, vary, measurement) of a parsed spec, every type and value checked."""
    unknown = sorted(set(spec) - set(SECTIONS))
    if unknown:
        raise SweepError(f"{cut(unknown[0])}: unknown section (allowed: {', '.join(SECTIONS)})")
    head = _table(spec, "sweep", "study, design, samples, seed")
    for key in sorted(set(head) - set(HEAD_KEYS)):
        raise SweepError(f"sweep.{cut(key)}: unknown key (allowed: {', '.join(HEAD_KEYS)})")
    design = head.get("design", "grid")
    if design not in DESIGNS:
        raise SweepError(f"sweep.design = {show(design)}: must be \"grid\" or \"random\"")
    study = head.get("study", "thesis")
    if not isinstance(study, str) or not study.strip() or len(study) > 4096:
        raise SweepError(f"sweep.study = {show(study)}: must be a string, an embedded study name or a study file path")
    if "seed" in head:
        _integer("sweep.seed", head["seed"], 0, SEED_MAX)
    if design == "random":
        if "samples" not in head:
            raise SweepError(f"sweep.samples: missing; a random design needs an integer in [1, {MAX_SAMPLES}]")
        _integer("sweep.samples", head["samples"], 1, MAX_SAMPLES)
    elif "samples" in head:
        raise SweepError(f"sweep.samples = {show(head['samples'])}: only for design = \"random\" "
                         "(a grid runs every combination of the lists in [vary])")

    measurement = dict(MEASUREMENT_DEFAULTS)
    allowed = ", ".join((*MEASUREMENT, *SENSOR))
    for key, value in _table(spec, "measurement", allowed).items():
        if key in SENSOR:
            try:
                measurement[key] = KEYS[f"measurement.{key}"].check(f"measurement.{key}", value)
            except StudyError as err:
                raise SweepError(str(err)) from None
            continue
        if key not in MEASUREMENT:
            raise SweepError(f"measurement.{cut(key)}: unknown key (allowed: {allowed})")
        measurement[key] = check_measurement(f"measurement.{key}", key, value)

    vary = _table(spec, "vary", 'study or measurement keys, e.g. "fault.crack_mm" = [0.0, 1.6]')
    if not vary:
        raise SweepError("vary: empty; name at least one study or measurement key to vary")
    checked = {key: _check_vary(key, values, design) for key, values in vary.items()}
    if design == "grid":
        combos = math.prod(len(v) for v in checked.values())
        if combos > MAX_SAMPLES:
            raise SweepError(f"vary: the grid has {combos} combinations; at most {MAX_SAMPLES} "
                             "(fewer values, or design = \"random\" with sweep.samples)")
    return design, head, checked, measurement


def _vary_kind(key):
    """("measurement", leaf) or ("study", Key) of a vary key; SweepError for an unknown one."""
    if key.startswith("measurement.") and key[12:] in MEASUREMENT:
        return "measurement", key[12:]
    if key in KEYS:
        return "study", KEYS[key]
    raise SweepError(f"vary.{cut(key)}: unknown key (study keys as in `gearfault keys`, or "
                     f"measurement.{'|'.join(MEASUREMENT)})")


def _check_value(key, value, i, n):
    """The i-th (from 0) of n listed values of a vary key, checked (its canonical form is the
    study's business)."""
    where, what = _vary_kind(key)
    place = f" (value {i + 1} of {n})"
    if where == "measurement":
        return check_measurement(f"vary.{key}", what, value, place)
    try:
        what.check(key, value)
    except StudyError as err:
        if what.kind == "pits":
            raise SweepError(f"vary.{key}{place}: {err}") from None
        raise SweepError(f"vary.{key} = {show(value)}{place}: must be {what.allowed()}", key=f"vary.{key}",
                         value=value, allowed=what.allowed()) from None
    return value


def _check_vary(key, values, design):
    try:
        where, what = _vary_kind(key)
    except SweepError as err:
        if isinstance(values, dict) and not set(values) & {"low", "high"}:
            raise SweepError(f'{err}; a dotted key must be quoted in [vary]: "fault.crack_mm" = [...]') from None
        raise
    if isinstance(values, list):
        if not values:
            raise SweepError(f"vary.{key}: empty; give a non-empty list of values")
        if len(values) > MAX_SAMPLES:
            raise SweepError(f"vary.{key}: {len(values)} values; at most {MAX_SAMPLES}")
        return [_check_value(key, v, i, len(values)) for i, v in enumerate(values)]
    if not isinstance(values, dict):
        raise SweepError(f"vary.{key} = {show(values)}: must be a list of values"
                         + (" or a table {low, high}" if design == "random" else "") + f", not {_kind(values)}")
    if set(values) != {"low", "high"}:
        raise SweepError(f"vary.{key} = {show(values)}: a range is a table with exactly low and high")
    if design != "random":
        raise SweepError(f"vary.{key}: {{low, high}} ranges need design = \"random\"; a grid takes a list of values")
    kind = MEASUREMENT[what][0] if where == "measurement" else what.kind
    if kind not in ("int", "float"):
        raise SweepError(f"vary.{key}: {{low, high}} is for number keys; give a list of values (a choice) instead")
    lo, hi = values["low"], values["high"]
    for name, v in (("low", lo), ("high", hi)):
        if kind == "int":
            bad, word = isinstance(v, bool) or not isinstance(v, int), f"an integer ({key} takes integers)"
        else:
            bad, word = not is_number(v) or not math.isfinite(v), "a finite number"
        if bad:
            raise SweepError(f"vary.{key}.{name} = {show(v)}: must be {word}")
    if not lo < hi:
        raise SweepError(f"vary.{key}: empty range [{lo}, {hi}]; low must be below high")
    if where == "measurement":
        check_measurement(f"vary.{key}.low", what, lo)
        check_measurement(f"vary.{key}.high", what, hi)
    else:
        for name, v in (("low", lo), ("high", hi)):
            if not _within(what, v):
                raise SweepError(f"vary.{key}.{name} = {show(v)}: must be {what.allowed()}")
    return {"low": lo, "high": hi, "kind": kind}


def _within(key, v):
    """v in the closure of the key's range (a uniform draw never lands on an open bound)."""
    return (key.low is None or v >= key.low) and (key.high is None or v <= key.high)


def samples_of(design, head, vary):
    """The design's rows: {vary key: value} per sample. A random design draws, per sample and
    key in order, a uniform float in [low, high) for a float range, a uniform integer in
    [low, high] for an integer range, or a uniform choice of a list."""
    keys = list(vary)
    if design == "grid":
        return [dict(zip(keys, combo)) for combo in itertools.product(*(vary[k] for k in keys))]
    rng = np.random.default_rng(head.get("seed", 0))
    rows = []
    for _ in range(head["samples"]):
        row = {}
        for k in keys:
            v = vary[k]
            if isinstance(v, dict):
                if v["kind"] == "int":
                    row[k] = int(rng.integers(v["low"], v["high"], endpoint=True))
                else:
                    row[k] = float(rng.uniform(v["low"], v["high"]))
            else:
                row[k] = v[int(rng.integers(len(v)))]
        rows.append(row)
    return rows


def describe(row):
    return ", ".join(f"{k}={show(v, 30)}" for k, v in row.items())


def measured_study(st, meas, seed):
    """The sample's study with its measurement chain (engine.signals.measure): the sensor keys
    given, resampling to sample_rate_Hz and white noise at snr_dB, seeded by ``seed``."""
    chain = {f"measurement.{k}": v for k, v in meas.items() if k != "revolutions"}
    return st.with_values({**chain, "measurement.noise": "white", "measurement.seed": seed})


def study_path(study, spec_path):
    """The spec's study: an embedded name as it is, a study file path relative to the spec's
    folder (as a spec and its study travel together), an absolute path as it is."""
    candidate = Path(study)
    if candidate.suffix != ".toml" or candidate.is_absolute():
        return study
    return str(Path(spec_path).parent / candidate)


def load(path):
    """Read and check a spec; returns (spec dict, [sample]) where each sample is {"study": its
    validated values, "measurement": {key: value}, "varied": {vary key: value}}, every
    sample's study validated before any work."""
    spec = read(path)
    design, head, vary, measurement = check(spec)
    resolved = study_path(head.get("study", "thesis"), path)
    try:
        base = study_mod.load(resolved)
    except StudyError as err:
        message = str(err)
        if message.startswith("--study "):                 # the study loader names its flag; here it is a key
            message = message.split(": ", 1)[-1]
        if resolved != head.get("study", "thesis"):
            message += f" (read from the spec's folder: {resolved})"
        raise SweepError(f"sweep.study = {show(head.get('study', 'thesis'))}: {message}") from None
    except OSError as err:           # e.g. a name too long for a path, which the study loader lets through
        raise SweepError(f"sweep.study = {show(head.get('study', 'thesis'))}: not a readable study file and not an "
                         f"embedded study ({err.strerror})") from None
    samples = []
    for i, row in enumerate(samples_of(design, head, vary)):
        meas = dict(measurement)
        overrides = []
        for key, value in row.items():
            if key.startswith("measurement."):
                meas[key[12:]] = value
            else:
                overrides.append((key, value))
        try:
            st = base.with_overrides(overrides)
            measured = measured_study(st, meas, 0)
            signals.check_chain(measured, dynamics.timing(measured))
        except StudyError as err:
            raise SweepError(f"sample {i} ({describe(row)}): {err}") from None
        samples.append({"study": st.values, "measurement": meas, "varied": row})
    return spec, samples
