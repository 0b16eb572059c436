"""The Dask side of a sweep: the embedded LocalCluster, a user's scheduler, and the wait for the
samples that stops when no worker is alive.

The embedded LocalCluster listens on 127.0.0.1 with Dask's own TLS (``Security.temporary()``:
a key and self-signed certificate made for this run, held in memory and handed to its worker
processes): every connection to its scheduler, workers and nannies must present that
certificate, so another user of the machine can neither connect nor run code through it. It
needs the ``cryptography`` package.

A user's scheduler (``--scheduler ADDRESS``) is reached with the security of the Dask
configuration, as any Dask client does; see ``gearfault.sweep.runner`` for how to give it.
"""
import logging
import time
from contextlib import contextmanager

from gearfault.sweep.spec import SweepError, cut, show

#: Longest wait (s) for the connection to a --scheduler, so that the command ends within 10 s;
#: the Dask config's distributed.comm.timeouts.connect applies when it is shorter.
CONNECT_TIMEOUT_S = 8.0
#: A sweep with no live worker for this long (s) stops, keeping the samples already done.
NO_WORKER_TIMEOUT_S = 60.0
#: How often (s) the scheduler is asked how many workers it has.
POLL_S = 1.0
MAX_WORKERS = 512


def connect_timeout():
    """CONNECT_TIMEOUT_S, or the Dask config's connect timeout when that is shorter."""
    import dask
    from dask.utils import parse_timedelta
    try:
        configured = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"), default="s")
    except (TypeError, ValueError, KeyError):
        configured = None
    return min(CONNECT_TIMEOUT_S, configured) if configured else CONNECT_TIMEOUT_S


def _reason(err):
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= 160 else text[:157] + "..."


