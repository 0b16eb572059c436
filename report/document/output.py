"""The report's output folder (``gearfault report --out DIR``): what may be replaced, and how.

A build renders into a hidden staging folder beside DIR and swaps it into place only when it
has finished, so DIR holds either the earlier report or the new one, never half of each. The
rules, in the order a build uses them::

    out = check_target(args.out)          # refuse before any work; touches nothing
    with locked(out, progress):           # one build per DIR at a time: a second one waits
        clean_leftovers(out)              # hidden folders of a killed earlier build for DIR
        staged = staging_dir(out)         # hidden sibling of DIR: same file system
        ... write index.html, report.pdf, tvms.csv, *.json into staged ...
        try_cache(lambda: copy_to_cache(staged), "writing the report cache")
        replace_atomically(staged, out)   # the marker, then the exchange

The exchange is one system call (Linux ``renameat2(RENAME_EXCHANGE)``), so at every instant DIR
holds the complete earlier report or the complete new one; where the system or file system has
no such call, DIR is moved aside and the new report moved in (two renames: a build killed
between them leaves DIR missing until the next build renames the earlier report back). The lock
is an ``flock`` on the hidden file ``.gearfault-lock-<name>`` beside DIR, kept there.

DIR may be a missing path (missing parents are created), an empty folder, or an earlier
gearfault report. An earlier report is recognised by the marker file ``.gearfault-report``
that :func:`replace_atomically` writes into every report: JSON ::

    {"toolkit": "gearfault", "version": "<gearfault version>", "files": ["index.html", ...]}

``files`` lists, relative to DIR and with ``/`` separators, every file of the report (a
sub-folder, if a report ever has one, as ``"name/"``; the folders on the way to a listed file
are implied). Anything else is refused with an :class:`OutputError`, whose message is one line
naming the path and what is allowed: a plain file, a symbolic link, a non-empty folder without
the marker, a marked folder that also holds files the marker does not list (the user's own),
``/`` or another mount point, the home directory, the current working directory or a folder
holding it, an unwritable place. Nothing is ever renamed to ``DIR.old`` and no file of the
user's is deleted: the only things this module deletes are an earlier report as a whole (after
the check above) and its own temporary folders.

The temporary folders are hidden siblings of DIR whose names start with :data:`TMP_PREFIX` and
encode what they are, the host, the owning process and DIR's name::

    .gearfault-tmp-new-<host>-<pid>-<token>-<name>     the build being staged
    .gearfault-tmp-prev-<host>-<pid>-<token>-<name>    the earlier report during the swap

so that :func:`clean_leftovers` removes those of a killed build for this DIR (owner process
gone, same host) and nothing else.
"""
import ctypes
import errno
import fcntl
import hashlib
import json
import os
import re
import secrets
import shutil
import signal
import socket
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path

from gearfault.engine.keys import StudyError

MARKER = ".gearfault-report"
"""Name of the marker file that identifies a folder as a gearfault report."""
TOOLKIT = "gearfault"
"""Value of the marker's ``"toolkit"`` key."""
TMP_PREFIX = ".gearfault-tmp-"
"""Prefix of every temporary folder this module creates beside the output folder."""

_KINDS = ("new", "prev")
LOCK_PREFIX = ".gearfault-lock-"
"""Prefix of the lock file beside the output folder (``locked``)."""
#: The steps of a swap at which the test hook ``GEARFAULT_TEST_KILL_AT`` (a step name) SIGKILLs
#: the process, to check that a kill at any step leaves a complete report (tests/test_output_folder.py).
KILL_STEPS = ("staged", "marker", "exchanged", "removed", "moved_aside", "moved_in")
_RENAME_EXCHANGE, _AT_FDCWD = 2, -100
_TMP_NAME = re.compile(r"\.gearfault-tmp-(new|prev)-([0-9a-f]{8})-([0-9]+)-([0-9a-f]+)-(.*)", re.DOTALL)
_MAX_TAG = 100          # bytes of the output folder's name kept in a temporary name (NAME_MAX is 255)


class OutputError(StudyError):
    """The output folder cannot be used or replaced; the message is one line."""


class CacheWarning(UserWarning):
    """Writing (or reading) the report cache failed; the build itself went on."""


# --- checking the target ---------------------------------------------------------------------

