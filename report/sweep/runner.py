"""Fault-severity sweeps: labelled vibration datasets from the physics, on Dask.

A sweep spec (TOML) names a base study, a design (a full grid, or a seeded random design) over
study keys and measurement settings, and the measurement defaults:

    [sweep]
    study = "thesis"
    design = "random"          # or "grid"
    samples = 200              # random only (an integer in [1, 100000])
    seed = 1                   # an integer >= 0 (default 0)
    [vary]                     # grid: lists; random: {low, high} (uniform) or lists (choice)
    "fault.crack_percent" = { low = 0.0, high = 70.0 }
    "fault.pitting" = ["none", "slight", "moderate", "severe"]
    "measurement.snr_dB" = { low = 10.0, high = 40.0 }
    [measurement]
    sample_rate_Hz = 20000.0   # anti-aliased resampling (>= 80 dB from the new Nyquist), in [1, 1e7]
    revolutions = 2            # recorded revolutions of the faulty member, an integer in [1, 1000]
    snr_dB = 40.0              # additive white Gaussian noise, SNR on each signal's RMS, in [-20, 200]
    sensor = "accelerometer"   # optional: the study's measurement.sensor, bandwidth_Hz, filter_order,
    bandwidth_Hz = 5000.0      #   resonance_Hz, resonance_damping (`gearfault keys`)

Each sample's signals pass the study's measurement chain (engine.signals.measure: sensor,
resampling, noise seeded by the sample id) and its indicators are those of the measured samples
(or their 4x interpolation with measurement.indicators, signals.indicator_signals); ``CHAIN_VERSION`` is in the
content address, so samples of an earlier chain are recomputed.

The spec is checked strictly before any work (``spec``): unknown sections and keys, wrong types
(a boolean is not a number; an integer key takes only an integer), values out of range, every
listed value of a study key, and every sample's study; each mistake is one ``SweepError`` line
naming the key, the value and what is allowed. A random range over an integer key draws
integers in [low, high]. A grid has at most 100000 combinations.

Every sample is content-addressed (sha256 of its parameters and the generated code's hash):
its signals (`samples/<id>.npz`) and its row (`samples/<id>.json`, which also holds the sha256
of both) are written atomically by the worker (``store``), so a repeated or interrupted run
resumes without recomputing or duplicating; a sample file found truncated or corrupted on
resume is recomputed, with a warning naming the file. Dask retries the task of a worker that
died. The dataset is then assembled from the sample files: `samples.parquet` (one row per
sample: every study key `study.*`, the varied parameters `param.*`, labels, indicators, TVMS
minimum), `signals.h5` (one group per sample id, chunked and compressed datasets
`displacement_m`, `acceleration_m_s2` with the sampling rate as an attribute) and
`manifest.json` (toolkit version, code hash, spec).

Dask and security (``cluster``). Without ``--scheduler`` the sweep starts an embedded Dask
LocalCluster of ``--workers`` processes on 127.0.0.1, secured with Dask's own TLS and temporary
credentials made for the run (``distributed.security.Security.temporary()``, held in memory;
it needs the ``cryptography`` package): a connection without them (another user of the machine)
is refused, so nobody else can run code through it. With ``--scheduler ADDRESS`` the sweep is a
client of that cluster with the security of the Dask configuration, as any Dask client; for a
cluster secured with TLS, give the address as ``tls://host:8786`` and its credentials as Dask
config, in the environment::

    export DASK_DISTRIBUTED__COMM__REQUIRE_ENCRYPTION=True
    export DASK_DISTRIBUTED__COMM__TLS__CA_FILE=/path/to/ca.pem
    export DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT=/path/to/client-cert.pem
    export DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY=/path/to/client-key.pem
    gearfault sweep spec.toml --out out/sweep --scheduler tls://host:8786

or in a Dask config file (``~/.config/dask/distributed.yaml``)::

    distributed:
      comm:
        require-encryption: true
        tls:
          ca-file: /path/to/ca.pem
          client: {cert: /path/to/client-cert.pem, key: /path/to/client-key.pem}

(``distributed.client.security-loader`` works too). A ``tcp://`` scheduler is unauthenticated:
whoever reaches its port can run code on its workers, so use one only on a network you trust.
The connection must succeed within 8 s (``cluster.CONNECT_TIMEOUT_S``; the Dask config's
``distributed.comm.timeouts.connect`` when shorter), else one line says so (within 10 s of the
command's start). A sweep with no
live worker for 60 s (``cluster.NO_WORKER_TIMEOUT_S``) stops with one line, keeping the samples
done: running it again resumes.
"""
import json
import os
import time
import warnings
from importlib import metadata
from pathlib import Path

import numpy as np

