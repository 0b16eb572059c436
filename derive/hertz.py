"""Hertzian contact of a tooth pair: the linear line-contact stiffness and two
load-dependent forms, each as a deflection law delta_h = b F^p (F the pair's load).

* linear (Yang & Lin 1987): k_h = pi E L / (4 (1 - nu^2)); p = 1.
* nonlinear (Palmgren line contact as used by Ma et al. 2015 and Xie et al. 2018, with the
  (1 - nu^2) term): k_h = E^0.9 L^0.8 F^0.1 / (1.275 (1 - nu^2)^0.9); p = 0.9. 1.275 in the
  denominator is Palmgren's delta = 2.54 [(1-nu^2)/E]^0.9 F^0.9 / L^0.8 for one of the two
  bodies (formulas.md §4).
* thesis (the form printed in thesis §2.2): k_h = 1.275 E^0.9 L^0.8 F^0.1 / (1 - nu^2)^0.9; the
  1.275 in the numerator makes it 1.275^2 = 1.63 times stiffer than the Palmgren form.

All three are secant stiffnesses k_h = F / delta_h.
"""
import sympy as sp

from derive.symbols import sym

E, nu, L, Fi = sym("E"), sym("nu"), sym("L"), sym("Fi")

#: name -> integer code used in generated code.
FORMS = {"linear": 0, "nonlinear": 1, "thesis": 2}

PALMGREN = sp.Rational(1275, 1000)


def stiffness(form, L=L):
    """Secant Hertz stiffness k_h(F_i) of one form name."""
    return {
        "linear": sp.pi * E * L / (4 * (1 - nu ** 2)),
        "nonlinear": E ** sp.Rational(9, 10) * L ** sp.Rational(4, 5) * Fi ** sp.Rational(1, 10)
        / (PALMGREN * (1 - nu ** 2) ** sp.Rational(9, 10)),
        "thesis": PALMGREN * E ** sp.Rational(9, 10) * L ** sp.Rational(4, 5) * Fi ** sp.Rational(1, 10)
        / (1 - nu ** 2) ** sp.Rational(9, 10),
    }[form]


def deflection_law(form_code, L=L):
    """(b, p) with delta_h = b F_i^p, selected by an integer form code (``FORMS``)."""
    b = {name: sp.simplify(Fi / stiffness(name, L) / Fi ** (1 if name == "linear" else sp.Rational(9, 10)))
         for name in FORMS}
    b_expr = sp.Piecewise((b["linear"], sp.Lt(form_code, sp.Rational(1, 2))),
                          (b["nonlinear"], sp.Lt(form_code, sp.Rational(3, 2))),
                          (b["thesis"], True))
    p_expr = sp.Piecewise((1, sp.Lt(form_code, sp.Rational(1, 2))), (sp.Rational(9, 10), True))
    return b_expr, p_expr
