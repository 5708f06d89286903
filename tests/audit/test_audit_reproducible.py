"""The audit's evidence is a function of the inputs: the same bytes from a second run with a
different worker count; no timings and no absolute paths inside."""

from __future__ import annotations

import json
import os

from verification.audit.build import build_audit
from verification.audit.canon import parse_manifest, sha256_file


def _read(d: str, name: str) -> bytes:
    with open(os.path.join(d, name), "rb") as fh:
        return fh.read()


def test_second_run_with_two_workers_is_byte_identical(vtxo_audit, tmp_path):
    other = str(tmp_path / "vtxo-2")
    build_audit("vtxo", other, workers=2)
    for name in ("evidence.json", "MANIFEST", "report.html"):
        assert _read(vtxo_audit, name) == _read(other, name), f"{name} differs between runs"
    run1 = json.loads(_read(vtxo_audit, "run.json"))
    run2 = json.loads(_read(other, "run.json"))
    assert (run1["workers"], run2["workers"]) == (1, 2)
    assert run1["evidence_sha256"] == run2["evidence_sha256"]
    # every file of both folders is listed, with the same hashes
    m1 = parse_manifest(_read(vtxo_audit, "MANIFEST").decode())
    for rel, h in m1.items():
        assert sha256_file(os.path.join(other, *rel.split("/"))) == h


def test_evidence_has_no_timings_and_no_absolute_paths(vtxo_audit):
    text = _read(vtxo_audit, "evidence.json").decode()
    ev = json.loads(text)
    bad_keys: list[str] = []

    def walk(x, path=""):
        if isinstance(x, dict):
            for k, v in x.items():
                if any(w in k for w in ("seconds", "peak_mib", "time_s", "elapsed")):
                    bad_keys.append(path + "/" + k)
                walk(v, path + "/" + k)
        elif isinstance(x, list):
            for i, v in enumerate(x):
                walk(v, f"{path}[{i}]")

    walk(ev)
    assert bad_keys == []
    for root in (os.getcwd(), os.path.dirname(vtxo_audit), os.path.expanduser("~")):
        assert root not in text
    # canonical form: sorted keys, two-space indent, final newline
    assert text == json.dumps(ev, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
    run = json.loads(_read(vtxo_audit, "run.json"))
    assert run["seconds"]["total"] > 0 and run["environment"]["packages"]["z3-solver"]


def test_evidence_content(vtxo_audit):
    ev = json.loads(_read(vtxo_audit, "evidence.json"))
    from tafsm.missions import get_model

    net = get_model("vtxo")
    assert ev["model_sha256"] == net.sha256()
    ids = [e["id"] for e in ev["results"]]
    # every catalogue requirement with both engines, every safety one again over the ranges
    assert [q.id for q in net.queries] == [r["id"] for r in ev["requirements"]]
    assert all(q.id in ids for q in net.queries)
    assert "VTXO-S2@ranges" in ids and ev["summary"]["all_as_expected"]
    by = {e["id"]: e for e in ev["results"]}
    s2 = by["VTXO-S2"]
    assert s2["engine"] == "both" and s2["status"] == "PROVED"
    assert set(s2["proofs"]["smt"]) == {"initiation", "consecution", "safety"}
    assert s2["elements"] == ["Mission.Transient", "Mission.t2", "u2"]
    # model elements carry the Python source line and the line in the exported XML
    el = ev["elements"]["Mission.k04"]
    src = el["source"]
    assert src["file"] == "tafsm/missions/vtxo.py"
    with open(os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
            os.path.abspath(__file__)))), src["file"]), encoding="utf-8") as fh:
        assert '"k04"' in fh.read().splitlines()[src["line"] - 1]
    xml = _read(vtxo_audit, el["export"]["file"]).decode().splitlines()
    assert "transition" in xml[el["export"]["line"] - 1]
    witness = by["VTXO-R-End"]
    assert witness["trace"] and witness["replayed"] is True
    assert os.path.isfile(os.path.join(vtxo_audit, witness["trace_file"]))
    syn = {s["id"]: s for s in ev["synthesis"]}
    assert syn["VTXO-S2.synth.u2"]["result"]["intervals"] == [[8, 72]]
    for f in ("model/vtxo.xml", "model/vtxo.q", "model/vtxo.tck",
              "source/tafsm/missions/vtxo.py", "source/tafsm/missions/catalogue.py"):
        assert os.path.isfile(os.path.join(vtxo_audit, f)), f