@contextmanager
def _quiet(*names):
    """Dask's own log lines (retries, handshakes, reconnections: tracebacks) off while a
    one-line answer is being made. distributed.client has a level and handler of its own."""
    loggers = [logging.getLogger(name) for name in names or ("distributed", "distributed.client")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


def _check_address(address, shown):
    """The Security of the Dask config for ``address`` (None when a security loader is
    configured), after checking the address and that the config can reach it: Dask's own
    checks, made before a Client exists, so that a mistake is one line and no half-made Client
    is left to hang at exit."""
    import dask
    from distributed.comm.addressing import get_address_host_port, parse_address
    from distributed.comm.registry import get_backend
    from distributed.security import Security
    try:
        scheme, _ = parse_address(address, strict=True)
        get_backend(scheme)
        get_address_host_port(address, strict=True)
    except (ValueError, TypeError) as err:
        raise SweepError(f"--scheduler {shown}: not a scheduler address ({_reason(err)}); "
                         "give PROTOCOL://HOST:PORT, e.g. tls://host:8786") from None
    if scheme not in ("tcp", "tls", "ws", "wss"):
        raise SweepError(f"--scheduler {shown}: the sweep reaches a scheduler over tls:// or tcp:// (or wss://, ws://), "
                         f"not {scheme}://")
    if dask.config.get("distributed.client.security-loader", None):
        return None
    try:
        security = Security()
        context = security.get_connection_args("client").get("ssl_context")
    except (OSError, ValueError, TypeError) as err:
        raise SweepError(f"--scheduler {shown}: the TLS settings of the Dask config (distributed.comm.tls.*) "
                         f"cannot be used ({_reason(err)})") from None
    if scheme in ("tls", "wss") and context is None:
        raise SweepError(f"--scheduler {shown}: a tls:// scheduler needs the cluster's TLS credentials in the Dask "
                         "config (DASK_DISTRIBUTED__COMM__TLS__CA_FILE, ..._CLIENT__CERT, ..._CLIENT__KEY)")
    if scheme in ("tcp", "ws") and security.require_encryption:
        raise SweepError(f"--scheduler {shown}: the Dask config requires encryption "
                         "(distributed.comm.require-encryption); give the tls:// address")
    return security


def _reach(address, shown, timeout, security):
    """One connection to the scheduler (Dask's comm, its handshake) and closed again, before a
    Client is made: a Client whose first connection failed is left half made and hangs the
    interpreter's exit, so every way of not reaching the scheduler is found here."""
    import asyncio
    from distributed.comm import connect as comm_connect

    async def attempt():
        comm = await comm_connect(address, timeout=timeout, **security.get_connection_args("client"))
        await comm.close()
    try:
        with _quiet():
            asyncio.run(attempt())
    except (OSError, TimeoutError, asyncio.TimeoutError) as err:
        raise SweepError(f"--scheduler {shown}: no Dask scheduler answered within {timeout:g} s "
                         f"({_reason(err)})") from None
    except Exception as err:       # anything else Dask's connect raises (bad host name, TLS refusal, ...)
        raise SweepError(f"--scheduler {shown}: cannot connect ({_reason(err)})") from None


def connect(address):
    """A Client of the scheduler at ``address`` (its security from the Dask config), within
    connect_timeout() seconds, or SweepError in one line."""
    from dask.distributed import Client
    if not isinstance(address, str) or not address.strip():
        raise SweepError(f"--scheduler = {show(address)}: must be a scheduler address such as tls://host:8786")
    shown = cut(address)
    security = _check_address(address, shown)
    timeout = connect_timeout()
    if security is not None:
        _reach(address, shown, timeout, security)
    try:
        with _quiet():
            return Client(address, timeout=timeout, set_as_default=False, security=security)
    except (OSError, TimeoutError) as err:
        raise SweepError(f"--scheduler {shown}: no Dask scheduler answered within {timeout:g} s "
                         f"({_reason(err)})") from None
    except (ValueError, TypeError, RuntimeError) as err:
        raise SweepError(f"--scheduler {shown}: cannot connect ({_reason(err)})") from None


def start_local(workers):
    """(cluster, client) of an embedded LocalCluster with ``workers`` processes, on 127.0.0.1,
    secured by TLS with temporary credentials."""
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS:
        raise SweepError(f"--workers = {show(workers)}: must be an integer in [1, {MAX_WORKERS}]")
    import dask
    from dask.distributed import Client, LocalCluster
    from distributed.security import Security
    try:
        security = Security.temporary()
    except ImportError:
        raise SweepError("--workers: the embedded Dask cluster is secured with TLS, which needs the cryptography "
                         "package: pip install cryptography (or give --scheduler)") from None
    try:
        # Dask starts an HTTP server (plain HTTP, no authentication) beside the scheduler and each
        # worker even without a dashboard; with no routes it answers nothing but 404 (and the
        # scheduler's on a free port, not on a taken 8787 with a warning).
        with dask.config.set({"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                   worker_dashboard_address=None, host="127.0.0.1", protocol="tls://",
                                   security=security,
                                   scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
    except (OSError, RuntimeError) as err:
        raise SweepError(f"--workers = {workers}: the embedded Dask LocalCluster did not start ({_reason(err)}; "
                         "a script that runs a sweep needs `if __name__ == \"__main__\":`)") from None
    try:
        client = Client(cluster, set_as_default=False)
    except BaseException:
        cluster.close()
        raise
    return cluster, client


def live_workers(client):
    """How many workers the scheduler has (0 when it cannot be asked)."""
    if client.status != "running":
        return 0
    try:
        return len(client.nthreads(callback_timeout=max(POLL_S, 5.0)))
    except Exception:       # the scheduler is gone or not answering: no worker we can use
        return 0


def wait_all(client, futures, progress, describe, written):
    """Wait for every future, reporting progress; SweepError (one line) when a sample fails,
    or when no worker has been alive for NO_WORKER_TIMEOUT_S. ``describe(future)`` names
    its sample, ``written()`` counts the samples of this run found written."""
    from dask.distributed import as_completed
    pending = as_completed(futures, loop=client.loop)
    with _quiet("distributed.client"):     # its reconnection tracebacks; what they mean is said in one line here
        _wait_loop(client, pending, progress, describe, len(futures), written)


def _wait_loop(client, pending, progress, describe, total, written):
    done = 0
    step = max(1, total // 20)
    last_live = last_poll = time.monotonic()
    while not pending.is_empty():
        batch = pending.next_batch(block=False) if pending.has_ready() else []
        for future in batch:
            # "lost": it finished, then the worker holding its result died; the sample's files
            # are written before the task returns, so it is done all the same
            if future.status not in ("finished", "lost"):
                _failed(future, describe, f"{written()} of {total} samples of this run done (kept); run again to resume")
            future.release()       # the row is in the sample files: nothing to keep on the workers
            done += 1
            if done == total or done % step == 0:
                progress(f"{done}/{total} samples")
        now = time.monotonic()
        if batch:
            last_live = now
            continue
        if now - last_poll >= POLL_S:
            last_poll = now
            if live_workers(client):
                last_live = now
            elif now - last_live >= NO_WORKER_TIMEOUT_S:
                raise SweepError(f"no live Dask worker for {NO_WORKER_TIMEOUT_S:g} s: sweep stopped with {written()} of "
                                 f"{total} samples of this run done (kept); start workers (or check --scheduler) "
                                 "and run it again to resume")
        time.sleep(0.05)


def _failed(future, describe, kept):
    from distributed.scheduler import KilledWorker
    if future.status != "error":           # cancelled: the scheduler closed, or the connection to it was lost
        raise SweepError(f"{describe(future)}: {future.status} (the Dask scheduler closed or the connection to it "
                         f"was lost); {kept}")
    err = future.exception()
    if isinstance(err, KilledWorker):
        raise SweepError(f"{describe(future)}: its worker died each time it ran it (out of memory? see the Dask "
                         f"worker logs); {kept}")
    if isinstance(err, OSError):
        raise SweepError(f"{describe(future)}: cannot write it ({err.strerror or _reason(err)}"
                         f"{': ' + str(err.filename) if err.filename else ''}); {kept}")
    raise err


def mapper(workers=1, scheduler=None):
    """``map(fn, tasks, progress)`` -> [fn(task)] in task order, computed on Dask: the scheduler at
    ``scheduler`` (``connect``), else an embedded LocalCluster of ``workers`` processes
    (``start_local``), opened for the call and closed after it; a task's error is raised as it
    is (analysis.diagnosis_library.build's mapper)."""
    def run(fn, tasks, progress=None):
        from dask.distributed import as_completed
        local = None
        if scheduler is not None:
            client = connect(scheduler)
        else:
            local, client = start_local(workers)
        futures = []
        try:
            futures = client.map(fn, tasks, pure=False, retries=3)
            where = {f.key: i for i, f in enumerate(futures)}
            out, step = [None] * len(tasks), max(1, len(tasks) // 20)
            for done, future in enumerate(as_completed(futures, loop=client.loop), 1):
                out[where[future.key]] = future.result()
                future.release()
                if progress and (done % step == 0 or done == len(tasks)):
                    progress(f"diagnosis library: record {done}/{len(tasks)} (Dask)")
            return out
        finally:
            close(client, local, futures)
    return run


def close(client, local, futures):
    """Cancel what is still running of ``futures``, close the client and the embedded cluster
    ``local`` (None for a user's scheduler), quietly."""
    with _quiet():
        if futures:
            try:
                client.cancel(futures)
            except Exception:       # the scheduler may be gone already
                pass
        client.close()
        if local is not None:
            local.close()
