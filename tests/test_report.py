"""The report build: contents, self-containedness, the cache and atomic replacement of the
output. The thesis report is built once per test session (``thesis_report``, shared with the
other tests/test_report_*.py modules)."""
import functools
import json
import logging
import re
import warnings
from html.parser import HTMLParser
from pathlib import Path

import pytest

from gearfault.document import build
from gearfault.engine import study as study_mod


class _Checker(HTMLParser):
    VOID = {"meta", "br", "img", "input", "link", "hr", "col", "area", "base", "source", "wbr"}

    def __init__(self):
        super().__init__()
        self.stack, self.external = [], []

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in {"src", "href", "xlink:href"} and value and re.match(r"^(https?:)?//", value):
                self.external.append(value)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in self.VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1] if self.stack else None}>"
        self.stack.pop()


_BUILT = {}


@functools.lru_cache(maxsize=None)
def pdf_pages(pdf):
    """The text of every page of the PDF at ``pdf`` (pypdf), extracted once per process: the
    thesis report's and the other pair's PDFs are read by several tests (pypdf takes 6-7 s for one)."""
    from pypdf import PdfReader
    return tuple(page.extract_text() for page in PdfReader(pdf).pages)


def thesis_report(tmp_path_factory):
    """(folder, warnings and log records at WARNING or above) of the thesis report, built once
    per session; the (size in inches, figures.overlaps) of every figure it made, taken as
    ``figures._svg`` closes it after saving, in ``_BUILT["figures"]`` (test_report_figures)."""
    if "thesis" in _BUILT:
        return _BUILT["thesis"]
    from gearfault.document import figures
    out = tmp_path_factory.mktemp("r") / "report"
    records, seen, close = [], [], figures.plt.close
    handler = logging.Handler(logging.WARNING)
    handler.emit = records.append
    logging.getLogger().addHandler(handler)

    def record(fig=None):
        if fig is not None and hasattr(fig, "axes"):
            seen.append((tuple(fig.get_size_inches()), figures.overlaps(fig)))
        return close(fig)
    figures.plt.close = record
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            build.build(study_mod.load("thesis"), out, progress=lambda m: None, use_cache=False)
    finally:
        logging.getLogger().removeHandler(handler)
        figures.plt.close = close
    _BUILT["figures"] = seen
    _BUILT["thesis"] = out, [str(w.message) for w in caught] + [r.getMessage() for r in records]
    return _BUILT["thesis"]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    return thesis_report(tmp_path_factory)[0]


def _points(built):
    return json.loads((built / "tvms_points.json").read_text())["points"]


def test_report_has_table2_beside_the_reference_values(built):
    html = (built / "index.html").read_text()
    assert "Table 2: TVMS at the evaluation points of the healthy pair" in html
    assert "Thesis, Table 2, proposed method" in html
    rows = _points(built)
    assert [r["label"] for r in rows] == ["Q", "P"]
    for row in rows:
        assert f"{row['tvms_N_per_m']['computed'] / 1e8:.4f}" in html
        assert abs(row["tvms_N_per_m"]["references"][0]["deviation_percent"]) < 0.3
    assert html.count("<svg") >= 2
    assert "fitted: gearfault calibrate" in html          # lambda is labelled as fitted


def test_html_is_well_formed_and_names_no_external_resource(built):
    checker = _Checker()
    checker.feed((built / "index.html").read_text())
    checker.close()
    assert checker.stack == [] and checker.external == []


def test_failed_build_leaves_the_previous_report_in_place(built, thesis, monkeypatch):
    before = (built / "index.html").read_text()

    def broken(st, tmp, formats, progress):
        (tmp / "tvms.csv").write_text("partial")
        raise RuntimeError("injected failure")
    monkeypatch.setattr(build, "_render", broken)
    with pytest.raises(RuntimeError, match="injected"):
        build.build(thesis, built, progress=lambda m: None, use_cache=False)
    assert (built / "index.html").read_text() == before
    assert (built / "tvms.csv").read_text() != "partial"
    assert not [p for p in built.parent.iterdir() if p.name.startswith(".gearfault-tmp-")]


CAPTIONS = ["Table 1:", "Table 2:", "Table 3:", "Table 4:", "Table 5a:", "Table 5b:", "Table 6:", "Table 7:", "Table 8:",
            "Table 9:", "Table 10:", "Symbols of the formulas", "Verdict per table of reference values",
            "The reference study", "Model options in force"] + [f"Figure {n}:" for n in range(1, 15)]


def test_pdf_has_every_caption_and_the_table2_values(built):
    text = " ".join(" ".join(pdf_pages(built / "report.pdf")).split())
    for caption in CAPTIONS:
        assert caption in text, caption
    for row in _points(built):
        assert f"{row['tvms_N_per_m']['computed'] / 1e8:.4f}" in text
    assert len(pdf_pages(built / "report.pdf")) >= 5
    assert "formula audit" not in text.lower()          # developer-facing: in the HTML only


