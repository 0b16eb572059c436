"""sympy -> CasADi -> C: build the numeric functions of derive.mesh and write generated/.

Each model becomes a CasADi function f(x, p) -> out (x the point variable, p the parameter
vector). The implicit load-sharing equation is solved inside the function by a safeguarded
Newton iteration (Newton steps that leave the bracket are replaced by bisection), run a fixed
``NEWTON_STEPS`` times so that the graph stays static. The C sources, a batch driver that
loops over points in C, serialised functions for the CasADi VM fallback, a manifest and the
loader are written from the templates in derive/templates/.

Usage: ``python -m gearfault.derive.codegen [OUTDIR]`` (default: generated/).
"""
import dataclasses
import hashlib
import json
import re
import sys
from pathlib import Path

import casadi as ca
import jinja2
import sympy as sp

from gearfault.derive import catalogue, dynamics, foundation, mesh, separation
from gearfault.derive.lowering import NODES_PER_PANEL, PANELS, Lowering
from gearfault.derive.special import BrokenIntegral

HERE = Path(__file__).resolve().parent        # derive/ (installed: gearfault/derive)
NEWTON_STEPS = 6
#: The C units: each its own source and library, built when one of its functions is first
#: evaluated: unit -> (its functions, what it is for the progress message). A model with
#: instances (faulty_tooth_compliance) dispatches to them, one unit each (named after the
#: instance), built when a point first needs it; "zoh" is the dynamics stepper.
UNITS = {
    "healthy": (("flank_point", "tooth_compliance", "mesh_stiffness", "pair_geometry", "contact_deflection",
                 "dynamics_matrices", "sliding_direction"), "the healthy mesh, tooth and dynamics models"),
    "crack_start": (("crack_start_point",), "the trochoid's crack-start point"),
    "separation": (("corner_separation",), "the loaded-contact corner separations"),
    "faulty": (("faulty_tooth_compliance", "faulty_mesh_stiffness"), "the faulty-tooth mesh"),
}
INSTANCE_TITLES = {"faulty_tooth_compliance_3": "the faulty tooth with up to 3 defect entries",
                   "faulty_tooth_compliance_16": "the 16-entry pit model",
                   "faulty_tooth_compliance_64_lanes16": "the laned 64-entry pit model",
                   "faulty_tooth_compliance_full": "the 64-entry pit model"}
ZOH = ("zoh", "the dynamics stepper")
#: Compile flags of each unit, from its compile CPU (gcc, 2-core machine under load) against
#: the CPU of a 2001-angle curve of its model (mesh_stiffness; faulty_mesh_stiffness with a crack
#: and the instance's layout), least of 2-3 runs (+-10 % noise):
#:   unit           compile -O0 / -Og / -O1 / -O2 (s)   curve -O0 / -Og / -O1 / -O2 (ms)
#:   healthy        0.7 / 2.5 / 2.6 / 4.8               39 / 13-16 / 12-14 / 13
#:   faulty         1.0 / 3.4 / 3.2 / 4.5               (with the 3-entry instance at -O1) 207 / - / 110 / 114
#:   3 entries      2.0 / 4.2 / 6.1 / -                 190 / 113-131 / 105-120 / -
#:   16 entries     1.3 / 3.5 / 6.9 / -                 490 / 167-174 / 154-166 / -
#:   laned 64       4.4 / 14.5 / 16.4 / -               1170 / 386-412 / 327-358 / -
#:   64 entries     4.4 / 13.8 / 19.8 / -               3400 / 1180-1360 / 1130-1310 / -
#: -O0 runs 2-3x slower everywhere; -O2 gains nothing over -O1. -Og costs the instances <= 10 %
#: of run time for a third to a half of their compile (the 3-entry one runs every crack study,
#: and the healthy revolutions of every faulted one); the laned instance exists to be fast and
#: saves little by -Og, so it keeps -O1, as the healthy and faulty-mesh units (-Og saves nothing
#: there). The stepper: -O3 (0.6 s; its 8-DOF linear steps two rows at a time, about half the
#: CPU of one row at a time, the contact loop with the 8-DOF sizes as constants, 4-21 % cheaper). COMPILE_CPU_S: each unit's
#: compile CPU at its flags, the largest of three runs of tests/test_bench_compile.py on the quiet
#: 2-core machine, for the progress message (and checked there; the same gcc on a loaded 2-core
#: machine took 2.2-3x as much).
FLAGS = {"zoh": ["-O3"], "faulty_tooth_compliance_3": ["-Og"], "faulty_tooth_compliance_16": ["-Og"],
         "faulty_tooth_compliance_full": ["-Og"]}
