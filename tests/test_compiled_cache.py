"""The compiled-library cache of gearfault.generated (issue 12, item 4; issue 23, item 1): the C
is in units, each its own library built when one of its functions is first evaluated (a
faulty-tooth instance when a point first needs it); a library is loaded only once its bytes
match the sha256 record written beside it, anything else (truncated, overwritten, foreign, no
record) is rebuilt; one build of a unit per cache folder at a time; a failed build is not
remembered, says why in one line and leaves the unit to CasADi's VM, which gives the compiled
numbers (issue 25, item 2); the cache root follows $GEARFAULT_CACHE, then $XDG_CACHE_HOME, then
~/.cache.

Every scenario runs in a fresh interpreter (the loader keeps its backend per process), with its
own cache folder, and evaluates the healthy mesh stiffness (the "healthy" unit). That unit is
built once per module with the real gcc and copied into each test's cache; the scenarios that
need a rebuild mostly use a stand-in compiler that logs its call and copies a library to the -o
target (the loader's side of a build is the same). Two scenarios (truncation, two processes at
once) rebuild with the real gcc. A build is one compiler call per unit. No subprocess has a
timeout: on a loaded machine a compile takes what it takes.
"""
import ctypes.util
import hashlib
import json
import os
import re
import shutil
import stat
import struct
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from gearfault import generated

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None or os.name != "posix", reason="needs gcc on POSIX")

THETA = [0.0339, 0.0915]
FOLDER = generated.SOURCE_HASH[:16]
UNIT = "healthy"                                  # the unit of mesh_stiffness
LIB, RECORD, LOCK = generated.library(UNIT), generated.checksum(UNIT), generated.lock(UNIT)

SCENARIO = textwrap.dedent("""
    import json, sys, warnings
    theta, p = json.loads(sys.argv[1])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        from gearfault import generated
        values = generated.evaluate("mesh_stiffness", theta, p)
        backend = "_Compiled" if generated.backend().units["healthy"] is not None else "_VirtualMachine"
    print(json.dumps({"backend": backend, "values": values.tolist(),
                      "cache_dir": str(generated.cache_dir()), "warnings": [str(w.message) for w in caught]}))
""")

# Loads a library with no verification at all: what the loader did before checksums.
UNVERIFIED = textwrap.dedent("""
    import json, sys
    import numpy as np
    from gearfault import generated
    theta, p = json.loads(sys.argv[1])
    out = generated._Library(sys.argv[2], "healthy")("mesh_stiffness", np.array(theta), np.array(p), 0)[1]
    print(json.dumps(out.tolist()))
""")


def script(path, body):
    path.write_text("#!/bin/sh\n" + textwrap.dedent(body))
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(path)


#: what the failing stand-in compiler prints: notes longer than a warning line, then the error
NOTES = "".join(f"cc: note: in expansion of macro 'casadi_f{k}' from the generated source\n" for k in range(8))


def compilers(folder, good_lib=None):
    """CC stand-ins, each appending one line per call (its arguments) to folder/cc.log: gcc (logs,
    execs gcc), copy (logs, copies good_lib to the -o target; good_lib a folder: the file of the
    target's name there), fail (logs, prints NOTES and an error line, exits 1). ``calls`` counts
    the calls, ``builds`` the calls of gcc and copy (one per library built), ``sources`` the C
    sources in order."""
    log = folder / "cc.log"
    lines = lambda: log.read_text().splitlines() if log.exists() else []
    cc = SimpleNamespace(log=log, calls=lambda: len(lines()), builds=lambda: sum(line.split()[1] != "fail" for line in lines()),
                         sources=lambda: [Path(a).name for line in lines() for a in line.split() if a.endswith(".c")])
    cc.gcc = script(folder / "cc-gcc", f'echo "$$ gcc $*" >> "{log}"\nexec gcc "$@"\n')
    (folder / "notes.txt").write_text(NOTES + "cc: fatal error: simulated failure\n")
    cc.fail = script(folder / "cc-fail", f'echo "$$ fail $*" >> "{log}"\ncat "{folder / "notes.txt"}" >&2\nexit 1\n')
    if good_lib is not None:
        pick = f'"{good_lib}/$(basename "$out")"' if Path(good_lib).is_dir() else f'"{good_lib}"'
        cc.copy = script(folder / "cc-copy", f'''\
            echo "$$ copy $*" >> "{log}"
            out=; prev=
            for a in "$@"; do [ "$prev" = "-o" ] && out="$a"; prev="$a"; done
            cp {pick} "$out"
            ''')
    return cc


