"""What the thesis report says: every thesis comparison as reference columns (Table 5 against
both the proposed and the FEM values), the figures drawn from the same runs as the tables,
formulas as a reader writes them with every symbol defined, the interactive figures of the
HTML, and the summary of what differs from the references. Uses the session's one build."""
import json
import re

import pytest

from gearfault.document import figures, formulas
from test_report import pdf_pages, thesis_report


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    return thesis_report(tmp_path_factory)[0]


@pytest.fixture(scope="module")
def html(built):
    return (built / "index.html").read_text()


def test_table5_has_the_proposed_and_the_fem_references(built, html):
    compound = json.loads((built / "fault_tables.json").read_text())["compound"]
    assert len(compound["rows"]) == 12
    for row in compound["rows"]:
        for proposed, fem in zip(row["points"], row["fem_points"]):
            assert [r["source"] for r in proposed["references"]] == ["Thesis, Table 5, proposed method"]
            assert [r["source"] for r in fem["references"]] == ["Thesis, Table 5, 3-D COMSOL FEM"]
            assert abs(fem["references"][0]["deviation_percent"]) < 12.0
    caption = re.search(r'<caption id="tab-5a">Table 5a:.*?</caption>', html, flags=re.S).group(0)
    assert "proposed method" in caption and "3-D COMSOL FEM" in caption
    head = re.sub(r"<[^>]+>", "", re.search(r'<caption id="tab-5a">Table 5a:.*?</thead>', html, flags=re.S).group(0))
    assert head.count("Dev. (%)") == 2 and "Ref. vs FEM ref. (%)" in head


def test_tables3_and_4_have_the_healthy_row_and_the_reduction_column(html):
    for number in (3, 4):
        table = re.search(rf'<caption id="tab-{number}">Table {number}:.*?</table>', html, flags=re.S).group(0)
        table = re.sub(r"<(?!/?t[rd]\b)[^>]+>", "", table)                # the text and the rows
        assert "Reduction vs healthy" in table and ">healthy<" in table
        assert table.count("Dev. (%)") == 1 and table.count("Diff. (pp)") == 1     # the reduction in points


def test_table6_gives_each_correction_and_its_reason(built, html):
    table = re.search(r'<caption id="tab-6">Table 6:.*?</table>', html, flags=re.S).group(0)
    table = re.sub(r'<span class="nw">(.*?)</span>', r"\1", table)          # units kept on one line
    for needle in ("Printed", "Corrected", "Correction and reason", "×10 misprint", "over-", "mesh frequency (Hz)"):
        assert needle in table, needle


def test_tables9_and_10_are_separate_with_deviation_columns(html):
    for number in (9, 10):
        table = re.search(rf'<caption id="tab-{number}">Table {number}:.*?</table>', html, flags=re.S).group(0)
        table = re.sub(r"<(?!/?tr\b)[^>]+>", "", table)                   # the text and the rows
        assert table.count("Diff. (pp)") == 2 and "Kurtosis" in table and "SI " in table
        assert table.count("<tr>") == 13


def test_every_figure_the_issue_names_is_there(html):
    for caption in ("diamonds: this toolkit's 2-D FEM", "the cracks of the ladder", "the three stages of the compound region",
                    "a<sub>p</sub>", "the 8-DOF gear-rotor model", "displacement and acceleration over the record",
                    "at every pitting level", "amplitude spectra", "the lines around 2f<sub>m</sub>",
                    "crest factor, skewness, kurtosis and sideband index"):
        assert caption in html, caption
    assert "moderate pitting and severe pitting over" in html and "Where curves coincide within 0.1\u00a0%" in html and "the staggered markers show each" in html


def test_one_look_per_case():
    style = figures.CaseStyle([0.5, 1.0, 2.0], ["slight", "moderate", "severe"])
    looks = {(mm, lv): (style.colour(mm), figures.LINE_STYLES[lv]) for mm in (0.0, 0.5, 1.0, 2.0)
             for lv in ("none", "slight", "moderate", "severe")}
    assert len(set(looks.values())) == len(looks)
    assert style(1.0, "severe", 300) == style(1.0, "severe", 300)
    assert style(0.0)["color"] == "black"


