"""Files written whole or not at all: written to a hidden temporary sibling, then renamed over
the target (a rename within one folder is atomic on POSIX), so a reader never sees a partial
file and an interrupted write leaves the old one."""
import os
from pathlib import Path


def write(path, writer):
    """``writer(tmp)`` to a hidden sibling of ``path`` (named for this process), then rename it to
    ``path``; the sibling is removed if ``writer`` fails."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        writer(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