def check_target(out, option="--out"):
    """Check that the report may be written to ``out``, before any work; return it as an
    absolute :class:`~pathlib.Path` (not resolved through symbolic links).

    Allowed: a missing path (missing parents are created later, but every existing ancestor
    must be a folder), an empty folder, or an earlier gearfault report (a folder with the
    :data:`MARKER` file and nothing the marker does not list). Raises :class:`OutputError`
    otherwise; nothing is created, renamed or deleted either way. ``option`` is the name the
    message uses for the path (the command-line option).
    """
    if not isinstance(out, (str, bytes, os.PathLike)):
        raise OutputError(f"{option} = {' '.join(repr(out).split())[:80]}: must be a folder path (str or os.PathLike)")
    given = os.fspath(out)
    target = _absolute(given)
    _check(target, given, option)
    return target


def read_marker(folder):
    """The parsed marker of ``folder`` (a dict with ``toolkit``, ``version`` and ``files``), or
    None when it has none; raises :class:`OutputError` for a marker that is not gearfault's."""
    try:
        return _load_marker(Path(folder))
    except ValueError as exc:
        raise OutputError(f"{_show(folder)}: {exc}") from None


def _load_marker(folder):
    path = folder / MARKER
    if not os.path.lexists(path):
        return None
    try:
        if path.is_symlink() or not path.is_file():
            raise ValueError("not a regular file")
        data = json.loads(path.read_text(encoding="utf-8"))
        if not (isinstance(data, dict) and data.get("toolkit") == TOOLKIT and isinstance(data.get("files"), list)
                and all(isinstance(f, str) for f in data["files"])):
            raise ValueError("not written by gearfault")
    except (OSError, ValueError) as exc:
        raise ValueError(f"its {MARKER} file is not a gearfault report marker: {_one_line(exc)}") from None
    return data


def _check(target, given, option):
    where = f"{option} {_show(given)}"
    allowed = "give an empty or new folder"
    if os.path.islink(target):
        raise OutputError(f"{where}: is a symbolic link (to {_show(os.readlink(target))}); "
                          f"give the folder it points to, or an empty or new folder")
    if not os.path.lexists(target):
        ancestor = target.parent
        while not os.path.lexists(ancestor):
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise OutputError(f"{where}: {_show(ancestor)} is a file, not a folder; {allowed}")
        _writable(ancestor, where)
        return
    if not target.is_dir():
        raise OutputError(f"{where}: is a file, not a folder; {allowed}")
    _special(target, where)
    _writable(target.parent, where)
    _writable(target, where)
    try:
        marker = _load_marker(target)
    except ValueError as exc:
        raise OutputError(f"{where}: exists and is not an earlier gearfault report ({exc}); {allowed}") from None
    if marker is None:
        found = _entries(target)
        if found:
            raise OutputError(f"{where}: exists and is not an earlier gearfault report (holds {_some(found)}); "
                              f"{allowed}")
        return
    listed = _allowed(marker["files"])
    extra = [e for e in _entries(target) if e not in listed and e != MARKER]
    if extra:
        raise OutputError(f"{where}: is an earlier gearfault report but also holds {_some(extra)}, which the "
                          f"report did not write; move it away or give an empty or new folder")


def _special(target, where):
    """Folders that must never be renamed away: mount points (``/``), the home directory, the
    current working directory and the folders holding it."""
    real = os.path.realpath(target)
    if real == os.path.realpath(os.sep) or os.path.ismount(target):
        raise OutputError(f"{where}: is {'the root folder' if real == os.path.realpath(os.sep) else 'a mount point'}, "
                          f"which a build cannot replace; give a new or empty folder inside it")
    try:
        home = os.path.realpath(Path.home())
    except (RuntimeError, KeyError, OSError):
        home = None
    if home is not None and real == home:
        raise OutputError(f"{where}: is the home directory; give a new or empty folder inside it, e.g. ~/report")
    try:
        cwd = os.path.realpath(os.getcwd())
    except OSError:
        return
    if cwd == real or cwd.startswith(real.rstrip(os.sep) + os.sep):
        what = "the current working directory" if cwd == real else "a folder holding the current working directory"
        raise OutputError(f"{where}: is {what}, which the build would rename away; "
                          f"give a new or empty folder inside it, e.g. ./report")


def _writable(folder, where):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{where}: cannot write in {_show(folder)} (permission denied or read-only); "
                          f"give a folder you can write to")


