"""Independent numeric evaluation of the derive/ models, without CasADi: every Integral by
scipy.integrate.quad (epsrel 1e-13), every Piecewise lazily (Python conditional), the implicit
load-sharing equation by scipy.optimize.brentq. It is the baseline the generated code is
checked against and the 'plain quad implementation' of the benchmark.
"""
import itertools

import numpy as np
import sympy as sp
from scipy.integrate import quad
from scipy.optimize import brentq

from derive import mesh

_ids = itertools.count()


def _quad_function(integral):
    (var, lower, upper), = integral.limits
    args = sorted(integral.free_symbols, key=str)
    f = sp.lambdify([var, *args], integral.function, "math")
    lo, hi = (sp.lambdify(args, b, "math") for b in (lower, upper))

    def value(*vals):
        return quad(f, lo(*vals), hi(*vals), args=vals, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return args, value


def compile_expression(expr, symbols, functions=None):
    """A Python function of ``symbols`` evaluating expr, with Integrals done by quad and applied
    undefined functions taken from ``functions`` (name -> callable)."""
    namespace = dict(functions or {})

    def swap(integral):
        args, value = _quad_function(integral)
        name = f"quad_{next(_ids)}"
        namespace[name] = value
        return sp.Function(name)(*args)
    replaced = expr.replace(lambda e: isinstance(e, sp.Integral), swap)
    return sp.lambdify(symbols, replaced, [namespace, "math"])


class ReferenceModel:
    """Evaluates one derive.mesh.Model at a point x with parameters p, like generated.evaluate."""

    def __init__(self, model, callees=None):
        self.model = model
        base = ([model.point] if model.point is not None else []) + list(model.parameters.values())
        known = list(base)
        self.definitions = []
        functions = {}
        self.callees = [callees[name] for name in (model.calls or {})]
        for callee_name, sym_functions in (model.calls or {}).items():
            for index, fn in enumerate(sym_functions.values()):
                functions[fn.__name__] = callees[callee_name].component(index)
        for symbol, expr in model.definitions.items():
            self.definitions.append((symbol, compile_expression(expr, known, functions)))
            known = known + [symbol]
        self.known = known
        if model.unknown is not None:
            self.residual = compile_expression(model.residual, known + [model.unknown], functions)
            self.bracket = [compile_expression(sp.sympify(b), known, functions) for b in model.bracket]
            known = known + [model.unknown]
        self.outputs = [compile_expression(e, known, functions) for e in model.outputs.values()]
        self._cache = {}
        self.shared = {}

    def _values(self, x, p):
        for callee in self.callees:
            callee.shared = dict(zip(self.model.parameters.values(), p))
        vals = ([x] if self.model.point is not None else []) + list(p)
        for _, f in self.definitions:
            vals.append(f(*vals))
        if self.model.unknown is not None:
            lo, hi = (b(*vals) for b in self.bracket)
            root = brentq(lambda u: self.residual(*vals, u), lo, hi, xtol=1e-14 * hi, rtol=1e-15)
            vals.append(root)
        return vals

    def __call__(self, x, p):
        vals = self._values(x, p)
        return np.array([f(*vals) for f in self.outputs], dtype=float)

    def component(self, index):
        """Callable c(x, first k parameters) -> output ``index``; the remaining parameters are
        those of the caller being evaluated (set in ``shared``)."""
        params = list(self.model.parameters.values())

        def call(x, *own):
            full = list(own) + [self.shared[s] for s in params[len(own):]]
            key = (x, *full)
            if key not in self._cache:
                self._cache[key] = self(x, full)
            return self._cache[key][index]
        return call


def reference_models():
    """ReferenceModel for each of derive.mesh.MODELS, callees first."""
    built = {}
    for make in mesh.MODELS:
        model = make()
        built[model.name] = ReferenceModel(model, built)
    return built
