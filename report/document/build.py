"""Build the report of a study into a directory: one HTML file with inline SVG figures,
formulas and interactive figures, the same document typeset to PDF by WeasyPrint (without the
interactive parts), and the data behind it (CSV, JSON).

The output directory is replaced only when the whole build succeeded; a finished build is kept
in a cache keyed by the study, the generated code and the report code, so that an unchanged
rebuild is a copy. The cache is looked up before anything heavy (numpy, matplotlib, jinja2,
WeasyPrint) is imported.
"""
import base64
import hashlib
import importlib.util
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

from gearfault import generated
from gearfault.document import output

FORMATS = ("html", "pdf")


#: The parts of the package a report is made from (the layers below document, and the package's
#: __init__, which registers the FEM lambda source); the CLI, the API and the sweep are not.
REPORT_SOURCES = ("__init__.py", "engine", "analysis", "finite_elements", "document")


def report_sources():
    """The files (code, templates, embedded studies) whose content the report cache key hashes."""
    package = Path(__file__).resolve().parent.parent
    files = []
    for part in REPORT_SOURCES:
        path = package / part
        files += [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    return [p for p in files if p.suffix in {".py", ".j2", ".js", ".toml"}]


def cache_key(st, formats):
    """Hash of the study, the generated code and the report's sources (``report_sources``)."""
    h = hashlib.sha256(json.dumps(st.values, sort_keys=True, default=str).encode())
    h.update(generated.SOURCE_HASH.encode())
    h.update(",".join(formats).encode())
    h.update(b"fem" if importlib.util.find_spec("skfem") else b"no-fem")
    for path in report_sources():
        h.update(path.read_bytes())
    return h.hexdigest()[:24]


def _report_cache(key):
    root = generated.cache_root()
    return root / "reports" / key


def _write_data(ctx, out):
    import csv

    import numpy as np
    theta, curve = ctx["curve"]
    with open(out / "tvms.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["angle_deg", "stiffness_N_per_m", "double_contact", "pair1_load_N", "pair2_load_N"])
        for row in zip(np.degrees(theta), curve["stiffness"], curve["double_contact"], curve["pair1_load"], curve["pair2_load"]):
            w.writerow([f"{row[0]:.6f}", f"{row[1]:.6e}", int(row[2] > 0.5), f"{row[3]:.4f}", f"{row[4]:.4f}"])
    (out / "tvms_points.json").write_text(_json({"points": ctx["points"], "fem": ctx["fem"]}))
    (out / "fault_tables.json").write_text(_json(ctx["tables"]))
    (out / "dynamics_tables.json").write_text(_json(ctx["dyn"]))


def _json(data):
    """Strict JSON (a non-finite number is an error naming nothing silently)."""
    return json.dumps(data, indent=1, allow_nan=False) + "\n"


_FIGURE = re.compile(r'<figure id="(fig-\d+)">.*?<figcaption>Figure (\d+): (.*?)</figcaption>', re.S)
_TABLE = re.compile(r"<caption>Table (\w+): (.*?)</caption>", re.S)


def _title(caption):
    """The first clause of a caption, without markup, for the list of figures and tables."""
    text = re.sub(r"<[^>]+>", "", caption).split(" — ")[0]
    text = re.split(r"[;:.](?:\s|$)", text)[0].strip()
    return text if len(text) <= 110 else text[:107].rsplit(" ", 1)[0] + " …"


_CELL = re.compile(r"<(t[hd])([^>]*)>(.*?)</t[hd]>", re.S)
_UNIT = re.compile(r"\((?:×10⁸ )?[^()<>]{1,12}\)")


def unbroken_units(html):
    """Every parenthesised unit of a table cell kept on one line: '(×10⁸ N/m)', '(m/s²)'."""
    return _CELL.sub(lambda m: f"<{m.group(1)}{m.group(2)}>" + _UNIT.sub(lambda u: f'<span class="nw">{u.group(0)}</span>',
                                                                       m.group(3)) + f"</{m.group(1)}>", html)


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def scientific(value, digits=5):
    """A number for a publication table: '%.5g', its exponent as ×10ⁿ ('6.56e+07' -> '6.56×10⁷');
    a zero, also a negative one, is '0'."""
    text = f"{value:.{digits}g}"
    if float(text) == 0.0:
        return "0"
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    return f"{mantissa}×10{str(int(exponent)).translate(_SUPERSCRIPT)}"


def significant(value, digits=4, floor=None):
    """A measured value in a table column: ``digits`` significant figures ('%.4g', ×10ⁿ); below
    ``floor`` (the column's round-off level) '≈ 0', since such a value is numerical noise."""
    if floor is not None and abs(value) < floor:
        return "≈ 0"
    return scientific(value, digits)


#: Text the typesetting pass leaves alone: code, scripts, styles, inline figures and formulas.
_VERBATIM = re.compile(r"(<(code|script|style|svg|math|title)\b.*?</\2>|<[^>]+>)", re.S)
#: A one-letter symbol with an ASCII subscript ('u_f', 'q_max', 'T_g', 'r_int'), not a key like 'crack_rule'.
_ASCII_SUB = re.compile(r"(?<![\w.])([A-Za-zα-ωΑ-Ω])_([A-Za-z0-9]{1,5})(?![\w(]|\.\w)")
#: An ASCII power ('F^p', 'm/N^p').
_ASCII_POW = re.compile(r"(?<=[\w)])\^([A-Za-z0-9]{1,3})(?!\w)")
#: The space between a number and its unit ('419.8 N', '10⁸ N/m', '0.06 µm').
_UNIT_SPACE = re.compile(r"(?<=[\d⁰¹²³⁴⁵⁶⁷⁸⁹]) (N·m|N/m|N s/m|N|mm|µm|µs|ms|m/s²|m|kHz|Hz|s|%|pp|°|GPa|Pa|kg)(?![\w/²·])")
#: A number in C notation ('1.8e-13').
_ASCII_EXP = re.compile(r"(?<![\w.])(-?\d+(?:\.\d+)?)e([+-]?\d+)(?!\w|\.\d)")


def typeset(html):
    """The text of the page (outside tags, code, scripts and figures) with its ASCII stand-ins
    typeset: one-letter symbols with a subscript as <sub> ('q_max' -> q<sub>max</sub>), powers
    as <sup> ('F^p'), numbers in C notation as ×10ⁿ; a number and its unit kept on one line
    (a no-break space; a unit with a slash in a no-wrap span)."""
    def text(part):
        part = _ASCII_POW.sub(r"<sup>\1</sup>", _ASCII_SUB.sub(r"\1<sub>\2</sub>", part))
        part = _ASCII_EXP.sub(lambda m: scientific(float(m.group(0)), 6), part)
        return _UNIT_SPACE.sub(lambda m: "\u00a0" + (f'<span class="nw">{m.group(1)}</span>' if "/" in m.group(1)
                                                     else m.group(1).replace(" ", "\u00a0")), part)
    out, i = [], 0
    for m in _VERBATIM.finditer(html):
        out.append(text(html[i:m.start()]))
        out.append(m.group(0))
        i = m.end()
    out.append(text(html[i:]))
    return "".join(out)


def subscripts(symbol):
    """A plain symbol with its subscript typeset: 'k_r' -> k<sub>r</sub> (HTML-escaped)."""
    import markupsafe
    head, _, sub = str(symbol).partition("_")
    return markupsafe.Markup("{}<sub>{}</sub>").format(head, sub) if sub else markupsafe.escape(symbol)


def listing(html):
    """(html with an id on every numbered table's caption, {"figures", "tables"}: [{id, title}])."""
    figures = [{"id": m.group(1), "title": f"Figure {m.group(2)}: {_title(m.group(3))}"} for m in _FIGURE.finditer(html)]
    tables = []

    def anchor(m):
        tables.append({"id": f"tab-{m.group(1)}", "title": f"Table {m.group(1)}: {_title(m.group(2))}"})
        return f'<caption id="tab-{m.group(1)}">Table {m.group(1)}: {m.group(2)}</caption>'
    html = _TABLE.sub(anchor, html)
    return html, {"figures": figures, "tables": tables}


def _render(st, tmp, formats, progress):
    import jinja2

    from gearfault.document import content
    ctx = content.context(st, progress)
    env = jinja2.Environment(loader=jinja2.PackageLoader("gearfault.document", "templates"), autoescape=True,
                             undefined=jinja2.StrictUndefined)
    env.filters["data_uri"] = lambda svg: "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()
    env.filters["sci"], env.filters["sub"], env.filters["sig"] = scientific, subscripts, significant
    template = env.get_template("report.html.j2")

    def render(**changes):      # twice: the list of figures and tables is read from the first pass
        first = template.render(**{**ctx, **changes})
        return typeset(unbroken_units(listing(template.render(**{**ctx, **changes, "listing": listing(first)[1]}))[0]))
    progress("HTML")
    (tmp / "index.html").write_text(render(pdf=False))
    _write_data(ctx, tmp)
    if "pdf" in formats:
        progress("PDF (WeasyPrint)")
        import logging
        logging.getLogger("fontTools").setLevel(logging.ERROR)
        from weasyprint import HTML
        # the PDF has no interactive parts, and its SVGs are images: WeasyPrint then draws them
        # without running the page's CSS over every element of every figure
        HTML(string=render(interactive=None, pdf=True), base_url=str(tmp)).write_pdf(tmp / "report.pdf")
    if "html" not in formats:
        (tmp / "index.html").unlink()


def build(st, outdir, progress=print, formats=FORMATS, use_cache=True):
    """Render the report of study ``st`` into ``outdir`` and return it. ``outdir`` must be new,
    empty or an earlier gearfault report (``output.check_target``, checked before any work);
    it is replaced atomically when the build succeeded. A cache that cannot be written is a
    warning."""
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ValueError(f"--format {','.join(formats)}: must be a comma-separated subset of {','.join(FORMATS)}")
    out = output.check_target(outdir)
    cached = _report_cache(cache_key(st, formats))
    with output.staged(out, progress) as tmp:   # a second build of the same folder waits for this one
        if use_cache and (cached / output.MARKER).is_file():
            progress(f"unchanged: copying the cached build {cached.name}")
            shutil.copytree(cached, tmp, dirs_exist_ok=True)
            (tmp / output.MARKER).unlink()
        else:
            _render(st, tmp, formats, progress)
            if use_cache:
                output.try_cache(lambda: _store(tmp, cached), "writing the report cache")
    return out


def _store(built, cached):
    """Copy a finished build into the cache (atomically: staged beside it, then renamed); the
    marker is written last, so a cache entry without it is incomplete and ignored."""
    cached.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".staging-", dir=cached.parent))
    try:
        shutil.copytree(built, staging, dirs_exist_ok=True)
        (staging / output.MARKER).write_text("{}")
        shutil.rmtree(cached, ignore_errors=True)
        os.replace(staging, cached)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
