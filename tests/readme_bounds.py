"""The numbers the README states about costs, read from it by the benchmarks (tests/test_bench_*.py),
so that a figure there cannot go stale: a pattern is matched against the README's text with its
whitespace collapsed to single spaces (a sentence may wrap anywhere)."""
import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def readme_text():
    """The README's text, each run of whitespace (line breaks included) one space."""
    return " ".join(README.read_text().split())


def stated(pattern, where):
    """The numbers (floats) of ``pattern``'s groups where it first matches the README; fails
    naming ``where`` (what the README should state, and in which section) when it does not."""
    found = re.search(pattern, readme_text())
    assert found, f"the README states {where}"
    return tuple(float(g) for g in found.groups())