DEFAULT_FLAGS = ["-O1"]
COMPILE_CPU_S = {"healthy": 1.0, "crack_start": 0.1, "separation": 0.1, "faulty": 1.1, "faulty_tooth_compliance_3": 1.7,
                 "faulty_tooth_compliance_16": 1.2, "faulty_tooth_compliance_64_lanes16": 7.8,
                 "faulty_tooth_compliance_full": 5.8, "zoh": 0.3}


def source_hash():
    """sha256 over the derive/ sources and templates: the key of generated/ and its cache."""
    h = hashlib.sha256()
    base = HERE
    for path in sorted(p for p in base.rglob("*") if p.is_file() and p.suffix in {".py", ".j2"}):
        h.update(path.relative_to(base).as_posix().encode())
        h.update(path.read_bytes())
    h.update(ca.__version__.encode())
    return h.hexdigest()


def _solve_implicit(model, low):
    """Bind model.unknown to the root of model.residual (increasing in the unknown)."""
    free = sorted(model.residual.free_symbols - {model.unknown}, key=str)
    u = ca.SX.sym("u")
    holders = {s: ca.SX.sym(str(s)) for s in free}
    res_low = Lowering({model.unknown: u, **holders})
    g = res_low(model.residual)
    G = ca.Function("residual", [u, *holders.values()], [g, ca.jacobian(g, u)])
    values = [low(s) for s in free]
    lo, hi = (low(b) for b in model.bracket)
    x = ca.fmin(ca.fmax(low(model.guess), lo), hi)
    for _ in range(NEWTON_STEPS):
        gx, dgx = G(x, *values)
        hi = ca.if_else(gx > 0, x, hi)
        lo = ca.if_else(gx > 0, lo, x)
        step = x - gx / dgx
        x = ca.if_else(ca.logic_and(step >= lo, step <= hi), step, (lo + hi) / 2)
    low.symbols[model.unknown] = x


def build_function(model, functions, variant="function"):
    """The CasADi function of one derive.mesh.Model; ``functions`` holds the callees' Built by
    name, and ``variant`` says which of their functions to call ("function": the complete one,
    "c_function": the one of the C units)."""
    x = ca.SX.sym("x")
    p = ca.SX.sym("p", len(model.parameters))
    symbols = {s: p[i] for i, s in enumerate(model.parameters.values())}
    if model.point is not None:
        symbols[model.point] = x
    calls = {}
    for callee_name, sym_functions in model.calls.items():
        callee = functions[callee_name]
        for index, sym_fn in enumerate(sym_functions.values()):
            calls[sym_fn] = (getattr(callee, variant), index, list(callee.parameters.values()))
    siblings = tuple(dict.fromkeys(b for e in model.outputs.values()       # in output order: reproducible C
                                   for b in sorted(sp.sympify(e).atoms(BrokenIntegral), key=str)))
    low = Lowering(symbols, calls, siblings=siblings, **model.lowering)
    for symbol, expr in model.definitions.items():
        low.define(symbol, expr)
    if model.unknown is not None:
        _solve_implicit(model, low)
    out = ca.cse(ca.vertcat(*[low(e) for e in model.outputs.values()]))
    return ca.Function(model.name, [x, p], [out], ["x", "p"], ["out"])


