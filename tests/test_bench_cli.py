"""Benchmark (``invoke bench``): the command line's cold start, in CPU time of a child process
(user + system, the least of five runs after one that fills the compiled-library and bytecode
caches, as an installed package has them): `gearfault --version` and `gearfault tvms` at the
study's default angles, beside a bare `import numpy` (the floor of any command that computes).
The bounds are the README's ("Command line"), read from it, so the figure there cannot go stale."""
import os
import sys

import pytest

from cpu_timing import children_cpu
from readme_bounds import stated

pytestmark = pytest.mark.bench


def test_cold_start_cpu_is_the_readmes(tmp_path):
    tvms_bound, over_numpy_bound, version_bound = stated(
        r"`gearfault tvms` at the study's default angles costs under ([\d.]+) s CPU, at\s+"
        r"most ([\d.]+) s more than a bare .*?`gearfault --version` under ([\d.]+) s", "the cold start (Command line)")
    # bytecode written once, to a folder of its own (PYTHONDONTWRITEBYTECODE would recompile every module each run)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"} | {"PYTHONPYCACHEPREFIX": str(tmp_path)}

    def least_child_cpu(args, repeat=5):
        children_cpu(args, env)
        return min(children_cpu(args, env) for _ in range(repeat))

    command = [sys.executable, "-m", "gearfault"]
    t_tvms = least_child_cpu(command + ["tvms"])
    t_version = least_child_cpu(command + ["--version"])
    t_numpy = least_child_cpu([sys.executable, "-c", "import numpy"])
    t_python = least_child_cpu([sys.executable, "-c", "pass"])
    print(f"\ncold start (CPU, least of 5): gearfault tvms {t_tvms:.3f} s, gearfault --version {t_version:.3f} s; "
          f"python -c 'import numpy' {t_numpy:.3f} s, python -c pass {t_python:.3f} s")
    assert t_tvms < tvms_bound and t_tvms - t_numpy < over_numpy_bound and t_version < version_bound