from gearfault import generated
from gearfault.analysis import fault_tables as thesis_tables
from gearfault.engine import atomic, dynamics, signals, study as study_mod
from gearfault.sweep import cluster, store
from gearfault.sweep.spec import MEASUREMENT, SweepError, cut, measured_study, show  # noqa: F401 (re-exported)
from gearfault.sweep.spec import load as load_spec  # noqa: F401 (re-exported)

#: At most this many corrupted sample files are named one by one in warnings.
MAX_NAMED_WARNINGS = 10
DATASET_FILES = ("samples.parquet", "signals.h5", "manifest.json")
#: The marker file of a sweep's dataset folder (JSON {"toolkit": "gearfault", "dataset": "sweep"}),
#: written before anything else: --out takes a new or empty folder, or one holding it.
MARKER = ".gearfault-sweep"
#: Version of the record and measurement chain, in the content address: samples of an earlier
#: one (1: every Nth point, no anti-alias filter; 2: scipy.signal.resample_poly's default filter,
#: indicators on the 4x interpolation; 3: records after a fixed dynamics.settle_s instead of the
#: periodic steady state) are recomputed, not resumed.
CHAIN_VERSION = 4


def sample_id(sample):
    """Content address of a sample: its study, measurement and the generated code's hash."""
    import hashlib
    text = json.dumps({"study": sample["study"], "measurement": sample["measurement"], "code": generated.SOURCE_HASH,
                       "chain": CHAIN_VERSION},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _done_row(folder, sid):
    """The verified row of a finished sample, or None (not finished, or not checking out)."""
    try:
        return store.load(folder, sid)
    except store.Corrupt:
        return None


def run_sample(task):
    """Compute one sample (or return it if its files exist and check out): the worker's task."""
    folder = Path(task["folder"])
    row = _done_row(folder, task["id"])
    if row is not None:
        return row
    clock = [time.perf_counter()]
    meas = task["measurement"]
    st = measured_study(study_mod.Study(task["study"], "sweep"), meas, int(task["id"], 16) % 2 ** 63)
    t = dynamics.timing(st)
    tvms_min = thesis_tables.minimum(st)
    clock.append(time.perf_counter())
    response = dynamics.simulate(st, meas["revolutions"] * t["fault_revolution_s"])
    measured = signals.sampled(response, st)
    out, row = {}, {"id": task["id"], **{f"param.{k}": v for k, v in task["varied"].items()}}
    for name, unit in (("displacement", "m"), ("acceleration", "m_s2")):
        dt, x = measured[name]
        out[f"{name}_{unit}"] = x
        dt_i, x_i = signals.indicator_signals(st, {name: (dt, x)})[name]
        stable = response.steady.stable                  # an unstable point's numbers are withheld (NaN)
        for key, value in signals.indicators(x_i, dt_i, t["mesh_Hz"], t["fault_rotation_Hz"]).items():
            row[f"{name}.{key}"] = value if stable else float("nan")
        row[f"{name}.max"] = float(np.max(np.abs(x - x.mean()))) if stable else float("nan")
    row["steady_state.stable"] = bool(response.steady.stable)
    row["steady_state.largest_floquet_multiplier"] = response.steady.spectral_radius
    row.update({f"study.{k}": (json.dumps(v) if isinstance(v, list) else v) for k, v in st.values.items()})
    row.update({
        "label.fault_member": st["fault.gear"], "label.crack_mm": st.fault.crack_m * 1e3,
        "label.pitting": st["fault.pitting"], "label.pits": len(st.fault.pits), "label.faulty": st.fault.any,
        "tvms_min_N_per_m": tvms_min,
        "sample_rate_Hz": 1.0 / measured["displacement"][0], "samples_per_signal": out["displacement_m"].size,
        "measurement.revolutions": meas["revolutions"], "measurement.snr_dB": meas["snr_dB"],
        "input_speed_Hz": st["dynamics.input_speed_Hz"], "load_torque_Nm": st["load.driving_torque_Nm"],
    })
    clock.append(time.perf_counter())
    row = store.write(folder, task["id"], out, row)
    clock.append(time.perf_counter())
    # cost breakdown, kept out of the (deterministic) dataset
    (folder / f"{task['id']}.cost").write_text(json.dumps(dict(zip(("tvms_s", "dynamics_s", "io_s"), np.diff(clock)))))
    return row


def _probe(folder, shown):
    """SweepError (one line) unless a file can be created in ``folder``."""
    probe = folder / f".gearfault-probe-{os.getpid()}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise SweepError(f"--out {shown}: cannot write in {folder} ({err.strerror}); give a writable folder") from None


def prepare(outdir):
    """(dataset folder, its samples/ folder, whether this call made it): made, marked (``MARKER``)
    and checked writable; SweepError (one line, naming --out) for a file, a folder that is
    neither empty nor an earlier sweep's (nothing in it is touched), a folder that cannot be
    made or written."""
    if not isinstance(outdir, (str, Path)) or not str(outdir).strip():
        raise SweepError(f"--out = {show(outdir)}: must be a folder path")
    outdir = Path(outdir)
    shown = cut(str(outdir), 80)
    folder = outdir / "samples"
    for path in (outdir, folder):
        try:
            not_a_folder = path.exists() and not path.is_dir()
        except OSError as err:           # e.g. a name too long
            raise SweepError(f"--out {shown}: not a usable path ({err.strerror})") from None
        if not_a_folder:
            raise SweepError(f"--out {shown}: {cut(path, 80)} is a file, not a folder; give a new or earlier sweep's folder")
    fresh = not outdir.exists()
    if not fresh:
        _check_earlier(outdir, shown)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SweepError(f"--out {shown}: cannot create {folder} ({err.strerror}); give a writable folder") from None
    for path in (outdir, folder):
        _probe(path, shown)
    if not (outdir / MARKER).is_file():
        staged = outdir / f"{MARKER}.{os.getpid()}"
        staged.write_text(json.dumps(_MARK) + "\n", encoding="utf-8")
        os.replace(staged, outdir / MARKER)
    for name in DATASET_FILES:
        if (outdir / name).is_dir():
            raise SweepError(f"--out {shown}: {outdir / name} is a folder; the dataset writes a file there")
    return outdir, folder, fresh


_MARK = {"toolkit": "gearfault", "dataset": "sweep"}


def _check_earlier(outdir, shown):
    """SweepError unless the existing folder ``outdir`` is empty or marked as a sweep's dataset."""
    try:
        names = sorted(os.listdir(outdir))
        marked = json.loads((outdir / MARKER).read_text(encoding="utf-8")) == _MARK if MARKER in names else None
    except (OSError, UnicodeDecodeError, ValueError):
        marked = False
    if marked is False:
        raise SweepError(f"--out {shown}: its {MARKER} file is not a gearfault sweep marker; give a new or empty "
                         "folder, or an earlier sweep's")
    if names and marked is None:
        listed = ", ".join(cut(n, 40) for n in names[:3]) + (f", ... ({len(names)} entries)" if len(names) > 3 else "")
        raise SweepError(f"--out {shown}: exists and is not an earlier gearfault sweep (holds {listed}); give a new or "
                         "empty folder, or an earlier sweep's")


def pending(folder, ids):
    """The ids still to compute; corrupted or truncated sample files are removed (to be
    recomputed), each named in a warning."""
    todo, bad = [], []
    for sid in ids:
        try:
            if store.load(folder, sid) is None:
                todo.append(sid)
        except store.Corrupt as err:
            bad.append((sid, err))
            todo.append(sid)
    for n, (sid, err) in enumerate(bad):
        if n < MAX_NAMED_WARNINGS:
            warnings.warn(f"{err}; recomputing the sample", stacklevel=3)
        store.discard(folder, sid)
    if len(bad) > MAX_NAMED_WARNINGS:
        warnings.warn(f"{folder}: {len(bad) - MAX_NAMED_WARNINGS} more sample files did not check out; "
                      "recomputing them", stacklevel=3)
    return todo


def run(spec_path, outdir, workers=1, scheduler=None, progress=print, limit=None):
    """Run a sweep on Dask (a TLS-secured LocalCluster of ``workers`` processes, or the
    scheduler at the address ``scheduler``) and assemble the dataset; ``limit`` stops after
    that many new samples (an interruption). Returns the dataset folder, or None when
    interrupted. Every user error is a one-line SweepError, raised before any work."""
    spec, samples = load_spec(spec_path)
    if scheduler is None:
        if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= cluster.MAX_WORKERS:
            raise SweepError(f"--workers = {show(workers)}: must be an integer in [1, {cluster.MAX_WORKERS}]")
    outdir, folder, fresh = prepare(outdir)
    tasks = [{**s, "id": sample_id(s), "folder": str(folder)} for s in samples]
    unique = {t["id"]: t for t in tasks}
    todo_ids = pending(folder, list(unique))
    todo = [unique[i] for i in todo_ids]
    if limit is not None:
        todo = todo[:limit]
    if todo:
        try:
            _compute(todo, workers, scheduler, progress, already=len(unique) - len(todo_ids), total=len(unique))
        except SweepError:
            if fresh:               # nothing was computed into a folder this run made: leave no trace
                try:                # (samples kept: the marker stays, the folder is a sweep to resume)
                    folder.rmdir()
                    (outdir / MARKER).unlink()
                    outdir.rmdir()
                except OSError:
                    pass
            raise
    elif not todo_ids:
        progress(f"{len(unique)} samples, all already done")
    computed = {t["id"] for t in todo}           # the others were verified just before
    missing = [i for i in todo_ids if i not in computed or _done_row(folder, i) is None]
    if missing:
        progress(f"interrupted: {len(missing)} samples still to do; run again to resume")
        return None
    return assemble(outdir, spec, list(unique))


def _compute(todo, workers, scheduler, progress, already, total):
    local = None
    if scheduler is not None:
        client = cluster.connect(scheduler)
        where = f"Dask scheduler {client.scheduler.address}"
    else:
        local, client = cluster.start_local(workers)
        where = f"embedded Dask LocalCluster of {workers} workers at {local.scheduler_address} (TLS)"
    futures = []
    try:
        progress(f"{total} samples, {already} already done; {len(todo)} to compute on the {where}")
        futures = client.map(run_sample, todo, key=[f"sample-{t['id']}" for t in todo], retries=3, pure=False)
        names = {f.key: f"sample {f.key[7:]}" for f in futures}
        folder = Path(todo[0]["folder"])
        cluster.wait_all(client, futures, progress, lambda f: names[f.key],
                         lambda: sum(store.paths(folder, t["id"])[1].exists() for t in todo))
    finally:
        cluster.close(client, local, futures)


def assemble(outdir, spec, ids):
    """samples.parquet, signals.h5 and manifest.json from the sample files (idempotent)."""
    import h5py
    import pandas as pd
    folder = Path(outdir) / "samples"
    ids = sorted(ids)
    rows, sums = [], []
    for i in ids:
        try:
            found = store.read(folder, i)
        except store.Corrupt as err:
            raise SweepError(f"{err}; run the sweep again to recompute the sample") from None
        if found is None:
            raise SweepError(f"{folder / (i + '.json')}: missing; run the sweep again to compute the sample")
        rows.append(found[0])
        sums.append(found[1])
    store.remove_leftovers(folder, ids)
    table = pd.DataFrame(rows)

    def write_h5(path):
        with h5py.File(path, "w") as h5:
            for i, rate, npz_sha in zip(ids, table["sample_rate_Hz"], sums):
                try:
                    data = store.load_signals(folder, i, npz_sha)
                except store.Corrupt as err:
                    raise SweepError(f"{err}; run the sweep again to recompute the sample") from None
                g = h5.create_group(f"samples/{i}")
                g.attrs["sample_rate_Hz"] = rate
                for name, values in data.items():
                    g.create_dataset(name, data=values, chunks=True, compression="gzip", compression_opts=4)
    atomic.write(Path(outdir) / "signals.h5", write_h5)
    atomic.write(Path(outdir) / "samples.parquet", lambda p: table.to_parquet(p, index=False))
    try:
        version = metadata.version("gearfault")
    except metadata.PackageNotFoundError:
        version = "unknown"
    manifest = {"toolkit_version": version, "code_hash": generated.SOURCE_HASH, "samples": len(ids), "spec": spec}
    atomic.write(Path(outdir) / "manifest.json",
                       lambda p: p.write_text(json.dumps(manifest, indent=1, default=str) + "\n"))
    return Path(outdir)


def summary(outdir):
    """Indicators against crack length, one line per pitting level (Tables 9-10 as continuous
    curves), written to DIR/summary.svg; returns its path. SweepError (one line, naming
    --summary) for a folder without a finished dataset."""
    import pandas as pd
    from gearfault.sweep import summary_figure
    if not isinstance(outdir, (str, Path)) or not str(outdir).strip():
        raise SweepError(f"--summary = {show(outdir)}: must be a sweep's dataset folder")
    outdir = Path(outdir)
    shown = cut(str(outdir), 80)
    table_path = outdir / "samples.parquet"
    try:
        exists, has_table, unfinished = outdir.is_dir(), table_path.is_file(), (outdir / "samples").is_dir()
    except OSError as err:           # e.g. a name too long
        raise SweepError(f"--summary {shown}: not a usable path ({err.strerror})") from None
    if not exists:
        raise SweepError(f"--summary {shown}: no such folder; give the --out folder of a finished sweep")
    if not has_table:
        raise SweepError(f"--summary {shown}: no sweep dataset there (no samples.parquet); "
                         + ("the sweep is unfinished: run it again to resume" if unfinished
                            else "give the --out folder of a finished sweep"))
    try:
        table = pd.read_parquet(table_path)
    except Exception as err:       # pyarrow's errors are of many kinds; all mean "not a readable table"
        raise SweepError(f"--summary {shown}: samples.parquet cannot be read ({cluster._reason(err)})") from None
    needed = {"label.crack_mm", "label.pitting"} | {col for col, _ in summary_figure.METRICS}
    lacking = sorted(needed - set(table.columns))
    if lacking:
        raise SweepError(f"--summary {shown}: samples.parquet is not a gearfault sweep dataset (no column {lacking[0]})")
    try:
        return summary_figure.write(table, outdir / "summary.svg")
    except OSError as err:
        raise SweepError(f"--summary {shown}: cannot write summary.svg ({err.strerror})") from None
