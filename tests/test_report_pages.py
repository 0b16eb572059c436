"""The thesis report as pages: every table fits (its last column header is in the PDF text,
every page's ink lies inside its margins), a title page and contents, and a quiet build (no
warning that the toolkit's own output causes). Uses the session's one build (test_report)."""
import re
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from test_report import pdf_pages, thesis_report

A4_MM = (210.0, 297.0)
MARGINS_MM = {"left": 15.0, "right": 15.0, "top": 18.0, "bottom": 20.0}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return thesis_report(tmp_path_factory)


@pytest.fixture(scope="module")
def pdf_text(report):
    return [" ".join(page.split()) for page in pdf_pages(report[0] / "report.pdf")]


class _LastHeaders(HTMLParser):
    """The text of the last header cell of every table's last header row."""

    def __init__(self):
        super().__init__()
        self.tables, self.cell, self.row = [], None, []

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append(None)
        elif tag == "tr":
            self.row = []
        elif tag == "th":
            self.cell = []

    def handle_endtag(self, tag):
        if tag == "th":
            self.row.append("".join(self.cell))
            self.cell = None
        elif tag == "tr" and self.row:
            self.tables[-1] = self.row[-1]

    def handle_data(self, data):
        if self.cell is not None:
            self.cell.append(data)


def test_every_table_ends_with_its_last_column_in_the_pdf(report, pdf_text):
    parser = _LastHeaders()
    # the formula audit is in the HTML only (a closed <details>), not in the PDF
    parser.feed(re.sub(r'<details class="audit">.*?</details>', "", (report[0] / "index.html").read_text(), flags=re.S))
    headers = [" ".join(h.split()) for h in parser.tables if h]
    assert len(headers) >= 15
    text = " ".join(pdf_text)
    for header in headers:
        for word in header.split():       # a header may wrap over lines, between other cells' lines
            assert word in text, (header, word)


def test_every_page_keeps_its_ink_inside_the_margins(report, tmp_path):
    if not shutil.which("pdftoppm"):
        pytest.skip("pdftoppm (poppler-utils) is needed to render the pages: apt-get install poppler-utils")
    subprocess.run(["pdftoppm", "-r", "40", "-gray", str(report[0] / "report.pdf"), str(tmp_path / "p")], check=True)
    from matplotlib.image import imread
    pages = sorted(tmp_path.glob("p-*.pgm"))
    assert len(pages) >= 15
    for path in pages:
        ink = imread(path) < 160                      # 8-bit grey: dark pixels
        h, w = ink.shape
        px = lambda mm, size, along: int(mm / A4_MM[along] * size)
        slack = 2.0                                   # mm: antialiasing at the margin line
        left, right = px(MARGINS_MM["left"] - slack, w, 0), w - px(MARGINS_MM["right"] - slack, w, 0)
        top, bottom = px(MARGINS_MM["top"] - slack, h, 1), h - px(MARGINS_MM["bottom"] - slack, h, 1)
        outside = ink.copy()
        outside[top:bottom, left:right] = False
        centre = slice(int(0.4 * w), int(0.6 * w))    # the page number in the bottom margin
        outside[bottom:, centre] = False
        assert not outside.any(), f"{path.name}: ink outside the margins at {np.argwhere(outside)[:3].tolist()}"


def test_title_page_and_contents(pdf_text, report):
    title, contents = pdf_text[0], pdf_text[1]
    import gearfault
    from gearfault import generated
    for needle in ("Spur-gear mesh stiffness and fault dynamics", "thesis", f"gearfault {gearfault.__version__}",
                   generated.SOURCE_HASH[:16], "19 and 48 teeth", "the gear drives with 30.06 N·m",
                   "values the model was fitted to are marked †"):
        assert needle in title, needle
    assert "model.hertz" not in title                 # sentences, not configuration
    assert re.search(r"Built \d{4}-\d\d-\d\d", title)
    assert "Contents" in contents
    for section in ("Verdict", "1 The healthy pair", "2.1 The fault geometry", "3.2 Time histories", "4 What differs",
                    "References", "Appendix"):
        assert re.search(re.escape(section) + r"[^\d]*\d+", contents), section
    assert "Figure 14:" in contents and "Table 10:" in contents          # the lists of figures and tables


def test_no_page_ends_with_a_heading(report, pdf_text):
    html = (report[0] / "index.html").read_text()
    headings = [" ".join(re.sub(r"<[^>]+>", "", h).split()) for h in re.findall(r"<h[23][^>]*>(.*?)</h[23]>", html)]
    assert len(headings) >= 8
    for number, page in enumerate(pdf_text, start=1):
        body = re.sub(rf"\b{number} / \d+\b", "", page).strip()
        assert not any(body.endswith(h) for h in headings), (number, body[-80:])


#: Notices of the platform, not of the toolkit's output: WeasyPrint's note that a system library
#: (libharfbuzz-subset) is missing where the distribution ships it separately.
PLATFORM = ("HarfBuzz-Subset will be required by future versions of WeasyPrint", "instead of HarfBuzz-Subset for font")


