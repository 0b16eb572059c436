"""Symbolic sources of the toolkit (sympy, build time only).

Every module holds one concept and returns sympy expressions; ``derive.codegen``
lowers them to CasADi and writes C into ``generated/``. Nothing at run time
imports this package.
"""
