"""The verdict and its inputs: fitted/selected reference data and citations validated, deviations
that mean something (percentage points, like with like, nothing relative against 0), fitted
values left out of every statistic, the reference list from the keys in force."""
import pytest

from gearfault.analysis import differences, fault_tables
from gearfault.document import bibliography
from gearfault.engine import references, study as study_mod
from gearfault.engine.keys import StudyError


def _refs(**extra):
    return references.parse([{"quantity": "tvms_N_per_m", "angle_deg": 1.0, "value": 2e8, "source": "X, Table 2", **extra}])


def test_fitted_and_selected_name_study_keys():
    r, = _refs(fitted=["model.lambda"], selected=["model.hertz"])
    assert r.fitted == ("model.lambda",) and r.selected == ("model.hertz",)
    for bad in (["model.lambdaa"], "model.lambda", [3]):
        with pytest.raises(StudyError, match=r"reference\[0\]\.fitted"):
            _refs(fitted=bad)


def test_citation_needs_a_name_and_a_description():
    c, = references.parse_citations([{"name": "Thesis", "description": "a thesis on gears"}])
    assert c["authors"] == "" and c["name"] == "Thesis"
    with pytest.raises(StudyError, match=r"citation\[0\]\.description"):
        references.parse_citations([{"name": "Thesis"}])
    with pytest.raises(StudyError, match=r"citation\[0\]\.doi"):
        references.parse_citations([{"name": "T", "description": "d", "doi": "x"}])


def test_deviation_kinds():
    """A percentage against a percentage in points; nothing relative against 0."""
    assert references.deviation(3.9, 6.94, "%") == {"kind": "points", "deviation": pytest.approx(-3.04),
                                                   "deviation_percent": None, "difference": pytest.approx(-3.04)}
    zero = references.deviation(1.0, 0.0, "m")
    assert zero["kind"] == "absolute" and zero["deviation"] is None and zero["difference"] == 1.0
    assert references.deviation(2.2, 2.0, "N/m")["deviation_percent"] == pytest.approx(10.0)


def test_healthy_row_compares_the_value_at_the_named_angle(thesis):
    """Tables 3-4's healthy reference is the P value: compared with the computed P value, not
    with the (lower) passage minimum."""
    cell = fault_tables.crack_table(thesis)["healthy"]["min_tvms_N_per_m"]
    r, = cell["references"]
    at_p = [p for p in fault_tables.healthy_points(thesis) if abs(p["angle_deg"] - 5.24) < 1e-9][0]
    assert r["compared_with"]["value"] == pytest.approx(at_p["tvms_N_per_m"]["computed"])
    assert cell["computed"] < r["compared_with"]["value"]
    assert r["deviation_percent"] == pytest.approx(100 * (at_p["tvms_N_per_m"]["computed"] / 2.16e8 - 1))


def _cell(dev, fitted=(), selected=(), source="Doc, Table 3", kind="relative"):
    return {"references": [{"source": source, "value": 1.0, "kind": kind, "deviation": dev,
                            "deviation_percent": dev if kind == "relative" else None,
                            "fitted": list(fitted), "selected": list(selected)}]}


def test_verdict_thresholds_and_fitted_values_left_out():
    notes = [{"text": "Table 3 has a reason.", "source": ""}, {"text": "Table 4 other.", "source": ""}]
    cells = [("a", "q", _cell(1.0)), ("b", "q", _cell(-4.0, selected=["model.hertz"])),
             ("c", "q", _cell(60.0, fitted=["model.lambda"]))]
    v, = differences.verdicts(cells, notes)
    assert v["verdict"] == "reproduced" and v["fitted"] == 1       # the fitted 60 % does not count
    assert v["kinds"]["relative"]["median_abs"] == pytest.approx(2.5)
    assert v["kinds"]["relative"]["selected"] == 1
    assert [n["text"] for n in v["reasons"]] == ["Table 3 has a reason."]
    assert v["label"] == "Doc, Table 3"
    cells.append(("d", "q", _cell(9.0)))
    assert differences.verdicts(cells, notes)[0]["verdict"] == "partly reproduced"
    cells += [("e", "q", _cell(40.0)), ("f", "q", _cell(50.0)), ("g", "q", _cell(-30.0, kind="points", source="Doc, Table 3"))]
    assert differences.verdicts(cells, notes)[0]["verdict"] == "not reproduced"
    only = differences.verdicts([("c", "q", _cell(60.0, fitted=["model.lambda"]))], notes)[0]
    assert only["verdict"] == "fitted only"
    group, = differences.summary([("c", "q", _cell(60.0, fitted=["model.lambda"]))])["groups"]
    assert group["count"] == 0 and group["fitted"] == 1


def test_explanations_reach_the_verdict_by_source():
    ex = [{"text": "Computed: the FEMs differ.", "source": "", "sources": ["Doc, Table 2, FEM"]}]
    v, = differences.verdicts([("a", "q", _cell(20.0, source="Doc, Table 2, FEM"))], [], ex)
    assert v["reasons"] == ex and v["verdict"] == "not reproduced"


def test_the_thesis_marks_its_fits(thesis):
    fitted = {(r.source, r.label or r.quantity): r.fitted for r in thesis.references if r.fitted}
    assert fitted == {("Thesis, Table 2, proposed method", "Q"): ("model.lambda",),
                      ("Thesis, Table 7", "max_displacement_m"): ("dynamics.mesh_damping_ratio",)}


def test_reference_list_from_the_keys_in_force(thesis):
    works = bibliography.reference_list(thesis)["works"]
    titles = [w["title"] for w in works]
    assert "Contribution of gear body to tooth deflections — a new bidimensional analytical formula" in titles
    assert all(w["authors"] and w["year"] for w in works)
    # the friction key's sources are cited only once friction is switched on
    assert not any(w["authors"].startswith("M. Vaishya") for w in works)
    on = thesis.with_overrides(["dynamics.friction=constant"])
    assert any(w["authors"].startswith("M. Vaishya") for w in bibliography.reference_list(on)["works"])


def test_every_cited_source_text_is_in_the_list():
    """A key source naming an author and year that WORKS lacks would silently drop from the list."""
    import re
    from gearfault.engine.keys import KEYS
    for name, key in KEYS.items():
        for part in key.source.split(";"):
            name = r"[A-ZÖ][a-zäöüé]+"
            for m in re.finditer(rf"\b({name})(?: et al\.|(?:, {name})*(?: & {name})?) ((?:19|20)\d\d)\b", part):
                assert any(bibliography._cites(w, f"{m.group(1)} {m.group(2)}") for w in bibliography.WORKS), (name, part)


def test_each_work_is_listed_once():
    """One WORKS entry per key and per title: a work added twice would be listed twice."""
    from gearfault.document.bibliography import WORKS
    keys = [w[0] for w in WORKS]
    titles = [w[3] for w in WORKS if w[3]]
    assert len(set(keys)) == len(keys) and len(set(titles)) == len(titles)
