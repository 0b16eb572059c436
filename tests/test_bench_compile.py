"""Benchmark (``invoke bench``; not part of the normal test run): the first-use compile of the
generated C, unit by unit (the loader's compiler call, with the unit's flags, in a child
process: its getrusage CPU), against the figures the manifest carries for the progress message
and the README's Quick start quotes; the units a thesis report needs against the goal of 10 s;
and the first use of `gearfault tvms` and `gearfault simulate` on an empty cache."""
import os
import re
import sys
from pathlib import Path

import pytest

from cpu_timing import children_cpu
from gearfault import generated

pytestmark = pytest.mark.bench

#: The units the thesis report compiles on first use (healthy TVMS, the crack and pitting
#: ladder's faulty mesh and its 3-entry instance, the stepper).
REPORT_UNITS = ("healthy", "faulty", "faulty_tooth_compliance_3", "zoh")
README = Path(__file__).resolve().parent.parent / "README.md"


def test_first_use_compile_cpu_per_unit(tmp_path):
    compiler = os.environ.get("CC", "gcc")
    cpu = {u: children_cpu(generated.compile_command(compiler, u, tmp_path / generated.library(u)))
           for u in generated.UNITS}
    print("\nFirst-use compile CPU per unit (s; measured, and as carried by the manifest):")
    for unit, seconds in cpu.items():
        u = generated.UNITS[unit]
        print(f"  {unit:36s} {' '.join(u['flags']):4s} {seconds:6.2f}   ({u['compile_cpu_s']})")
    report = sum(cpu[u] for u in REPORT_UNITS)
    print(f"  thesis report's units {REPORT_UNITS}: {report:.1f} s; all units {sum(cpu.values()):.1f} s")
    for unit, seconds in cpu.items():        # the carried figures (quiet machine) within a factor 3 of a measurement
        carried = generated.UNITS[unit]["compile_cpu_s"]
        assert carried is not None and carried / 3 - 0.2 <= seconds <= 3 * carried + 0.2, (unit, seconds, carried)
    assert report <= 10.0        # issue 23's goal (3.7-4.0 s measured on the quiet 2-core machine)


def test_readme_quotes_the_carried_compile_figures():
    """The Quick start's first-use sentence gives the manifest's figures (rounded as printed), and
    the progress message it quotes is the one the loader prints (generated._announce)."""
    text = " ".join(README.read_text().split())
    carried = {u: generated.UNITS[u]["compile_cpu_s"] for u in generated.UNITS}
    report = sum(carried[u] for u in REPORT_UNITS)
    pit64 = carried["faulty_tooth_compliance_full"]
    quoted = re.search(r"first use compiles only the units a study needs: ([\d.]+) s CPU for the healthy TVMS.*?"
                       r"([\d.]+) s for a thesis report.*?the 64-entry pit model ([\d.]+) s", text)
    assert quoted, "README: the first-use sentence of the Quick start"
    assert [float(g) for g in quoted.groups()] == [round(carried["healthy"], 1), round(report, 1), round(pit64, 1)]
    title = generated.UNITS["faulty_tooth_compliance_full"]["title"]
    assert f"(`gearfault: compiling {title} (one time, ~{pit64:.0f} s CPU)`)" in text


@pytest.mark.parametrize("command", [["tvms"], ["simulate"]])
def test_first_use_of_the_command_line(command, tmp_path, monkeypatch):
    monkeypatch.setenv("GEARFAULT_CACHE", str(tmp_path / "cache"))
    first = children_cpu([sys.executable, "-m", "gearfault", *command])
    again = children_cpu([sys.executable, "-m", "gearfault", *command])
    print(f"\n`gearfault {' '.join(command)}` on an empty cache: {first:.2f} s CPU (compiles included); "
          f"then {again:.2f} s")
    assert first - again <= 6.0              # the healthy unit (and the stepper) only
