"""The report build: contents, self-containedness and atomic replacement of the output."""
import json
import re
from html.parser import HTMLParser

import pytest

from report import build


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


@pytest.fixture(scope="module")
def built(tmp_path_factory, thesis):
    out = tmp_path_factory.mktemp("r") / "report"
    build.build(thesis, out, progress=lambda m: None)
    return out


def test_report_has_table2_beside_the_thesis_values(built):
    html = (built / "index.html").read_text()
    assert "Table 2: TVMS at the representative points of the healthy gear" in html
    rows = json.loads((built / "table2.json").read_text())
    for row in rows:
        assert f"{row['computed_N_per_m'] / 1e8:.4f}" in html
        assert abs(row["deviation_pct"]) < 2.0
    assert html.count("<svg") >= 2


def test_html_is_well_formed_and_names_no_external_resource(built):
    checker = _Checker()
    checker.feed((built / "index.html").read_text())
    checker.close()
    assert checker.stack == [] and checker.external == []


def test_failed_build_leaves_the_previous_report_in_place(built, thesis, monkeypatch):
    before = (built / "index.html").read_text()

    def broken(ctx, out):
        (out / "tvms.csv").write_text("partial")
        raise RuntimeError("injected failure")
    monkeypatch.setattr(build, "_write_data", broken)
    with pytest.raises(RuntimeError, match="injected"):
        build.build(thesis, built, progress=lambda m: None)
    assert (built / "index.html").read_text() == before
    assert (built / "tvms.csv").read_text() != "partial"
    assert not [p for p in built.parent.iterdir() if p.name.startswith(".report-")]
