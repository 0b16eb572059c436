"""Runs studies on the generated functions and shows them: tables, figures, CLI, reports."""