def _conditional(model, switch):
    """f(x, p) = switch(k, x, p) for k the first instance whose condition holds at p (else the
    model's own, k = number of instances): one CasADi conditional call that evaluates only that
    instance's function."""
    k, xm, pm = ca.MX.sym("k"), ca.MX.sym("x"), ca.MX.sym("p", len(model.parameters))
    # an MX wrapper stays one call in an SX graph (the Switch alone would be expanded, all branches evaluated)
    wrapper = ca.Function(f"{model.name}_instances", [k, xm, pm], [switch(k, xm, pm)], {"never_inline": True})
    x, p = ca.SX.sym("x"), ca.SX.sym("p", len(model.parameters))
    low = Lowering({s: p[i] for i, s in enumerate(model.parameters.values())})
    index = len(model.instances)
    for j in reversed(range(len(model.instances))):
        index = ca.if_else(low(model.instances[j][0]), j, index)
    return ca.Function(model.name, [x, p], [wrapper(index, x, p)], ["x", "p"], ["out"])


def _dispatcher(model):
    """Stand-in for the Switch over a model's instances in the C units: a call of the same shape,
    whose body generate() replaces by the call of the dispatcher (derive/templates/dispatch.c.j2)
    that runs the instance from its own unit."""
    k, xm, pm = ca.MX.sym("k"), ca.MX.sym("x"), ca.MX.sym("p", len(model.parameters))
    return ca.Function(f"{model.name}_dispatch", [k, xm, pm], [ca.repmat(xm, len(model.outputs), 1)],
                       {"never_inline": True})


class Built:
    """A model with its CasADi functions: ``function`` complete (the VM fallback's), ``c_function``
    the one its C unit holds (differs where the model, or a callee, has instances: those run from
    their own units, ``branches``, the model's own last)."""

    def __init__(self, model, functions):
        self.model, self.name, self.parameters = model, model.name, model.parameters
        self.branches = ()
        if model.instances:
            self.branches = tuple(build_function(m, functions) for _, m in model.instances) + (
                build_function(dataclasses.replace(model, name=f"{model.name}_full", instances=()), functions),)
            switch = ca.Function.conditional(f"{model.name}_switch", list(self.branches[:-1]), self.branches[-1])
            self.function, self.c_function = _conditional(model, switch), _conditional(model, _dispatcher(model))
            return
        self.function = build_function(model, functions)
        dispatching = any(functions[c].c_function is not functions[c].function for c in model.calls)
        self.c_function = build_function(model, functions, "c_function") if dispatching else self.function


def build_all():
    """All models of derive.mesh, callees first."""
    built = {}
    for make in mesh.MODELS + dynamics.MODELS + separation.MODELS:
        model = make()
        built[model.name] = Built(model, built)
    return built


def _render(name, **context):
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(HERE / "templates"),
                             keep_trailing_newline=True, undefined=jinja2.StrictUndefined)
    return env.get_template(name).render(**context)


def _dispatch_call(code, model):
    """Replace the body of the stand-in _dispatcher(model) in generated C by the call of the
    dispatcher (derive/templates/dispatch.c.j2), declared just above it."""
    signature = "(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {"
    head = (re.escape(f"/* {model}_dispatch:(") + r"[^\n]*\*/\n" + re.escape("static int ")
            + r"(casadi_f\d+)" + re.escape(signature) + r"\n.*?\n\}\n")
    found = re.findall(head, code, flags=re.S)
    if len(found) != 1:
        raise RuntimeError(f"codegen: the stand-in of {model}'s dispatcher found {len(found)} times in the C")
    body = (f"/* {model}_dispatch: the instance from its own unit ({model}_dispatch_instance, below) */\n"
            f"int {model}_dispatch_instance(const casadi_real** arg, casadi_real** res);\n"
            f"static int {found[0]}{signature}\n"
            f"  return {model}_dispatch_instance(arg, res);\n}}\n")
    return re.sub(head, lambda _: body, code, flags=re.S)


