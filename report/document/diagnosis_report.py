"""The report of a diagnosis (``gearfault diagnose ... --report DIR``): one HTML file with inline
SVG figures, the same document typeset to PDF by WeasyPrint, and the numbers behind it
(diagnosis.json), written into DIR by the report's output rules (document.output: DIR new, empty
or an earlier gearfault report, checked before any work, replaced atomically when the whole
build succeeded), in the study report's styles (its template's stylesheet).

Contents: the record and the checks it passed (engine.recording, engine.condition), the measured
record beside the best-matching simulated one with their spectra, each member's synchronous
average and residual, the indicators (beside their values for Gaussian noise), and, when an
inference was made (analysis.inference.infer), its driving features against the model's
healthy band, the posterior over the hypotheses and over each one's severity, and the figures of
a validation (inference.validate) when one is given. Without an inference, the indicator and
average part alone. With a baseline record (api.diagnose ``baseline``; analysis.baseline): its
samples, each member's revolutions averaged and alignment shift, the difference of the averages
and its features.
"""
import base64
import json
import math
import re

from gearfault.document import output

FORMATS = ("html", "pdf")

#: Indicators for white Gaussian noise (closed forms: normalised moments of a Gaussian), beside
#: the measured ones in the report: kurtosis, FM4 and NA4 3, M6A 15, M8A 105.
GAUSSIAN = {"kurtosis": 3.0, "fm4": 3.0, "na4": 3.0, "m6a": 15.0, "m8a": 105.0}


def check(outdir):
    """The report folder as an absolute path, refused (one line) before any work."""
    return output.check_target(outdir, "--report")


def write(outdir, study, diagnosis, x, source="(array)", simulated=None, formats=FORMATS, progress=print):
    """Write the report of ``diagnosis`` (api.diagnose's dict, with its "signals") of the record
    ``x`` (read from ``source``) into ``outdir`` and return it; ``simulated``: (label, samples,
    rate in Hz) of the best-matching simulated record, or None."""
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ValueError(f"--format {','.join(formats)}: must be a comma-separated subset of {','.join(FORMATS)}")
    out = check(outdir)
    with output.staged(out, progress) as tmp:
        _render(tmp, context(study, diagnosis, x, source, simulated), formats, progress)
    return out


def checks(diagnosis, x):
    """[(check, what this record has)]: the refusals of engine.recording.check and of the tacho
    (engine.condition.pulse_times) that the record passed."""
    from gearfault.engine import condition, recording
    members = diagnosis["members"]
    slowest = min(members.values(), key=lambda m: m["shaft_Hz"])
    rows = [("every sample finite", f"all {x.size} samples"),
            ("not constant", f"range {float(x.min()):.4g} to {float(x.max()):.4g}"),
            (f"not clipped (fewer than {recording.CLIP_RUN} equal extreme samples in a row)",
             f"longest run at an extreme value: {recording.clipped_run(x)}"),
            (f"sampling rate at least {recording.MIN_RATE_MESH:g} × the mesh frequency",
             f"{diagnosis['rate_Hz']:.6g} Hz ≥ {recording.MIN_RATE_MESH * diagnosis['mesh_Hz']:.6g} Hz"),
            ("at least one revolution of the slower member", f"{slowest['revolutions']} revolutions averaged")]
    tacho = diagnosis.get("tacho")
    if tacho:
        rows += [(f"at least {condition.MIN_PULSES} tacho pulses", f"{tacho['pulses']} pulses"),
                 (f"a revolution's period within {100 * condition.PULSE_JUMP:g} % of the one before",
                  f"largest change {100 * tacho['period_change_max']:.2g} %")]
    return rows


def context(study, diagnosis, x, source, simulated):
    """The template's variables (the figures drawn here)."""
    import numpy as np

    import gearfault
    from gearfault import generated
    from gearfault.document import bibliography, diagnosis_figures as df
    from gearfault.engine import condition
    members = diagnosis["members"]
    slowest = min(m["shaft_Hz"] for m in members.values())
    records = {"measured": (np.asarray(x, dtype=float), diagnosis["rate_Hz"])}
    if simulated is not None:
        records["best-matching simulated"] = (np.asarray(simulated[1], dtype=float), simulated[2])
    inf = diagnosis.get("inference")
    validation = diagnosis.get("validation")
    names = [k for k in members["pinion"] if k not in ("shaft_Hz", "mesh_order", "samples_per_revolution", "revolutions")]
    texts = [condition.__doc__] + ([inf.get("method", "")] if inf else [])
    ctx = {"study": study, "source": str(source), "d": diagnosis, "checks": checks(diagnosis, np.asarray(x, float)),
           "names": names, "gaussian": GAUSSIAN, "inference": inf, "validation": validation,
           "simulated": simulated[0] if simulated else None,
           "records_svg": df.records_figure(records, diagnosis["mesh_Hz"], 2.0 / slowest),
           "averages_svg": df.averages_figure(diagnosis["signals"], members),
           "works": bibliography.works_cited(texts), "band_sd": df.BAND_SD,
           "built": {"version": gearfault.__version__, "source_hash": generated.SOURCE_HASH}}
    base = diagnosis.get("baseline")
    ctx["baseline"] = base
    if base:
        from gearfault.analysis import baseline as bl
        texts.append(bl.__doc__)
        ctx["works"] = bibliography.works_cited(texts)
        diff = {m: diagnosis["signals"][m]["baseline_difference"] for m in members}
        ctx["difference_svg"] = df.averages_figure(
            {m: {"average": d, "residual": condition.components(d, members[m]["mesh_order"])["residual"]}
             for m, d in diff.items()},
            {m: {"mesh_order": members[m]["mesh_order"], "revolutions": base["members"][m]["revolutions"]} for m in diff})
    if inf:
        ctx["drivers_svg"] = df.drivers_figure(inf["drivers"]) if inf.get("drivers") else None
        ctx["posterior_svg"] = df.posterior_figure(inf["hypotheses"])
    if validation:
        ctx["confusion_svg"] = df.confusion_figure(validation["labels"], validation["confusion"])
    return ctx


def stylesheet(env):
    """The study report's stylesheet (its template's <style>), so both reports look alike."""
    text = env.loader.get_source(env, "report.html.j2")[0]
    return re.search(r"<style>(.*?)</style>", text, re.S).group(1)


def plain(value):
    """``value`` as strict JSON data: numpy numbers and arrays as Python ones, a non-finite number
    as None."""
    import numpy as np
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def _render(tmp, ctx, formats, progress):
    import jinja2
    env = jinja2.Environment(loader=jinja2.PackageLoader("gearfault.document", "templates"), autoescape=True,
                             undefined=jinja2.StrictUndefined)
    env.filters["data_uri"] = lambda svg: "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()
    env.globals["zip"] = zip
    template = env.get_template("diagnosis.html.j2")
    style = stylesheet(env)
    progress("HTML")
    (tmp / "index.html").write_text(template.render(**ctx, style=style, pdf=False))
    numbers = {k: v for k, v in ctx["d"].items() if k != "signals"}
    (tmp / "diagnosis.json").write_text(json.dumps(plain({"study": ctx["study"].label, "signal": ctx["source"],
                                                          **numbers}), indent=1, allow_nan=False) + "\n")
    if "pdf" in formats:
        progress("PDF (WeasyPrint)")
        import logging
        logging.getLogger("fontTools").setLevel(logging.ERROR)
        from weasyprint import HTML
        HTML(string=template.render(**ctx, style=style, pdf=True), base_url=str(tmp)).write_pdf(tmp / "report.pdf")
    if "html" not in formats:
        (tmp / "index.html").unlink()
