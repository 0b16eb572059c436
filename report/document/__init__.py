"""The report of a study: figures (matplotlib), formulas (rendered from the sympy sources via
generated/formulas.json), the jinja2 template, HTML and PDF, and the build cache; and the report
of a diagnosis (diagnosis_report)."""