def test_the_build_is_quiet(report):
    """Nothing but the study's own modelling warning (the Sainsot fit extrapolated for the 19T)
    and notices about the platform's libraries."""
    messages = [m for m in report[1] if "Sainsot fillet-foundation fit extrapolated" not in m
                and not any(p in m for p in PLATFORM)]
    assert messages == []


def test_verdict_fit_markers_and_reference_list(pdf_text):
    """The verdict comes first after the contents, one row per thesis table with a verdict; the
    fitted Q of Table 2 and healthy displacement of Table 7 carry † with the footnote; the
    reference list names the reference study by its content and cites the foundation term."""
    from gearfault.analysis import differences
    verdict = next(i for i, p in enumerate(pdf_text) if "Verdict per table of reference values" in p)
    healthy = next(i for i, p in enumerate(pdf_text) if "1 The healthy pair: time-varying mesh stiffness The pair" in p)
    assert 1 <= verdict < healthy
    text = " ".join(pdf_text)
    words = "|".join(differences.VERDICTS)
    for n in (2, 3, 4, 5, 7, 8, 9, 10):
        assert re.search(rf"Thesis, Table {n} ({words})", text), n
    assert "3.65†‡" in text and "0.06†‡" in text
    assert "† model.lambda: fitted to this value" in text and "† dynamics.mesh_damping_ratio: fitted to this value" in text
    assert "The reference study" in text and "crack–pitting compound faults" in text and "not known to this toolkit" in text
    assert "Contribution of gear body to tooth deflections" in text
    assert "Diff. (pp)" in text                       # percentages against percentages in points
    assert not re.search(r"(/work|/tmp|\.\./|\.pdf\b)", text)


def test_no_page_is_less_than_half_used_except_before_a_major_section(report, pdf_text, tmp_path):
    """Page fill: the last inked row of the text area over its height (pdftoppm); a page less
    than half used is the title page, the last page, or one before a major (h2) section."""
    if not shutil.which("pdftoppm"):
        pytest.skip("pdftoppm (poppler-utils) is needed to render the pages: apt-get install poppler-utils")
    assert underused_pages(report[0], pdf_text, tmp_path) == []


def underused_pages(folder, pdf_text, tmp_path):
    """(page, fill, start of the next page) of every page but the first and the last that is
    less than half used (the last inked row of the text area over its height) and not followed
    by a major (h2) section."""
    subprocess.run(["pdftoppm", "-r", "30", "-gray", str(folder / "report.pdf"), str(tmp_path / "f")], check=True)
    from matplotlib.image import imread
    html = (folder / "index.html").read_text()
    majors = [" ".join(re.sub(r"<[^>]+>", "", h).split()) for h in re.findall(r"<h2[^>]*>(.*?)</h2>", html)]
    pages = sorted(tmp_path.glob("f-*.pgm"))
    fill = []
    for path in pages:
        im = imread(path).astype(float)
        im = im / 255 if im.max() > 1 else im
        top, bottom = int(im.shape[0] * MARGINS_MM["top"] / A4_MM[1]), int(im.shape[0] * (1 - MARGINS_MM["bottom"] / A4_MM[1]))
        ink = np.where((im[top:bottom - 8] < 0.8).any(axis=1))[0]        # less the page number's line
        fill.append((ink[-1] + 1) / (bottom - 8 - top) if ink.size else 0.0)
    assert len(fill) == len(pdf_text)
    return [(i + 1, round(f, 2), pdf_text[i + 1][:60]) for i, f in enumerate(fill[1:-1], start=1)
            if f < 0.5 and not any(pdf_text[i + 1].startswith(h) for h in majors)]


#: ASCII stand-ins a typeset page never shows: a one-letter symbol with an underscore subscript
#: ('u_f', 'q_max'; not a key such as fault.crack_rule), a number in C notation ('5.832e-15',
#: '2.068e+11'), 'um' for µm, 'x10' for ×10, a negative zero, a caret power ('F^p').
ASCII_STAND_INS = re.compile(r"(?<![\w.])[A-Za-zα-ωΑ-Ω]_[A-Za-z0-9]{1,5}(?![\w(])|(?<![\w.])\d+(?:\.\d+)?e[+-]?\d+\b"
                             r"|\d um\b|\bx10|(?<![\w.−-])-0(?![\w.])|\w\^\w")


def ascii_stand_ins(pages):
    """(page, stand-in) of every ASCII stand-in in the text of PDF pages."""
    return [(i + 1, m.group(0)) for i, page in enumerate(pages) for m in ASCII_STAND_INS.finditer(page)]


def test_the_pdf_text_has_no_ascii_stand_ins(pdf_text):
    assert ascii_stand_ins(["u_f, q_max, 5.832e-15, 0.06 um, x10, -0 θ_f b F^p"]) == [
        (1, "u_f"), (1, "q_max"), (1, "5.832e-15"), (1, "6 um"), (1, "x10"), (1, "-0"), (1, "θ_f"), (1, "F^p")]    # the check is not blind
    assert ascii_stand_ins(["model.fillet_uf; fault.crack_rule; 1.8×10⁻¹³; -0.5; 0.06 µm"]) == []
    assert ascii_stand_ins(pdf_text) == []
