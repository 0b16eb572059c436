"""Sample files with checksums.

A sample is two files in the dataset's ``samples/`` folder, each written atomically (a hidden
temporary sibling, then a rename): ``<id>.npz`` (its signals) and then ``<id>.json``::

    {"format": "gearfault-sweep-sample/1",
     "sha256": {"npz": <sha256 of the npz file's bytes>, "row": <sha256 of the row, canonical JSON>},
     "row": {...}}

The json is written last and carries the checksums of both, so a sample counts as done only
when its json parses and both checksums match: a truncated or corrupted file (or one written
before checksums, without them) is found on resume and recomputed.
"""
import hashlib
import io
import json
from pathlib import Path

import numpy as np

from gearfault.engine import atomic

FORMAT = "gearfault-sweep-sample/1"


class Corrupt(Exception):
    """A sample whose files exist but do not check out: ``path`` is the bad file, the message
    names it and says why."""

    def __init__(self, path, reason):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason = Path(path), reason


def canonical(row):
    """The row as plain JSON values (numpy scalars become floats), as it will be read back."""
    return json.loads(json.dumps(row, default=float))


def row_digest(row):
    return hashlib.sha256(json.dumps(row, sort_keys=True).encode()).hexdigest()


def file_digest(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def paths(folder, sid):
    folder = Path(folder)
    return folder / f"{sid}.npz", folder / f"{sid}.json"


def write(folder, sid, signals, row):
    """Write a sample's signals and row (with the checksums of both); returns the row as stored."""
    npz_path, json_path = paths(folder, sid)
    buffer = io.BytesIO()
    np.savez(buffer, **signals)
    data = buffer.getvalue()
    atomic.write(npz_path, lambda p: p.write_bytes(data))
    row = canonical(row)
    record = {"format": FORMAT, "sha256": {"npz": hashlib.sha256(data).hexdigest(), "row": row_digest(row)}, "row": row}
    atomic.write(json_path, lambda p: p.write_text(json.dumps(record, allow_nan=True)))
    return row


def read(folder, sid):
    """(row, sha256 of the npz) of a sample whose json checks out; None when it was never
    finished (no json); Corrupt (naming the file, saying why) otherwise. The npz itself is
    not read: ``load`` does that."""
    npz_path, json_path = paths(folder, sid)
    if not json_path.exists():
        return None
    try:
        record = json.loads(json_path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError):
        raise Corrupt(json_path, "truncated or corrupted (not valid JSON)") from None
    except OSError as err:
        raise Corrupt(json_path, f"cannot be read ({err.strerror})") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise Corrupt(json_path, "no checksum (written by an earlier gearfault, or not a sample file)")
    sums, row = record.get("sha256"), record.get("row")
    if not isinstance(sums, dict) or not isinstance(row, dict) or row_digest(row) != sums.get("row"):
        raise Corrupt(json_path, "corrupted (its row does not match its checksum)")
    if not npz_path.is_file():
        raise Corrupt(npz_path, f"missing (its {json_path.name} is there)")
    return row, sums.get("npz")


def load(folder, sid):
    """The row of a complete, verified sample (its json and npz both match their checksums);
    None when it was never finished (no json); Corrupt (naming the file, saying why) when its
    files exist but do not check out."""
    found = read(folder, sid)
    if found is None:
        return None
    row, npz_sha = found
    npz_path, json_path = paths(folder, sid)
    try:
        ok = file_digest(npz_path) == npz_sha
    except OSError as err:
        raise Corrupt(npz_path, f"cannot be read ({err.strerror})") from None
    if not ok:
        raise Corrupt(npz_path, f"truncated or corrupted (does not match the checksum in {json_path.name})")
    return row


def load_signals(folder, sid, npz_sha):
    """The signals of a sample ({name: array}), read once and checked against ``npz_sha``."""
    npz_path, json_path = paths(folder, sid)
    try:
        data = npz_path.read_bytes()
    except OSError as err:
        raise Corrupt(npz_path, f"cannot be read ({err.strerror})") from None
    if hashlib.sha256(data).hexdigest() != npz_sha:
        raise Corrupt(npz_path, f"truncated or corrupted (does not match the checksum in {json_path.name})")
    with np.load(io.BytesIO(data)) as npz:
        return {name: npz[name] for name in npz.files}


def discard(folder, sid):
    """Remove a sample's files (the json first: without it the sample is not done)."""
    for path in reversed(paths(folder, sid)):
        try:
            path.unlink()
        except FileNotFoundError:
            pass


def remove_leftovers(folder, sids):
    """Remove the temporary siblings (``.<id>.npz.<pid>.tmp``) that a worker killed while
    writing left behind, for samples whose files are complete; returns how many."""
    removed = 0
    for sid in sids:
        for path in Path(folder).glob(f".{sid}.*.tmp"):
            try:
                path.unlink()
                removed += 1
            except FileNotFoundError:
                pass
    return removed