def test_formulas_read_as_a_reader_writes_them():
    entries = {f["name"]: f["latex"] for f in formulas.catalogue()}
    assert entries["crack ligament on the foundation"].startswith(r"\frac{S^{*}_{f}}{S_{f}} =")
    assert entries["load angle"] == r"\alpha_{1} = \frac{l}{R_{b}} - \alpha_{2}"
    assert r"\frac{1.275 E^{0.9}" in entries["Hertz, thesis"]
    assert r"{1.275 \left(1 - \nu^{2}\right)^{0.9}}" in entries["Hertz, nonlinear"]
    assert r"\text{in double contact}" in entries["lambda correction"]
    assert r"\text{q read as the crack length}" in entries["crack tip offset"]
    assert "8-DOF damping matrix without the mesh" in entries
    for name, latex in entries.items():
        assert not re.search(r"\d\.\d{4,}", latex), name             # 0.08333: a fraction belongs there
        assert "n_{2}" not in latex and "c_{q}" not in latex, name  # option codes, not physics


def test_the_stored_formulas_are_ziamaths_renders_of_the_catalogue():
    """formulas.STORED holds one SVG per catalogue formula and no other (``invoke formulas``
    rewrites them after a derive/ change), and they are ziamath's: the shortest rendered afresh
    here is byte for byte the stored one."""
    entries = formulas.catalogue()
    assert sorted(p.name for p in formulas.STORED.glob("*.svg")) == sorted({f"{formulas.key(e['latex'])}.svg" for e in entries})
    shortest = min(entries, key=lambda e: len(e["latex"]))["latex"]
    assert (formulas.STORED / f"{formulas.key(shortest)}.svg").read_text() == formulas.rendered(shortest)


def test_one_path_keeps_every_glyph_outline_and_everything_else():
    """A formula's glyphs drawn as one path: read back by an XML parser, the merged SVG holds the
    same outlines (subpaths, as a multiset) in its one black path and the same other elements
    (fraction bars, grouped glyphs) with the same attributes."""
    import xml.etree.ElementTree as ET
    from collections import Counter

    svg = "{http://www.w3.org/2000/svg}"
    latex = next(e["latex"] for e in formulas.catalogue() if r"\frac" in e["latex"] and r"\left(" in e["latex"])
    import ziamath
    ziamath.config.svg2 = False
    raw = ziamath.Latex(latex, size=13).svg()

    def parts(text):
        root = ET.fromstring(text)
        glyphs = [c for c in root if c.tag == f"{svg}path" and c.attrib.keys() == {"d", "fill"} and c.get("fill") == "black"]
        outlines = Counter("M" + p.strip() for g in glyphs for p in g.get("d").split("M") if p.strip())
        rest = Counter((el.tag, tuple(sorted(el.attrib.items()))) for el in root.iter() if el not in glyphs)
        return len(glyphs), outlines, rest
    n_raw, outlines_raw, rest_raw = parts(raw)
    n_one, outlines_one, rest_one = parts(formulas.one_path(raw))
    assert n_raw > 10 and n_one == 1
    assert outlines_one == outlines_raw and rest_one == rest_raw


def test_every_symbol_is_defined_once():
    table = formulas.symbols()
    names = [s["html"] for s in table]
    assert len(names) == len(set(names)) >= 60
    for s in table:
        assert s["meaning"], s
    for needle in ("S<sup>*</sup><sub>f</sub>", "λ", "a<sub>p</sub>", "<b>K</b><sub>0</sub>"):
        assert needle in names, needle


def test_html_figures_are_interactive_offline_and_the_pdf_is_not(built, html):
    data = json.loads(re.search(r'<script type="application/json" id="plots">(.*?)</script>', html, flags=re.S).group(1))
    assert len(data["spectrum_displacement"]["series"]) == 13 and data["spectrum_acceleration"]["ylog"]
    assert len(data["passage"]["series"]) == 20
    assert html.count('class="chart" data-plot=') == 3 and "addEventListener(\"wheel\"" in html
    assert not re.search(r"<script[^>]+src=", html)
    text = " ".join(pdf_pages(built / "report.pdf"))
    assert "Interactive:" not in text


def test_what_differs_is_generated_from_the_references_and_notes(html):
    section = html[html.index('<h2 id="differences">'):html.index('<h2 id="bibliography"')]
    assert "Deviations from the reference values, by source" in section
    for source in ("Thesis, Table 2, proposed method", "Thesis, Table 5, 3-D COMSOL FEM", "Thesis, Table 10"):
        assert source in section, source
    verdict = html[html.index('<h2 id="verdict"'):html.index('<h2 id="healthy">')]
    assert "Severe pitting (Table 4) cannot be reproduced" in verdict
    assert verdict.count("Hertz contact: the thesis prints 1.275") == 1        # with Table 2 only
    assert "Hertz contact" not in section


