"""A measured vibration record: one channel read from a file, and the checks it must pass
before condition monitoring (engine.condition) can use it.

Formats by suffix: .csv/.txt (comma-, tab- or space-separated, an optional header row of names;
e.g. the SpectraQuest gearbox records of the OpenEI "Gearbox Fault Diagnosis Data": four
accelerometer columns, 0-3, tab-separated), .npz (numpy arrays by name), .mat (MATLAB,
scipy.io.loadmat), .wav (scipy.io.wavfile; channels 0, 1, ...),
.parquet (with pyarrow). A file with one channel needs no ``column``; otherwise it names one
(a name, or the index of a column of an unnamed table or a WAV file).
"""
import math
from pathlib import Path

import numpy as np

from gearfault.engine.keys import StudyError

#: Consecutive samples at the record's extreme value that mark it as clipped (a saturated
#: sensor or converter holds its limit; a band-limited signal does not dwell at its peak).
CLIP_RUN = 3
#: Lowest sampling rate, in mesh frequencies: the mesh line and its first sidebands lie below
#: f_s / 2 with 20 % margin for the anti-alias filter's transition band.
MIN_RATE_MESH = 2.5
FORMATS = (".csv", ".txt", ".npz", ".mat", ".wav", ".parquet")


def _pick(channels, column, path, option="--column"):
    """The channel ``column`` of {name: 1-D array}, or the only one."""
    if column is None:
        if len(channels) != 1:
            raise StudyError(f"{option}: {path} has {len(channels)} channels ({', '.join(channels)}); name one")
        column = next(iter(channels))
    if column not in channels:
        raise StudyError(f"{option} = {column}: not in {path} (channels: {', '.join(channels)})", value=column)
    return channels[column]


def _table(data, names):
    """{name: column} of a 2-D table (names None: the column indices as strings)."""
    data = np.atleast_2d(data.T).T if data.ndim == 1 else data
    names = names or [str(i) for i in range(data.shape[1])]
    return {name: data[:, i] for i, name in enumerate(names)}


def _csv(path, option):
    """A table of numbers: comma-separated, or else separated by tabs or spaces (a separator at a
    line's end, as in the SpectraQuest gearbox records, ignored); blank lines skipped."""
    with open(path) as f:
        blank, first = next(((i, line) for i, line in enumerate(f) if line.strip()), (0, ""))
    delimiter = "," if "," in first else None
    cells = [c.strip() for c in first.split(delimiter)]
    try:
        [float(c) for c in cells]
        names, skip = None, 0
    except ValueError:
        names, skip = cells, blank + 1
    data = np.loadtxt(path, delimiter=delimiter, skiprows=skip, ndmin=2)
    if names is not None and len(names) != data.shape[1]:
        raise StudyError(f"{option} {path}: {len(names)} names in the header but {data.shape[1]} columns")
    return _table(data, names)


def _arrays(items):
    """{name: 1-D array} of named arrays, a 2-D one with one column or row taken as 1-D."""
    out = {}
    for name, value in items:
        a = np.asarray(value)
        if a.dtype.kind in "iuf" and a.ndim <= 2 and a.size > 1:
            if a.ndim == 2 and 1 not in a.shape:
                out.update({f"{name}[{i}]": a[:, i] for i in range(a.shape[1])})
            else:
                out[name] = a.ravel()
    return out


