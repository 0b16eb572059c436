"""Benchmark (``invoke bench``): the README's test command (Quick start) run as CI runs it, in a
child process from an empty compile cache (every unit the tests need is compiled on the way),
its wall and CPU time (user + system of pytest, its xdist workers and the compilers). The wall
bound is the README's, read from it; the goal is issue 23's 10 minutes on 2 cores."""
import os
import re
import resource
import shlex
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.bench

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"


def test_suite_wall_time_is_the_readmes(tmp_path):
    text = README.read_text()
    command = re.search(r"\.venv/bin/python -m pytest ([^\n`]*)\n", text)
    stated = re.search(r"the suite passes in under ([\d.]+) minutes of wall time".replace(" ", r"\s+"), text)
    assert command and stated, "the README states its test command and the suite's wall time (Quick start)"
    bound_s = 60.0 * float(stated.group(1))
    env = {**os.environ, "GEARFAULT_CACHE": str(tmp_path / "cache")}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", *shlex.split(command.group(1)), "-p", "no:cacheprovider"],
                          cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    tail = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else done.stderr[-400:]
    print(f"\nthe README's test command from an empty compile cache on {os.cpu_count()} cores: {wall:.0f} s wall, "
          f"{cpu:.0f} s CPU (README: under {bound_s:.0f} s wall): {tail}")
    assert done.returncode == 0, tail
    assert wall < bound_s