def test_what_a_reader_expects_is_there(html):
    """Issue 24 item 10: load sharing and the static transmission error, a zoom on the faulty
    tooth's passage, sideband markers on the full spectra, RMS/FM4/NA4, generated conclusions."""
    text = re.sub(r"<[^>]+>", "", html)
    for needle in ("load sharing and static transmission error of the healthy pair", "static transmission error δ = F/k", "the faulty tooth's passage: three mesh periods",
                   "open triangles: their sidebands", "Table 10b: condition indicators", "Conclusions"):
        assert needle in text, needle
    conclusions = text[text.index("Drawn by the report from the verdict"):text.index("The reference study")]
    assert "Thesis, Tables 2, 3, 4 and 5: partly reproduced" in conclusions and "not reproduced" in conclusions
    assert "The healthy operating point is stable" in conclusions


def test_load_shares_follow_equal_deflection(thesis):
    """The load-sharing figure's data: pairs in contact share the deflection, so each pair
    carries F k_i / k_m (a closed form, independent of the generated load split) and δ = F / k_m."""
    import numpy as np
    from gearfault.engine import faults, tvms
    theta = np.linspace(0.0, 2 * tvms.zones(thesis)["mesh_period_rad"], 97)
    r = tvms.mesh_stiffness(faults.case(thesis), theta)
    F = thesis.line_of_action_load()
    for pair in ("pair1", "pair2"):
        np.testing.assert_allclose(r[f"{pair}_load"], F * r[f"{pair}_stiffness"] / r["stiffness"], rtol=1e-9, atol=1e-9 * F)
    np.testing.assert_allclose(r["pair1_load"] + r["pair2_load"], F, rtol=1e-9)


def test_round_off_share_separates_a_mesh_periodic_response():
    """FM4/NA4 are shown only where the response has lines off the mesh harmonics."""
    import numpy as np
    from gearfault.document import content
    f_m, n, dt = 960.0, 4096, 1.0 / (960.0 * 64)
    t = np.arange(n) * dt
    periodic = np.sin(2 * np.pi * f_m * t) + 0.3 * np.sin(4 * np.pi * f_m * t)
    f, a = content.signals.spectrum(periodic, dt)
    assert content._off_mesh_share(f, a, f_m) < content.ROUND_OFF
    f, a = content.signals.spectrum(periodic + 1e-3 * np.sin(2 * np.pi * (f_m + 15.0) * t), dt)
    assert content._off_mesh_share(f, a, f_m) > 1e-4


def test_typeset_sets_ascii_stand_ins_and_keeps_units_on_the_line():
    """build.typeset: subscripts, powers, ×10ⁿ and a no-break space before units in the text,
    never in code, scripts or figures, nor in a key such as fault.crack_rule."""
    from gearfault.document.build import typeset
    out = typeset('<p>u_f and q_max, θ_f; b F^p; misses by 1.8e-13; 419.8 N, 3 N/m; fault.crack_rule</p>'
                  '<code>model.fillet_uf u_f</code><script>{"x": 1e-3}</script><svg><text>h_q</text></svg>')
    assert out.startswith("<p>u<sub>f</sub> and q<sub>max</sub>, θ<sub>f</sub>; b F<sup>p</sup>; misses by 1.8×10⁻¹³; "
                          '419.8\u00a0N, 3\u00a0<span class="nw">N/m</span>; fault.crack_rule</p>')
    assert out.endswith('<code>model.fillet_uf u_f</code><script>{"x": 1e-3}</script><svg><text>h_q</text></svg>')


def test_equal_responses_are_found_for_the_note_under_table7():
    from gearfault.document import content
    row = lambda case, d, a: {"case": case, "max_displacement_m": {"computed": d}, "max_acceleration_m_s2": {"computed": a}}
    rows = [row("healthy", 1e-7, 10.0), row("moderate + 2 mm", 2e-7, 20.0), row("severe + 2 mm", 2e-7 * (1 + 1e-12), 20.0),
            row("slight + 2 mm", 2e-7, 21.0)]
    assert content.equal_responses(rows) == [("moderate + 2 mm", "severe + 2 mm")]
