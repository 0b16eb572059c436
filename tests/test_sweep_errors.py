"""The sweep command's folders and scheduler: every mistake is one line (exit 2), quickly, and
leaves no folder behind: --summary without a dataset, --out on a file or in a read-only folder,
an unreachable or malformed --scheduler."""
import json
import os
import shutil
import socket
import subprocess
import sys
import time

import pytest

pytest.importorskip("distributed", reason="the [sweep] extra (pip install -e '.[sweep]') is not installed")
pytest.importorskip("pandas", reason="the [sweep] extra (pip install -e '.[sweep]') is not installed")

from gearfault_cli import assert_one_line_error, run  # noqa: E402
from gearfault.sweep import cluster as sweep_cluster, runner as sweep, spec as spec_mod  # noqa: E402

SPEC = """
[sweep]
study = "thesis"
[vary]
"fault.crack_mm" = [0.0]
[measurement]
sample_rate_Hz = 10000.0
revolutions = 1
"""


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    return str(path)


def _free_port():
    """A loopback port nothing listens on."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_long_path_is_cut_in_the_middle():
    """A path too long for a one-line message keeps its root and its last folder."""
    path = "/home/user/" + "deep/" * 20 + "sweep-A"
    shown = spec_mod.cut(path)
    assert len(shown) == 60 and shown.startswith("/home/user/") and shown.endswith("/sweep-A") and "..." in shown
    assert spec_mod.cut("/short/path") == "/short/path"


def test_summary_without_a_dataset(tmp_path):
    assert_one_line_error(run("sweep", "--summary", str(tmp_path / "nope")), "no such folder")
    (tmp_path / "empty").mkdir()
    assert_one_line_error(run("sweep", "--summary", str(tmp_path / "empty")), "no sweep dataset there (no samples.parquet)")
    (tmp_path / "unfinished" / "samples").mkdir(parents=True)
    (tmp_path / "file").write_text("x")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "samples.parquet").write_bytes(b"not parquet")
    for folder, needle in (("unfinished", "the sweep is unfinished: run it again to resume"), ("file", "no such folder"),
                           ("bad", "samples.parquet cannot be read")):
        with pytest.raises(sweep.SweepError, match=needle) as err:
            sweep.summary(tmp_path / folder)
        assert str(err.value).startswith(f"--summary {spec_mod.cut(tmp_path / folder, 80)}: ") and "\n" not in str(err.value)


def test_out_on_a_file(tmp_path, spec):
    (tmp_path / "file").write_text("x")
    assert_one_line_error(run("sweep", spec, "--out", str(tmp_path / "file")), "is a file, not a folder")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "samples").write_text("x")
    assert_one_line_error(run("sweep", spec, "--out", str(tmp_path / "out")), "samples is a file, not a folder")


def _tree(folder):
    return sorted((str(p.relative_to(folder)), p.read_bytes() if p.is_file() else None) for p in folder.rglob("*"))


def test_out_on_a_users_folder_is_refused_and_untouched(tmp_path, spec):
    """A folder holding the user's own manifest.json and samples/ (no sweep marker) is refused in
    one line before any work, and nothing in it changes; a new or empty folder gets the marker,
    and a second run into it (an earlier sweep's folder) is accepted."""
    mine = tmp_path / "mine"
    (mine / "samples").mkdir(parents=True)
    (mine / "manifest.json").write_text('{"mine": true}\n')
    (mine / "samples" / "a.json").write_text("{}\n")
    before = _tree(mine)
    assert_one_line_error(run("sweep", spec, "--out", str(mine)), "exists and is not an earlier gearfault sweep")
    assert _tree(mine) == before
    (mine / sweep.MARKER).write_text("{}\n")
    with pytest.raises(sweep.SweepError, match="is not a gearfault sweep marker"):
        sweep.prepare(mine)
    empty = tmp_path / "empty"
    empty.mkdir()
    for target in (empty, tmp_path / "new"):
        outdir, folder, _ = sweep.prepare(target)
        assert json.loads((outdir / sweep.MARKER).read_text()) == {"toolkit": "gearfault", "dataset": "sweep"}
        (folder / "x.json").write_text("{}\n")
        assert sweep.prepare(target)[0] == outdir                   # an earlier sweep's folder: accepted


def test_out_in_a_read_only_folder(tmp_path, spec):
    """A folder the user cannot write in (as root, in a user namespace without root's rights)."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    prefix = []
    if os.geteuid() == 0:
        if not shutil.which("unshare") or subprocess.run(["unshare", "-U", "true"]).returncode != 0:
            pytest.skip("running as root without user namespaces: no folder is read-only")
        prefix = ["unshare", "-U"]
    try:
        for out, needle in ((ro, "cannot create"), (ro / "new", "cannot create")):
            done = subprocess.run([*prefix, sys.executable, "-m", "gearfault", "sweep", spec, "--out", str(out)],
                                  capture_output=True, text=True)
            assert_one_line_error(done, f"--out {out}: {needle}")
            assert "Permission denied" in done.stderr
        ro.chmod(0o755)
        (ro / "samples").mkdir()
        (ro / sweep.MARKER).write_text('{"toolkit": "gearfault", "dataset": "sweep"}\n')     # an earlier sweep's
        ro.chmod(0o555)
        done = subprocess.run([*prefix, sys.executable, "-m", "gearfault", "sweep", spec, "--out", str(ro)],
                              capture_output=True, text=True)
        assert_one_line_error(done, f"--out {ro}: cannot write in {ro}")
    finally:
        ro.chmod(0o755)


def test_unreachable_scheduler_is_one_line_within_the_timeout(tmp_path, spec):
    assert sweep_cluster.CONNECT_TIMEOUT_S <= 8 and sweep_cluster.connect_timeout() <= 8   # the default: 30 s in Dask
    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "gearfault", "sweep", spec, "--out", str(tmp_path / "o"),
                           "--scheduler", address], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "1s"})
    assert time.monotonic() - t0 < 20      # the 1 s asked for plus start-up on a loaded machine; Dask's own 30 s fails
    assert_one_line_error(done, f"--scheduler {address}: no Dask scheduler answered within 1 s")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("address,needle", [
    ("nonsense", "not a scheduler address"),
    ("tcp://127.0.0.1", "missing port number"),
    ("foo://127.0.0.1:1", "unknown address scheme"),
    ("inproc://x", "not a scheduler address"),
])
def test_malformed_scheduler_address(tmp_path, spec, address, needle):
    with pytest.raises(sweep.SweepError, match=needle) as err:
        sweep.run(spec, tmp_path / "o", scheduler=address, progress=lambda m: None)
    assert str(err.value).startswith(f"--scheduler {address}: ") and "\n" not in str(err.value)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("workers", [0, True, 2.0, 10 ** 6])
def test_bad_worker_count(tmp_path, spec, workers):
    with pytest.raises(sweep.SweepError, match=r"--workers = .*: must be an integer in \[1, 512\]"):
        sweep.run(spec, tmp_path / "o", workers=workers, progress=lambda m: None)
    assert not (tmp_path / "o").exists()


def test_embedded_cluster_without_cryptography_is_one_line(tmp_path, spec, monkeypatch):
    """No TLS, no embedded cluster: without the cryptography package the sweep says so."""
    from distributed.security import Security

    def unavailable(cls, **kwargs):
        raise ImportError("Using `Security.temporary` requires `cryptography`")
    monkeypatch.setattr(Security, "temporary", classmethod(unavailable))
    with pytest.raises(sweep.SweepError, match="needs the cryptography package") as err:
        sweep.run(spec, tmp_path / "o", workers=1, progress=lambda m: None)
    assert "\n" not in str(err.value)
    assert not (tmp_path / "o").exists()