def _write_unit(outdir, unit, functions, digest, dispatch=None):
    """gearfault_<unit>.c: the CasADi C of ``functions`` (name -> ca.Function), their batch
    drivers and the dispatchers of ``dispatch`` (model -> instance units)."""
    source = f"gearfault_{unit}.c"
    cg = ca.CodeGenerator(source, {"with_header": False})
    for function in functions.values():
        cg.add(function)
    cg.generate(str(outdir) + "/")
    path = outdir / source
    code = path.read_text()
    dispatch = dispatch or {}
    for model in dispatch:
        code = _dispatch_call(code, model)
    header = f"/* Generated by derive/codegen.py from derive/ (source hash {digest[:16]}); do not edit. */\n"
    batch = _render("batch.c.j2", functions=[{"name": n, "outputs": f.size1_out(0)} for n, f in functions.items()])
    dispatchers = "".join(_render("dispatch.c.j2", model=m, count=len(units)) for m, units in dispatch.items())
    path.write_text(header + code + batch + dispatchers)
    return source


def _unit_entry(name, source, title, functions=(), dispatch=None):
    """The manifest's entry of a unit; "alongside": the units built with it, as they are needed
    right after it (a dispatcher's first instance: the faulty mesh evaluates the revolutions
    without the faulty tooth in contact through it)."""
    dispatch = dispatch or {}
    return {"name": name, "source": source, "library": f"libgearfault_{name}.so", "title": title,
            "flags": FLAGS.get(name, DEFAULT_FLAGS), "compile_cpu_s": COMPILE_CPU_S.get(name),
            "functions": list(functions), "dispatch": dispatch, "alongside": [i[0] for i in dispatch.values()]}


def generate(outdir):
    """Write generated/ (one C source per unit, serialised functions, manifest, loader) into outdir."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    built = build_all()
    digest = source_hash()
    units = []
    for unit, (names, title) in UNITS.items():
        dispatch = {n: [b.name() for b in built[n].branches] for n in names if built[n].branches}
        source = _write_unit(outdir, unit, {n: built[n].c_function for n in names}, digest, dispatch)
        units.append(_unit_entry(unit, source, title, names, dispatch))
        for model in dispatch:
            for branch in built[model].branches:
                source = _write_unit(outdir, branch.name(), {branch.name(): branch}, digest)
                units.append(_unit_entry(branch.name(), source, INSTANCE_TITLES[branch.name()]))
    assert sorted(n for u in units for n in u["functions"]) == sorted(built), "every model in one unit"
    functions = [
        {"name": b.name, "parameters": list(b.parameters), "outputs": list(b.model.outputs),
         "point": str(b.model.point) if b.model.point is not None else None}
        for b in built.values()
    ]
    for b in built.values():
        b.function.save(str(outdir / f"{b.name}.casadi"))
    (outdir / "gearfault_zoh.c").write_text(_render("zoh.c.j2", digest=digest))
    units.append(_unit_entry(ZOH[0], "gearfault_zoh.c", ZOH[1]))
    manifest = {
        "source_hash": digest, "casadi_version": ca.__version__, "units": units,
        "quadrature": {"panels": list(PANELS), "nodes_per_panel": NODES_PER_PANEL},
        "newton_steps": NEWTON_STEPS, "functions": functions,
        "sainsot_validity": foundation.VALIDITY,
    }
    (outdir / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    (outdir / "formulas.json").write_text(json.dumps(catalogue.latex_entries(), indent=1, ensure_ascii=False) + "\n")
    (outdir / "__init__.py").write_text(_render("loader.py.j2", digest=digest))
    return manifest


if __name__ == "__main__":
    generate(sys.argv[1] if len(sys.argv) > 1 else HERE.parent / "generated")