def _entries(folder, rel=""):
    """Every entry below ``folder`` relative to it, folders with a trailing ``/``; symbolic links
    are entries, never followed."""
    found = []
    with os.scandir(folder) as it:
        for entry in sorted(it, key=lambda e: e.name):
            name = rel + entry.name
            if entry.is_dir(follow_symlinks=False):
                found.append(name + "/")
                found.extend(_entries(entry.path, name + "/"))
            else:
                found.append(name)
    return found


def _allowed(files):
    """The entries a marker's file list accounts for: the files and the folders leading to them."""
    allowed = set()
    for name in files:
        allowed.add(name)
        parts = name.rstrip("/").split("/")
        for i in range(1, len(parts)):
            allowed.add("/".join(parts[:i]) + "/")
    return allowed


# --- staging, swapping and cleaning up --------------------------------------------------------

def staging_dir(out):
    """Create and return the folder to build the report in: a hidden sibling of ``out``
    (``.gearfault-tmp-new-...``, mode 0755) on the same file system, so that the final rename is
    atomic. Creates ``out``'s missing parents."""
    out = _absolute(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staged = _make_tmp(out, "new")
    staged.chmod(0o755)
    _step("staged")
    return staged


@contextmanager
def locked(out, progress=None):
    """Hold an exclusive ``flock`` on ``.gearfault-lock-<name>`` beside ``out`` (creating
    ``out``'s parents): a second build of the same folder waits here, saying so through
    ``progress``, until the first has finished or died (the kernel releases the lock)."""
    out = _absolute(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(out.parent / f"{LOCK_PREFIX}{_tag(out.name)}", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            if progress:
                progress(f"waiting: another build (process {holder}) is writing {_show(out)}")
            fcntl.flock(fd, fcntl.LOCK_EX)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield out
    finally:
        os.close(fd)                        # releases the lock


@contextmanager
def staged(out, progress=None):
    """The staging folder of a build of ``out`` (``check_target``'s): under the folder's lock
    (``locked``), leftovers of interrupted builds removed; when the block ends, ``out`` is
    replaced by it atomically (``replace_atomically``), or it is removed if the block raised."""
    with locked(out, progress):
        clean_leftovers(out)
        tmp = staging_dir(out)
        try:
            yield tmp
            replace_atomically(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def _exchange(a, b):
    """Swap the directory entries ``a`` and ``b`` in one step (Linux >= 3.15, glibc >= 2.28:
    renameat2 with RENAME_EXCHANGE); False where the system or the file system has no such call."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        call = ctypes.CDLL(None, use_errno=True).renameat2
    except AttributeError:
        return False
    call.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if call(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), os.fspath(b))


def _step(name):
    """The kill hook of the tests (``KILL_STEPS``); nothing unless GEARFAULT_TEST_KILL_AT names this step."""
    if os.environ.get("GEARFAULT_TEST_KILL_AT") == name:
        os.kill(os.getpid(), signal.SIGKILL)


def replace_atomically(staged_dir, out, files=None):
    """Write the :data:`MARKER` into ``staged_dir`` and swap ``staged_dir`` into place as
    ``out``; return ``out`` as an absolute Path.

    ``files`` are the paths, relative to ``staged_dir``, the build wrote; whatever else
    ``staged_dir`` holds is listed too (the default, None, lists everything), as it will be part
    of the report. ``out`` is checked again as by :func:`check_target` (the user may have put a
    file there during the build). If it exists it is renamed to a hidden sibling
    (``.gearfault-tmp-prev-...``), ``staged_dir`` is renamed to ``out`` and the earlier report is
    deleted; if that second rename fails, the earlier report is renamed back and the error
    re-raised. ``staged_dir`` is left to the caller on failure. Where ``_exchange`` works, the
    two renames are one exchange instead: ``out`` is never missing.
    """
    staged = Path(staged_dir)
    out = _absolute(out)
    names = set(files or ()) | {e for e in _entries(staged) if e != MARKER}
    names = sorted(n.replace(os.sep, "/") for n in names)
    from gearfault import __version__
    (staged / MARKER).write_text(json.dumps({"toolkit": TOOLKIT, "version": __version__, "files": names},
                                            indent=1) + "\n", encoding="utf-8")
    _step("marker")
    if not os.path.lexists(out):
        out.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staged, out)
        return out
    _check(out, os.fspath(out), "--out")
    if _exchange(staged, out):
        _step("exchanged")
        shutil.rmtree(staged, ignore_errors=True)     # now the earlier report; a remnant is a leftover
        _step("removed")
        return out
    prev = _make_tmp(out, "prev")
    try:
        os.replace(out, prev)       # onto the empty placeholder: POSIX rename replaces an empty folder
    except BaseException:
        prev.rmdir()
        raise
    _step("moved_aside")
    try:
        os.replace(staged, out)
    except BaseException as exc:
        try:
            if os.path.lexists(out) and not os.path.islink(out) and out.is_dir() and not any(out.iterdir()):
                out.rmdir()
            os.replace(prev, out)
        except OSError as again:
            raise OutputError(f"{_show(out)}: replacing it failed ({_one_line(exc)}) and so did restoring the "
                              f"earlier report ({_one_line(again)}); it is kept in {_show(prev)}") from exc
        raise
    _step("moved_in")
    shutil.rmtree(prev, ignore_errors=True)     # a remnant is a leftover that clean_leftovers removes later
    return out


def clean_leftovers(out):
    """Remove the temporary folders of killed earlier builds for ``out``; return what was
    removed or restored (a list of Paths).

    Only folders beside ``out`` named ``.gearfault-tmp-<kind>-<host>-<pid>-<token>-<name>``
    with ``<name>`` standing for ``out``'s name, this host and a process that no longer
    exists are touched; anything else, including the folders of a running build, is kept. When
    a build was killed in the middle of the swap (``out`` missing, the earlier report waiting in
    a ``prev`` folder), the earlier report is renamed back to ``out`` instead of deleted.
    Failures to delete are ignored: the next build tries again.
    """
    out = _absolute(out)
    parent = out.parent
    if not parent.is_dir():
        return []
    tag, host = _tag(out.name), _host()
    dead = {"new": [], "prev": []}
    with os.scandir(parent) as it:
        for entry in it:
            m = _TMP_NAME.fullmatch(entry.name)
            if (m and m.group(5) == tag and m.group(2) == host and entry.is_dir(follow_symlinks=False)
                    and not _alive(int(m.group(3)))):
                dead[m.group(1)].append(Path(entry.path))
    touched = []
    if dead["prev"] and not os.path.lexists(out):
        latest = max(dead["prev"], key=lambda p: p.stat().st_mtime)
        try:
            os.rename(latest, out)
            dead["prev"].remove(latest)
            touched.append(latest)
        except OSError:
            pass
    for path in dead["new"] + dead["prev"]:
        shutil.rmtree(path, ignore_errors=True)
        if not os.path.lexists(path):
            touched.append(path)
    return touched


def _make_tmp(out, kind):
    assert kind in _KINDS
    for _ in range(100):
        path = out.parent / f"{TMP_PREFIX}{kind}-{_host()}-{os.getpid()}-{secrets.token_hex(4)}-{_tag(out.name)}"
        try:
            os.mkdir(path, 0o700)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"{_show(out.parent)}: no free name for a temporary folder")


def _tag(name):
    """``out``'s name as it appears in a temporary name: itself, or a hash when long."""
    raw = os.fsencode(name)
    if len(raw) <= _MAX_TAG and not name.startswith("~"):
        return name
    return "~" + hashlib.sha256(raw).hexdigest()[:16]


def _host():
    return hashlib.sha256(socket.gethostname().encode("utf-8", "surrogateescape")).hexdigest()[:8]


def _alive(pid):
    """Whether process ``pid`` may still exist (anything but a definite no counts as alive)."""
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError, ValueError):
        return True
    return True


# --- the cache ---------------------------------------------------------------------------------

def try_cache(action, description):
    """Run ``action()`` and return its result; when it raises OSError (a read-only or full cache,
    ``shutil.Error`` included) issue a one-line :class:`CacheWarning` naming ``description`` and
    return None, so that the build still lands. Other exceptions propagate."""
    try:
        return action()
    except OSError as exc:
        warnings.warn(f"{description} failed, the report is built without it: {_one_line(exc)}",
                      CacheWarning, stacklevel=2)
        return None


# --- messages ----------------------------------------------------------------------------------

def _absolute(path):
    return Path(os.path.abspath(os.fspath(path)))


def _show(path):
    text = os.fspath(path)
    text = os.fsdecode(text) if isinstance(text, bytes) else text
    return text if text.isprintable() else repr(text)


def _one_line(exc):
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _some(names, n=3):
    shown = ", ".join(_show(name) for name in names[:n])
    return shown + (f", ... ({len(names)} entries)" if len(names) > n else "")