def launch(env=None, cwd=None, p=None):
    args = [sys.executable, "-c", SCENARIO, json.dumps([THETA, list(p)])]
    return subprocess.Popen(args, env=dict(os.environ, **(env or {})), cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def finish(proc):
    out, err = proc.communicate()
    assert proc.returncode == 0, err
    assert "Traceback" not in err, err
    return json.loads(out.splitlines()[-1])


def run(p, env=None, cwd=None):
    return finish(launch(env, cwd, p))


def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def assert_verified(folder):
    """folder holds a library matching its checksum record, and no leftovers of a build."""
    record = json.loads((folder / RECORD).read_text())
    assert record["sha256"] == sha256(folder / LIB) and record["size"] == (folder / LIB).stat().st_size
    assert record["source_hash"] == generated.SOURCE_HASH
    assert {f.name for f in folder.iterdir()} - {LOCK} == {LIB, RECORD}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """One real build of the healthy unit (through the loader, with a gcc that logs its calls)
    shared by the module, and the reference values from it in a clean cache: only that unit is
    compiled, with its own flags."""
    from gearfault.engine import study
    p = study.load("thesis").mesh_parameters()
    base = tmp_path_factory.mktemp("built")
    cc = compilers(base)
    env = {"GEARFAULT_CACHE": str(base / "cache"), "CC": cc.gcc, "XDG_CACHE_HOME": ""}
    out = run(p, env)
    folder = base / "cache" / FOLDER
    assert out["backend"] == "_Compiled" and out["warnings"] == [] and cc.builds() == 1
    assert out["cache_dir"] == str(folder)
    assert_verified(folder)
    calls = [line.split()[2:] for line in cc.log.read_text().splitlines()]
    assert cc.sources() == [generated.UNITS[UNIT]["source"]] and len(calls) == 1
    assert generated.FLAGS[generated.UNITS[UNIT]["source"]] == [a for a in calls[0] if a.startswith("-O")]
    return SimpleNamespace(lib=folder / LIB, record=folder / RECORD, values=np.array(out["values"]), p=p)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """This test's cache root (GEARFAULT_CACHE) and the folder the loader uses inside it."""
    root = tmp_path / "cache"
    monkeypatch.setenv("GEARFAULT_CACHE", str(root))
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    return root / FOLDER


def seed(folder, built):
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy2(built.lib, folder / LIB)
    shutil.copy2(built.record, folder / RECORD)


def assert_correct(out, built):
    assert out["backend"] == "_Compiled", out["warnings"]
    np.testing.assert_allclose(out["values"], built.values, rtol=1e-14, atol=0)


def assert_rebuilt_once(cache, built, tmp_path):
    """The next run, with a working compiler, builds the library exactly once (one warning), gives
    the right values and leaves a verified checksum record."""
    cc = compilers(tmp_path, built.lib)
    out = run(built.p, {"CC": cc.copy})
    assert_correct(out, built)
    assert cc.builds() == 1 and len(out["warnings"]) == 1
    assert_verified(cache)


def test_verified_library_is_loaded_without_compiling(built, cache, tmp_path):
    seed(cache, built)
    cc = compilers(tmp_path)
    out = run(built.p, {"CC": cc.fail})
    assert_correct(out, built)
    assert out["warnings"] == [] and cc.calls() == 0


def test_truncated_library_is_rebuilt(built, cache, tmp_path):
    """A truncated library (once: a bus error on every run) is rejected and rebuilt with gcc."""
    seed(cache, built)
    lib = cache / LIB
    with open(lib, "r+b") as f:
        f.truncate(lib.stat().st_size * 6 // 10)
    cc = compilers(tmp_path)
    out = run(built.p, {"CC": cc.gcc})
    assert_correct(out, built)
    assert cc.builds() == 1
    assert len(out["warnings"]) == 1 and "rejected" in out["warnings"][0]
    assert_verified(cache)
    assert (cache / LIB).read_bytes() == built.lib.read_bytes()


def overwrite_constants(path):
    """Scale the long double literals of the generated C found in the library by 1.001 (same size)."""
    data = bytearray(path.read_bytes())
    source = (generated.HERE / generated.UNITS[UNIT]["source"]).read_text()
    changed = 0
    for literal in sorted(set(re.findall(r"\d\.\d{15,}e[-+]\d+", source))):
        raw = struct.pack("<d", float(literal))
        if data.count(raw) == 1:
            at = data.index(raw)
            data[at:at + 8] = struct.pack("<d", float(literal) * 1.001)
            changed += 1
    assert changed > 10
    path.write_bytes(bytes(data))


def test_overwritten_constants_are_rebuilt(built, cache, tmp_path):
    """Same size, a few constants changed: loaded unverified it gives wrong stiffness silently;
    the loader rejects it on its checksum and rebuilds."""
    seed(cache, built)
    overwrite_constants(cache / LIB)
    assert (cache / LIB).stat().st_size == built.lib.stat().st_size
    wrong = subprocess.run([sys.executable, "-c", UNVERIFIED, json.dumps([THETA, list(built.p)]), str(cache / LIB)],
                           capture_output=True, text=True, check=True)
    assert not np.allclose(json.loads(wrong.stdout), built.values, rtol=1e-6)     # the corruption is silent
    assert_rebuilt_once(cache, built, tmp_path)
    assert (cache / LIB).read_bytes() == built.lib.read_bytes()


def libm():
    name = ctypes.util.find_library("m")
    for folder in ("/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu", "/lib64", "/usr/lib64", "/lib", "/usr/lib"):
        if name and (Path(folder) / name).is_file():
            return Path(folder) / name
    pytest.skip("libm not found")


@pytest.mark.parametrize("damage", ["libm copy", "random bytes", "no checksum record", "garbled checksum record",
                                    "record of another build"])
def test_foreign_or_unrecorded_library_is_rebuilt(built, cache, tmp_path, damage):
    seed(cache, built)
    if damage == "libm copy":                     # a loadable library without the generated functions
        shutil.copyfile(libm(), cache / LIB)
    elif damage == "random bytes":
        (cache / LIB).write_bytes(np.random.default_rng(0).bytes(built.lib.stat().st_size))
    elif damage == "no checksum record":
        (cache / RECORD).unlink()
    elif damage == "garbled checksum record":
        (cache / RECORD).write_text('{"sha256": ')
    else:
        record = json.loads(built.record.read_text())
        (cache / RECORD).write_text(json.dumps(dict(record, source_hash="0" * 64)))
    assert_rebuilt_once(cache, built, tmp_path)


@pytest.mark.parametrize("xdg", ["unset", "absolute", "relative"])
def test_empty_gearfault_cache_is_not_the_working_folder(built, tmp_path, monkeypatch, xdg):
    """GEARFAULT_CACHE="" means unset: $XDG_CACHE_HOME/gearfault (if absolute) or ~/.cache/gearfault,
    never the current folder. A library seeded there is used, nothing is written into the cwd."""
    home, cwd = tmp_path / "home", tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.setenv("GEARFAULT_CACHE", "")
    monkeypatch.setenv("HOME", str(home))
    if xdg == "unset":
        monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
        root = home / ".cache" / "gearfault"
    elif xdg == "absolute":
        monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
        root = tmp_path / "xdg" / "gearfault"
    else:                                         # the XDG spec says: ignore relative paths
        monkeypatch.setenv("XDG_CACHE_HOME", "xdg")
        root = home / ".cache" / "gearfault"
    seed(root / FOLDER, built)
    cc = compilers(tmp_path)
    out = run(built.p, {"CC": cc.fail}, cwd=cwd)
    assert list(cwd.iterdir()) == []
    assert out["cache_dir"] == str(root / FOLDER) and cc.calls() == 0
    assert_correct(out, built)
    assert generated.cache_root() == root


def test_xdg_cache_home_is_honoured(built, tmp_path, monkeypatch):
    home, xdg = tmp_path / "home", tmp_path / "xdg"
    monkeypatch.delenv("GEARFAULT_CACHE", raising=False)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setenv("XDG_CACHE_HOME", str(xdg))
    assert generated.cache_root() == xdg / "gearfault"
    seed(xdg / "gearfault" / FOLDER, built)
    cc = compilers(tmp_path)
    out = run(built.p, {"CC": cc.fail})
    assert_correct(out, built)
    assert out["cache_dir"] == str(xdg / "gearfault" / FOLDER) and cc.calls() == 0
    assert not home.exists()
    monkeypatch.setenv("GEARFAULT_CACHE", str(tmp_path / "explicit"))       # GEARFAULT_CACHE wins
    assert generated.cache_root() == tmp_path / "explicit"


def test_two_processes_at_once_compile_once(built, cache, tmp_path):
    """Both start with an empty cache; the second waits for the first's build (gcc) and loads it."""
    cc = compilers(tmp_path)
    procs = [launch({"CC": cc.gcc}, p=built.p) for _ in range(2)]
    outs = [finish(proc) for proc in procs]
    for out in outs:
        assert_correct(out, built)
        assert out["warnings"] == []
    assert cc.builds() == 1
    assert_verified(cache)


def test_failed_compile_is_not_remembered(built, cache, tmp_path):
    """A failing compiler: a one-line warning and the CasADi VM, nothing kept on disk; the next
    process with a working compiler builds and uses the compiled library."""
    cc = compilers(tmp_path, built.lib)
    out = run(built.p, {"CC": cc.fail})
    assert out["backend"] == "_VirtualMachine"
    assert len(out["warnings"]) == 1 and "CasADi virtual machine" in out["warnings"][0]
    assert "simulated failure" in out["warnings"][0] and "\n" not in out["warnings"][0]
    np.testing.assert_allclose(out["values"], built.values, rtol=1e-12)
    assert cc.calls() >= 1 and cc.builds() == 0
    assert {f.name for f in cache.iterdir()} <= {LOCK}             # no library, no record, no marker
    out = run(built.p, {"CC": cc.copy})
    assert_correct(out, built)
    assert out["warnings"] == [] and cc.builds() == 1
    assert_verified(cache)


def test_rejected_library_and_failing_compiler_fall_back_to_the_vm(built, cache, tmp_path):
    """A corrupted library that cannot be rebuilt: one warning, the CasADi VM's (right) numbers,
    the rejected library removed; the next process with a working compiler builds it."""
    seed(cache, built)
    overwrite_constants(cache / LIB)
    cc = compilers(tmp_path, built.lib)
    out = run(built.p, {"CC": cc.fail})
    assert out["backend"] == "_VirtualMachine"
    assert len(out["warnings"]) == 1 and "\n" not in out["warnings"][0]
    assert all(s in out["warnings"][0] for s in ("rejected", "simulated failure", "CasADi virtual machine"))
    np.testing.assert_allclose(out["values"], built.values, rtol=1e-12)
    assert {f.name for f in cache.iterdir()} <= {LOCK}
    out = run(built.p, {"CC": cc.copy})
    assert_correct(out, built)
    assert out["warnings"] == [] and cc.builds() == 1
    assert_verified(cache)


LAZY = textwrap.dedent("""
    import json, sys
    from gearfault import generated
    theta, calls = json.loads(sys.argv[1])
    steps = []
    for name, p in calls:
        values = generated.evaluate(name, theta, p)
        steps.append({"values": values.tolist(), "units": sorted(u for u, lib in generated.backend().units.items()
                                                                 if lib is not None)})
    print(json.dumps(steps))
""")


def pitted(layout):
    """The thesis pair with a 30 % crack and ``layout`` (fault.pitting or a custom list of pits):
    the faulty-mesh parameter vector."""
    from gearfault.engine import faults, study
    changes = {"fault.crack_percent": 30.0}
    if isinstance(layout, list):
        changes.update({"fault.pitting": "custom", "fault.pits": layout})
    elif layout != "none":
        changes.update({"fault.pitting": "random", "fault.random_area_percent": 20.0})
    st = study.load("thesis").with_values(changes)
    return faults.faulty_parameters(st, faults.fault_of(st))


def test_units_are_built_when_first_needed(built, tmp_path, monkeypatch):
    """An empty cache: the healthy mesh builds only its unit; the first faulted mesh builds the
    faulty-mesh unit and its smallest instance together; a layout of 5 defect entries then
    builds the 16-entry instance, which a call first reaches inside the faulty mesh's C, saying
    so on stderr (a terminal). Every value equals the compiled ones of this process (the same libraries,
    handed out by a stand-in compiler)."""
    units = ("healthy", "faulty", "faulty_tooth_compliance_3", "faulty_tooth_compliance_16")
    assert all(lib is not None for lib in generated.backend().need(*units))      # the suite's own cache
    calls = [("mesh_stiffness", built.p), ("faulty_mesh_stiffness", pitted("none")),
             ("faulty_mesh_stiffness", pitted("random"))]
    theta = np.linspace(0.0, 2 * np.pi * 1.05, 301)     # a revolution: the faulty tooth in and out of mesh
    expected = [generated.evaluate(name, theta, p) for name, p in calls]
    names = generated.spec("faulty_mesh_stiffness")["parameters"]
    entries = lambda p: sum(1 for n, v in zip(names, p) if n.endswith("_count") and v > 0)
    assert entries(calls[1][1]) == 0 and 3 < entries(calls[2][1]) <= 16
    cc = compilers(tmp_path, generated.cache_dir())
    cache = tmp_path / "cache"
    main, child = os.openpty()                           # stderr a terminal: the compiles are announced
    proc = subprocess.run([sys.executable, "-c", LAZY, json.dumps([theta.tolist(), [(n, list(p)) for n, p in calls]])],
                          env=dict(os.environ, CC=cc.copy, GEARFAULT_CACHE=str(cache)), stdout=subprocess.PIPE,
                          stderr=child, text=True)
    os.close(child)
    stderr = os.read(main, 65536).decode()
    os.close(main)
    assert proc.returncode == 0, stderr
    assert "Traceback" not in stderr and "warning" not in stderr, stderr
    steps = json.loads(proc.stdout)
    assert [s["units"] for s in steps] == [["healthy"], ["faulty", "faulty_tooth_compliance_3", "healthy"],
                                           ["faulty", "faulty_tooth_compliance_16", "faulty_tooth_compliance_3", "healthy"]]
    source = lambda u: generated.UNITS[u]["source"]
    built_in_order = cc.sources()                          # the faulty mesh and its 3-entry instance in parallel
    assert len(built_in_order) == 4 and built_in_order[0] == source("healthy") and built_in_order[3] == source(units[3])
    assert sorted(built_in_order[1:3]) == sorted(map(source, units[1:3]))
    about = generated.UNITS["faulty_tooth_compliance_16"]["compile_cpu_s"]
    assert f"gearfault: compiling the 16-entry pit model (one time, ~{about:.0f} s CPU)" in stderr
    assert stderr.count("gearfault: compiling") == 4 and "compiling the healthy" in stderr
    for step, values in zip(steps, expected):
        np.testing.assert_array_equal(step["values"], values)
    for unit in units:
        assert (cache / FOLDER / generated.checksum(unit)).is_file()


FALLBACK = textwrap.dedent("""
    import json, sys, warnings
    from gearfault import api, generated
    from gearfault.engine import study
    layouts = json.loads(sys.argv[1])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = {}
        for label, changes in layouts.items():
            st = study.load("thesis").with_values(changes)
            out[label] = api.tvms(st, points=120)["stiffness_N_per_m"].tolist()
        sim = api.simulate(study.load("thesis").with_values(layouts["crack"]), duration_s=0.02)
        out["simulate"] = sim.signals["displacement_m"].tolist()
        out["indicators"] = {k: v for k, v in sim.indicators.items() if isinstance(v, float)}
    units = {u: lib is not None for u, lib in generated.backend().units.items()}
    print(json.dumps({"values": out, "units": units, "warnings": [str(w.message) for w in caught]}))
""")


def test_virtual_machine_runs_faulted_models(tmp_path):
    """No working compiler (issue 25, item 2): a cracked and a cracked-and-pitted TVMS and a short
    simulation of the cracked pair run in CasADi's VM (they stopped at a CasADi map over no
    points: the healthy curve at the angles away from the faulty tooth, none here) and agree
    with the compiled library of this process; each unit's warning says why in one line, with
    the compiler's error line."""
    from gearfault import api
    from gearfault.engine import study
    layouts = {"crack": {"fault.crack_percent": 30.0},
               "pits": {"fault.crack_percent": 30.0, "fault.pitting": "moderate"}}
    cc, cache = compilers(tmp_path), tmp_path / "cache"
    proc = subprocess.run([sys.executable, "-c", FALLBACK, json.dumps(layouts)],
                          env=dict(os.environ, CC=cc.fail, GEARFAULT_CACHE=str(cache)), capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.splitlines()[-1])
    assert out["units"] and not any(out["units"].values())                        # every unit in the VM
    assert {"healthy", "faulty", "zoh"} <= set(out["units"])
    for label, changes in layouts.items():
        compiled = api.tvms(study.load("thesis").with_values(changes), points=120)["stiffness_N_per_m"]
        np.testing.assert_allclose(out["values"][label], compiled, rtol=1e-12, atol=0)
    sim = api.simulate(study.load("thesis").with_values(layouts["crack"]), duration_s=0.02)
    np.testing.assert_allclose(out["values"]["simulate"], sim.signals["displacement_m"], rtol=1e-9, atol=1e-18)
    for key, value in out["values"]["indicators"].items():
        assert value == pytest.approx(sim.indicators[key], rel=1e-9, abs=1e-15), key
    vm = [w for w in out["warnings"] if "CasADi virtual machine" in w]
    assert vm and all("\n" not in w and "simulated failure" in w and "exit 1" in w for w in vm)
    assert cc.calls() >= 3 and {f.name for f in (cache / FOLDER).iterdir()} <= {generated.lock(u) for u in generated.UNITS}
