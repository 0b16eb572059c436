"""What a command loads: the command line imports numpy, the engine and the API where a command
uses them, so `gearfault --version` loads no numpy and `gearfault tvms` none of scipy, pandas,
the dynamics, the documents or the build-time tools (their CPU: tests/test_bench_cli.py)."""
import json
import os
import subprocess
import sys

import pytest

import gearfault

#: what `gearfault tvms` must not import (it evaluates the generated C through numpy and ctypes)
NOT_FOR_TVMS = ("scipy", "pandas", "matplotlib", "jinja2", "weasyprint", "skfem", "sympy", "casadi", "xarray",
                "gearfault.engine.dynamics", "gearfault.engine.signals", "gearfault.analysis", "gearfault.document")


def imported_by(*args):
    """The modules loaded by `gearfault ARGS` in a fresh interpreter, and its exit status."""
    code = ("import atexit, json, sys; atexit.register(lambda: sys.stderr.write('\\nMODULES ' + json.dumps(sorted(sys.modules))))"
            f"; from gearfault.cli import main; sys.exit(main({list(args)!r}))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return set(json.loads(done.stderr.rsplit("MODULES ", 1)[1])), done.returncode


def loaded(modules, names):
    return sorted(m for m in modules if any(m == n or m.startswith(n + ".") for n in names))


def test_version_loads_no_numpy_and_tvms_no_scipy():
    modules, status = imported_by("--version")
    assert status == 0 and loaded(modules, ("numpy", "gearfault.api", "gearfault.engine.study")) == []
    modules, status = imported_by("tvms", "--at-deg", "5.24")
    assert status == 0 and "gearfault.engine.tvms" in modules
    assert loaded(modules, NOT_FOR_TVMS) == []


def test_the_public_names_are_the_modules_objects():
    """gearfault.NAME, loaded on first use, is the object of the module that defines it."""
    from gearfault import api
    from gearfault.engine import keys, study
    assert gearfault.tvms is api.tvms and gearfault.simulate is api.simulate and gearfault.build_report is api.build_report
    assert gearfault.Study is study.Study and gearfault.StudyError is keys.StudyError and gearfault.keys is keys.key_table
    assert set(gearfault.__all__) <= set(dir(gearfault))
    assert gearfault.__version__.count(".") >= 1
    with pytest.raises(AttributeError, match="no_such_name"):
        gearfault.no_such_name  # noqa: B018


def test_tvms_starts_one_blas_thread_and_leaves_the_environment():
    """`gearfault tvms` does no BLAS work: numpy is loaded with one OpenBLAS thread, and the
    environment variable that asked for it is removed again."""
    code = ("import os, sys; from gearfault.cli import main; status = main(['tvms', '--at-deg', '5.24']); "
            "from threadpoolctl import threadpool_info; "
            "print(status, os.environ.get('OPENBLAS_NUM_THREADS'), "
            "sorted({i['num_threads'] for i in threadpool_info() if i['internal_api'] == 'openblas'}))")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.stdout.strip().splitlines()[-1] == "0 None [1]", done.stdout + done.stderr