def channels(path, rate_Hz=None, option="--signal"):
    """{name: samples} of a record file (module doc); a WAV file's own rate must be rate_Hz;
    ``option`` names the file in an error."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise StudyError(f"{option} = {path}: unknown format {suffix or '(no suffix)'}; one of {', '.join(FORMATS)}")
    if not path.is_file():
        raise StudyError(f"{option} = {path}: no such file")
    try:
        if suffix in (".csv", ".txt"):
            return _csv(path, option)
        if suffix == ".npz":
            with np.load(path) as z:
                return _arrays(z.items())
        if suffix == ".mat":
            from scipy.io import loadmat
            return _arrays((k, v) for k, v in loadmat(path).items() if not k.startswith("__"))
        if suffix == ".wav":
            from scipy.io import wavfile
            rate, data = wavfile.read(path)
            if rate_Hz is not None and not math.isclose(rate, rate_Hz, rel_tol=1e-9):
                raise StudyError(f"--rate-Hz = {rate_Hz:g}: {path} is sampled at {rate:g} Hz", value=rate_Hz)
            return _table(np.asarray(data), None)
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise StudyError(f"{option} = {path}: Parquet needs pyarrow (pip install pyarrow)") from None
        table = pq.read_table(path)
        return {name: table.column(name).to_numpy() for name in table.column_names}
    except StudyError:
        raise
    except (OSError, ValueError) as err:
        raise StudyError(f"{option} = {path}: cannot be read ({' '.join(str(err).split())})") from None


def read(path, column=None, rate_Hz=None, option="--signal"):
    """The samples (float) of one channel of a record file (``option``: "--signal" or "--tacho",
    named in an error with its column option)."""
    return np.asarray(_pick(channels(path, rate_Hz, option), column, path, f"{option}-column" if option != "--signal"
                            else "--column"), dtype=float)


def clipped_run(x):
    """The longest run of consecutive samples equal to the record's maximum or minimum."""
    longest = 0
    for extreme in (x.max(), x.min()):
        at = np.concatenate([[0], (x == extreme).astype(np.int8), [0]])
        edges = np.flatnonzero(np.diff(at))
        longest = max(longest, int(np.max(edges[1::2] - edges[::2])))
    return longest


def option_name(option, flag):
    """The command-line flag (e.g. --rate-Hz) of the record given by ``option``: the flag itself for
    --signal, else the record's own (--baseline-rate-Hz for --baseline)."""
    return flag if option == "--signal" else f"{option}-{flag[2:]}"


def check(x, rate_Hz, slowest_Hz, mesh_Hz, option="--signal"):
    """StudyError (one line) for a record that cannot be diagnosed: not finite, constant, clipped
    (CLIP_RUN equal extreme samples in a row), sampled below MIN_RATE_MESH f_m, or shorter than
    one revolution of the slower member; ``option`` names the record (its rate: ``option``-rate-Hz
    unless it is --signal)."""
    rate_option = option_name(option, "--rate-Hz")
    if x.ndim != 1 or x.size < 2:
        raise StudyError(f"{option}: {x.size} samples; a record needs at least one revolution of each member")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise StudyError(f"{option}: {bad.size} samples are not finite (NaN or inf), the first at sample {bad[0]}; "
                         "remove or repair them", value=float(x[bad[0]]))
    if x.max() == x.min():
        raise StudyError(f"{option}: constant ({x[0]:g}) over all {x.size} samples; no vibration recorded")
    run = clipped_run(x)
    if run >= CLIP_RUN:
        raise StudyError(f"{option}: clipped: {run} consecutive samples at its extreme value ({CLIP_RUN} or more: a "
                         "saturated sensor or converter); record with more headroom", value=run)
    if rate_Hz < MIN_RATE_MESH * mesh_Hz:
        raise StudyError(f"{rate_option} = {rate_Hz:g}: below {MIN_RATE_MESH:g} x the mesh frequency "
                         f"{mesh_Hz:.6g} Hz = {MIN_RATE_MESH * mesh_Hz:.6g} Hz", value=rate_Hz)
    need = math.ceil(rate_Hz / slowest_Hz)
    if x.size < need:
        raise StudyError(f"{option}: {x.size} samples = {x.size / rate_Hz:.4g} s, shorter than one revolution of "
                         f"the slower member ({1 / slowest_Hz:.4g} s at {slowest_Hz:.6g} Hz: {need} samples)", value=x.size)


def check_tacho(tacho, x, option="--tacho"):
    """StudyError (one line) for a tacho channel (``option``) that cannot time the record x: not
    1-D and of x's length, or a sample not finite."""
    if tacho.ndim != 1 or tacho.size != x.size:
        raise StudyError(f"{option}: {tacho.size} samples, the signal {x.size}; both channels must be sampled together "
                         "over the same span", value=tacho.size)
    bad = np.flatnonzero(~np.isfinite(tacho))
    if bad.size:
        raise StudyError(f"{option}: {bad.size} samples are not finite (NaN or inf), the first at sample {bad[0]}",
                         value=float(tacho[bad[0]]))
