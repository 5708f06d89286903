"""The HTML report in a real browser: headless Chromium loads ``report.html`` from the audit
folder, and the rendered DOM is checked (every result row present, every requirement of the
catalogue in the matrix, no broken image, no console error or warning, no network access)."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from .chromium import Browser, find_chromium

CHROMIUM = find_chromium()
FIGURE = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "figures", "audit",
                      "report-vtxo.png")


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (Debian: apt-get install "
                    "-y chromium); the report is then tested without a browser only")
def test_report_renders_in_chromium(vtxo_audit, tmp_path):
    with open(os.path.join(vtxo_audit, "evidence.json"), encoding="utf-8") as fh:
        ev = json.load(fh)
    with Browser(CHROMIUM) as b:
        b.load("file://" + os.path.join(vtxo_audit, "report.html"))
        rows = b.eval("Array.from(document.querySelectorAll('#matrix tr.req-row'))"
                      ".map(r => [r.dataset.result, r.dataset.requirement, "
                      "r.querySelector('.st').textContent])")
        images = b.eval("Array.from(document.images).map(i => [i.id, i.complete, "
                        "i.naturalWidth, i.naturalHeight])")
        svgs = b.eval("Array.from(document.querySelectorAll('svg.automaton')).map(s => "
                      "[s.dataset.template, s.querySelectorAll('circle.location').length, "
                      "s.querySelectorAll('polyline.edge').length, "
                      "s.getBoundingClientRect().width])")
        external = b.eval("Array.from(document.querySelectorAll('[src],[href]')).map(e => "
                          "e.getAttribute('src') || e.getAttribute('href'))"
                          ".filter(u => !u.startsWith('data:') && !u.startsWith('#'))")
        traces = b.eval("document.querySelectorAll('details.trace').length")
        elements = b.eval("document.querySelectorAll('#element-table tr.element-row').length")
        resources = b.eval("performance.getEntriesByType('resource').map(r => r.name)")
        shot = str(tmp_path / "report.png")
        b.screenshot(shot)
        problems = b.problems()
    assert problems == []
    assert [r[0] for r in rows] == [e["id"] for e in ev["results"]]
    assert {r[1] for r in rows} == {q["id"] for q in ev["requirements"]}
    for (rid, _req, badge), e in zip(rows, ev["results"]):
        assert badge.startswith(e["status"]), rid
    assert images and all(ok and w > 0 and h > 0 for _id, ok, w, h in images), images
    from tafsm.missions import get_model

    t = get_model("vtxo").templates[0]
    assert svgs == [[t.name, len(t.locations), len(t.edges), svgs[0][3]]] and svgs[0][3] > 100
    assert external == [] and resources == []
    assert traces == sum(1 for e in ev["results"] if e["trace"] is not None)
    assert elements == len(ev["elements"])
    with open(shot, "rb") as fh:
        png = fh.read()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    if os.environ.get("TAFSM_UPDATE_FIGURES") == "1":
        shutil.copyfile(shot, FIGURE)


def test_report_is_self_contained_text(vtxo_audit):
    """Without a browser: no script, no external reference, one row per result."""
    with open(os.path.join(vtxo_audit, "report.html"), encoding="utf-8") as fh:
        page = fh.read()
    with open(os.path.join(vtxo_audit, "evidence.json"), encoding="utf-8") as fh:
        ev = json.load(fh)
    assert "<script" not in page.lower()
    for bad in ("src=\"http", "href=\"http", "src='http", "href='http", "@import", "url(http"):
        assert bad not in page
    assert page.count("class='req-row'") == len(ev["results"])
    for e in ev["results"]:
        assert f"data-result='{e['id']}'" in page