def test_html_has_every_caption_and_formula(built):
    html = (built / "index.html").read_text()
    for caption in CAPTIONS:
        assert caption in html, caption
    assert '<details class="audit">' in html
    from gearfault.document import formulas
    assert html.count('class="formula"') == len(formulas.catalogue()) >= 25


def _stub_render(st, tmp, formats, progress):
    (tmp / "index.html").write_text(f"<p>{st['model.lambda']}</p>")


def test_unchanged_rebuild_is_a_cached_copy(tmp_path, thesis, monkeypatch):
    monkeypatch.setenv("GEARFAULT_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(build, "_render", _stub_render)
    messages = []
    build.build(thesis, tmp_path / "a", progress=messages.append, formats=("html",))
    build.build(thesis, tmp_path / "b", progress=messages.append, formats=("html",))
    assert any(m.startswith("unchanged") for m in messages)
    assert (tmp_path / "a" / "index.html").read_bytes() == (tmp_path / "b" / "index.html").read_bytes()
    changed = thesis.with_overrides([("model.lambda", 0.95)])
    assert (tmp_path / "a" / ".gearfault-report").is_file()
    messages.clear()
    build.build(changed, tmp_path / "c", progress=messages.append, formats=("html",))
    assert not any(m.startswith("unchanged") for m in messages)


def test_report_cache_key_hashes_what_the_report_is_made_of(thesis, monkeypatch):
    """The key covers the report's layers (templates, engine code, embedded studies) and not the
    CLI, the API or the sweep, so editing a sweep does not throw away built reports; a changed
    template byte changes it."""
    package = Path(build.__file__).resolve().parent.parent
    names = {p.relative_to(package).as_posix() for p in build.report_sources()}
    assert {"__init__.py", "document/templates/report.html.j2", "engine/studies/thesis.toml",
            "engine/tvms.py", "analysis/ladder.py", "finite_elements/outline.py"} <= names
    assert not {n for n in names if n.startswith(("sweep/", "cli.py", "api.py", "__main__.py"))}
    key = build.cache_key(thesis, ("html",))
    template = package / "document" / "templates" / "report.html.j2"
    read = Path.read_bytes
    monkeypatch.setattr(Path, "read_bytes", lambda self: read(self) + (b" " if self == template else b""))
    assert build.cache_key(thesis, ("html",)) != key


def test_cached_rebuild_imports_nothing_heavy(built, tmp_path):
    """A cached rebuild is found before matplotlib, jinja2, WeasyPrint or numpy's users run."""
    import os
    import subprocess
    import sys
    code = f"""
import shutil, sys, time
from gearfault.document import build
from gearfault.engine import study
st = study.load("thesis")
cached = build._report_cache(build.cache_key(st, build.FORMATS))
shutil.copytree({str(built)!r}, cached)
t = time.perf_counter()
build.build(st, {str(tmp_path / "out")!r}, progress=lambda m: None)
print(time.perf_counter() - t, [m for m in ("matplotlib", "jinja2", "weasyprint", "ziamath") if m in sys.modules])
"""
    from gearfault import generated
    cache = tmp_path / "cache"                 # a report cache of its own beside the compiled code
    cache.mkdir()
    for entry in generated.cache_root().iterdir():
        if entry.name != "reports":
            (cache / entry.name).symlink_to(entry)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "GEARFAULT_CACHE": str(cache)})
    assert done.returncode == 0, done.stderr
    seconds, heavy = done.stdout.split(maxsplit=1)
    assert heavy.strip() == "[]"
    assert float(seconds) < 2.0
    assert (tmp_path / "out" / "report.pdf").read_bytes() == (built / "report.pdf").read_bytes()


def test_bad_format_fails_before_any_work(tmp_path, thesis):
    with pytest.raises(ValueError, match="--format"):
        build.build(thesis, tmp_path / "x", progress=lambda m: None, formats=("docx",))
    assert not (tmp_path / "x").exists()


def _browser():
    import shutil
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.skipif(_browser() is None, reason="no headless browser: install Debian's chromium "
                    "(apt-get install chromium) to render the report in a real browser")
