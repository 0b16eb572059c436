"""Benchmark (``invoke bench``): the README's main command, the thesis report, built clean
(``gearfault report --no-cache``: nothing of an earlier build reused) in a child process, CPU
time (user + system of it and of the compilers it runs): first from an empty cache (the
compiled units and the formula SVGs made on the way), then again with them cached (without
``--no-cache``: the report cache is empty, so it renders everything too, and stores the build),
then unchanged (a copy of that build). The bounds are the README's (Layout), read from it, so the
figures there cannot go stale; issue 23's goal, 30 s from an empty cache, is printed beside them."""
import os
import sys

import pytest

from cpu_timing import children_cpu
from readme_bounds import stated

pytestmark = pytest.mark.bench

GOAL_S = 30.0


def test_clean_report_cpu_is_the_readmes(tmp_path):
    pattern = (r"A clean build of the thesis report .*? costs under ([\d.]+) s CPU with the compiled units and the "
               r"formulas cached, and under ([\d.]+) s from an empty cache").replace(" ", r"\s+")
    cached_bound, empty_bound = stated(pattern, "the clean report's cost (Layout)")
    rebuild_bound, = stated(r"an unchanged rebuild is a copy,\s+under ([\d.]+) s CPU for the whole command",
                            "the cost of an unchanged rebuild (Layout)")
    env = {**os.environ, "GEARFAULT_CACHE": str(tmp_path / "cache")}
    command = [sys.executable, "-m", "gearfault", "report"]
    empty = children_cpu(command + ["--no-cache", "--out", str(tmp_path / "first")], env)
    cached = children_cpu(command + ["--out", str(tmp_path / "second")], env)
    unchanged = children_cpu(command + ["--out", str(tmp_path / "third")], env)
    assert (tmp_path / "second" / "report.pdf").stat().st_size > 0
    assert (tmp_path / "third" / "report.pdf").read_bytes() == (tmp_path / "second" / "report.pdf").read_bytes()
    print(f"\nclean thesis report (CPU, with compilers): {empty:.1f} s from an empty cache, {cached:.1f} s with the "
          f"compiled units and formulas cached (README: under {empty_bound:g} and {cached_bound:g} s; goal {GOAL_S:g} s); "
          f"unchanged rebuild {unchanged:.2f} s (README: under {rebuild_bound:g} s)")
    assert empty_bound <= GOAL_S
    assert cached < cached_bound and empty < empty_bound and unchanged < rebuild_bound