def test_report_renders_in_a_headless_browser(built, tmp_path):
    import subprocess
    shot = tmp_path / "shot.png"
    subprocess.run([_browser(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                    "--disable-background-networking", "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}", "--window-size=1000,1400",
                    (built / "index.html").as_uri()], capture_output=True, timeout=120, check=True)
    from matplotlib.image import imread
    img = imread(shot)
    assert img.shape[0] > 1000 and img.shape[1] > 900
    ink = (img[..., :3].mean(axis=2) < 0.5).mean()
    assert 0.01 < ink < 0.5          # text and figures, not a blank or black page


def test_table2_has_the_fem_column_or_says_how_to_get_it(built):
    from gearfault import finite_elements as fem
    html = (built / "index.html").read_text()
    rows = _points(built)
    if not fem.available():
        assert fem.INSTALL_HINT.split(":")[0] in html and "fem_N_per_m" not in rows[0]
        return
    assert "2-D FEM, this toolkit" in html and "Thesis, Table 2, 3-D COMSOL FEM" in html
    for row in rows:
        assert f"{row['fem_N_per_m'] / 1e8:.3f}" in html
        assert row["fem_band_N_per_m"][0] < row["fem_band_N_per_m"][1]
        assert abs(row["fem_vs_references"][0]["deviation_percent"]) < 20.0     # 2-D against the thesis's 3-D COMSOL
    assert "tooth compliance along the active profile" in html


#: A pair of our own (30/25 teeth, the larger member as pinion, m = 2 mm): only the pair keys.
OWN_PAIR = """
[pinion]
teeth = 30
hub_bore_radius_mm = 10.0
[gear]
teeth = 25
hub_bore_radius_mm = 9.0
[pair]
module_mm = 2.0
pressure_angle_deg = 20.0
face_width_mm = 20.0
[material]
youngs_modulus_Pa = 2.1e11
poisson_ratio = 0.3
[load]
driving_torque_Nm = 50.0
"""


@pytest.fixture(scope="module")
def own_report(tmp_path_factory):
    from gearfault.engine.study import Study
    out = tmp_path_factory.mktemp("own") / "report"
    build.build(Study.from_text(OWN_PAIR, "own 30/25"), out, progress=lambda m: None, use_cache=False)
    return out


def _text(html):
    import html as html_mod
    html = re.sub(r"<svg.*?</svg>", "", html, flags=re.S)
    return " ".join(html_mod.unescape(re.sub(r"<[^>]+>", " ", html)).split())


def test_a_report_for_another_pair_speaks_of_that_pair_only(own_report):
    """No thesis number or wording in the report of another pair: its prose and tables come
    from its own study; with no reference values there are no reference columns."""
    text = _text((own_report / "index.html").read_text())
    text = text[:text.rindex("Works the formulas, the model options")]      # the reference list cites the literature
    # the thesis's healthy minimum as the prose wrote it (a bare "2.16" is also this pair's dynamic factor)
    for needle in ("2.16×10⁸", "2.16 ×10⁸", "30.06", "419.8", "5.32", "0.06 µm", "50.53", "1857", "1.94°", "5.24", "48T", "19T",
                   "Thesis", "thesis", "calibrated", "Reference values", "reference study", "Dev. (%)", "0.949",
                   "What differs", "†", "‡", "Verdict"):
        assert needle not in text, needle
    for needle in ("30 and 25 teeth", "The pinion (30 teeth) drives", "model.lambda 1 (classical", "The faulty pinion",
                   "Summary of the results", "The healthy pair's mesh stiffness varies between"):
        assert needle in text, needle
    points = _points(own_report)
    assert [p["double_contact"] for p in points] == [True, False]      # zone midpoints of its own zones
    tables = json.loads((own_report / "fault_tables.json").read_text())
    assert [round(r["crack_percent"]) for r in tables["crack"]["rows"]] == [10, 30, 50, 70]


def test_another_pairs_pdf_summarises_its_own_results_without_thesis_wording(own_report):
    """The PDF of a study without references: a summary of its own results where the verdict
    stands, a reference list of the works its options cite, and no thesis wording, fit marker or
    reference study anywhere (the formula appendix included)."""
    pages = [" ".join(p.split()) for p in pdf_pages(own_report / "report.pdf")]
    text = " ".join(pages)
    first = next(i for i, p in enumerate(pages) if "Summary of the results The study carries no reference values" in p)
    assert first < next(i for i, p in enumerate(pages) if "1 The healthy pair: time-varying mesh stiffness The pair" in p)
    assert "Works the formulas, the model options and the study keys cite" in text
    assert "Contribution of gear body to tooth deflections" in text           # Sainsot et al., the foundation term
    # the formulas' thesis is cited as [T], identified once in the reference list
    text, n = re.subn(r"\[T\] A thesis on the time-varying mesh stiffness.*?not known to this toolkit\.", "", text)
    assert n == 1 and "[T] §4.1" in text
    for needle in ("Thesis", "thesis", "†", "‡", "The reference study", "Verdict", "Table 2's", "Tables 3–4", "19T", "48T"):
        assert needle not in text, needle


def test_another_pairs_pdf_is_typeset_full_and_concluded(own_report, tmp_path):
    """The other pair's PDF: no ASCII stand-in, no page less than half used but before a major
    section, and conclusions of its own (no verdict)."""
    import shutil

    from test_report_pages import ascii_stand_ins, underused_pages
    pages = [" ".join(p.split()) for p in pdf_pages(own_report / "report.pdf")]
    assert ascii_stand_ins(pages) == []
    if shutil.which("pdftoppm"):
        assert underused_pages(own_report, pages, tmp_path) == []
    text = " ".join(pages)
    conclusions = text[text.index("Drawn by the report from the study's own results"):text.index("Works the formulas")]
    assert "The healthy pair's mesh stiffness varies between" in conclusions and "Against the reference values" not in conclusions
