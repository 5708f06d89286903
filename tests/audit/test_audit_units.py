"""Pieces of the audit on their own: canonical JSON, manifests, extension sections, model
elements, proof obligations against the certificate checker, and ``audit diff``."""

from __future__ import annotations

import copy
import json
import os
from fractions import Fraction

import pytest

from verification.audit import canon
from verification.audit.diff import diff_audits, diff_evidence, format_diff
from verification.audit.elements import element_table, query_elements
from verification.audit.sections import SECTION_SCHEMA, SectionError, validate_section


def test_canonical_json_is_order_and_type_stable():
    a = canon.dumps({"b": [Fraction(3, 2), (1, 2)], "a": {"y": 1.5, "x": True}})
    b = canon.dumps({"a": {"x": True, "y": 1.5}, "b": [Fraction(6, 4), [1, 2]]})
    assert a == b and a.endswith("\n")
    with pytest.raises(canon.AuditFormatError):
        canon.dumps({"x": float("nan")})
    with pytest.raises(canon.AuditFormatError):
        canon.dumps({1: "non-string key"})
    with pytest.raises(canon.AuditFormatError):
        canon.dumps({"x": object()})


def test_manifest_round_trip_and_errors(tmp_path):
    p = tmp_path / "f.txt"
    canon.write_atomic(str(p), "hello\n")
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(p).st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0600
    h = canon.sha256_file(str(p))
    text = canon.manifest_text([("f.txt", h)])
    assert canon.parse_manifest(text) == {"f.txt": h}
    for bad, what in [(f"{h} f.txt\n", "line 1"), (f"{h}  /etc/passwd\n", "line 1"),
                      (f"{h}  ../x\n", "line 1"), (text + text, "twice")]:
        with pytest.raises(canon.AuditFormatError, match=what):
            canon.parse_manifest(bad)


def _section(**kw):
    base = {"schema": SECTION_SCHEMA, "id": "nn-certification", "title": "f_theta",
            "kind": "nn-certification", "status": "PROVED", "summary": "bounds",
            "items": [{"id": "NN-1", "claim": "u2 in [8, 72]", "status": "PROVED",
                       "requirement": "VTXO-S2", "elements": ["u2"],
                       "evidence": {"lo": Fraction(1, 3)}}],
            "files": {"bounds.json": "{}\n"}}
    base.update(kw)
    return base


def test_section_schema():
    s = validate_section(_section())
    assert s["items"][0]["evidence"] == {"lo": "1/3"}
    assert s["files"] == ["sections/nn-certification/bounds.json"]
    bad = [({"status": "GREAT"}, "status 'GREAT'"),
           ({"items": [{"id": "a", "claim": "c", "status": "PROVED", "evidence": {"t": 1e999}}]},
            "evidence"),
           ({"items": [{"id": "a", "claim": "c", "status": "PROVED"}] * 2}, "repeated"),
           ({"files": {"../x": ""}}, "relative path"),
           ({"title": 3}, "title must be a string"),
           ({"schema": "v0"}, "schema")]
    for kw, msg in bad:
        with pytest.raises(SectionError, match=msg):
            validate_section(_section(**kw))


def test_sections_reach_evidence_report_and_manifest(tmp_path):
    """An extension section through build_audit (engines off: lint, exports, sections only)."""
    from verification.audit.build import build_audit
    from verification.audit.check import check_audit

    out = str(tmp_path / "a")
    net_queries = 0
    from tafsm.missions import get_model

    net_queries = len(get_model("vtxo").queries)
    ev = build_audit("vtxo", out, catalogue=False, robustness=False, synthesis=False,
                     sections=[_section()])
    assert ev["results"] == [] and len(ev["requirements"]) == net_queries
    assert ev["sections"][0]["id"] == "nn-certification"
    with open(os.path.join(out, "sections", "nn-certification", "bounds.json")) as fh:
        assert fh.read() == "{}\n"
    with open(os.path.join(out, "report.html"), encoding="utf-8") as fh:
        assert "section-nn-certification" in fh.read()
    rep = check_audit(out, solvers=["z3"])
    assert rep.ok, rep.problems
    with pytest.raises(SectionError):
        build_audit("vtxo", out, catalogue=False, sections=[_section(id="Bad")])


def test_elements_name_their_source_lines():
    from tafsm.missions import get_model

    net = get_model("vtxo")
    t = element_table(net)
    assert t["Mission.Science"]["kind"] == "location"
    assert t["DUR"]["kind"] == "constant" and t["accuracy_lost"]["kind"] == "channel"
    assert query_elements(net, "A[] (Mission.Science imply Mission.t3 <= DUR[Mission.obj])",
                          t) == ["DUR", "Mission.Science", "Mission.obj", "Mission.t3"]
    assert query_elements(net, "A[] not deadlock", t) == ["deadlock"]
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for eid in ("Mission.k23", "Mission.Transient", "u4"):
        src = t[eid]["source"]
        with open(os.path.join(root, src["file"]), encoding="utf-8") as fh:
            line = fh.read().splitlines()[src["line"] - 1]
        assert eid.split(".")[-1].replace("k23", '"k23"') in line, (eid, line)


def test_obligations_match_the_certificate_checker():
    """The SMT-LIB obligations are the checker's: same names, same answers, on a real proof."""
    from tafsm.missions import get_model
    from verification import smt
    from verification.audit.proofs import obligations_smtlib, solve_smtlib
    from verification.certificates import recheck

    net = get_model("vtxo")
    r = smt.check(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", {"u1": 60, "u4": 120})
    assert r.status == "PROVED"
    res = recheck(net, r.certificate, None, {"u1": 60, "u4": 120})
    obs = obligations_smtlib(net, r.certificate)
    assert set(obs) == set(res.obligations) and res.ok
    assert all(solve_smtlib(t, s) == "unsat" for t in obs.values() for s in ("z3", "cvc5"))
    assert obligations_smtlib(net, r.certificate) == obs  # a pure function: byte-identical
    broken = dict(r.certificate, invariant=r.certificate["invariant"].split("(assert")[0]
                  + "(assert (= loc.Mission 0))\n")
    answers = {n: solve_smtlib(t, "cvc5") for n, t in obligations_smtlib(net, broken).items()}
    assert answers["consecution"] == "sat"
    assert recheck(net, broken, None, {"u1": 60, "u4": 120}).obligations["consecution"] == "sat"


def test_diff_names_verdicts_evidence_and_elements(vtxo_audit, tmp_path):
    same = diff_audits(vtxo_audit, vtxo_audit)
    assert same["identical_verdicts"] and not same["model"]["changed"]
    assert same["files"] == {"changed": [], "added": [], "removed": []}
    with open(os.path.join(vtxo_audit, "evidence.json"), encoding="utf-8") as fh:
        old = json.load(fh)
    new = copy.deepcopy(old)
    new["model_sha256"] = "f" * 64
    by = {e["id"]: e for e in new["results"]}
    by["VTXO-S2"].update(status="VIOLATED", holds=False, as_expected=False)
    by["VTXO-R-End"]["trace"] = by["VTXO-R-End"]["trace"][:-1]
    new["elements"]["Mission.k23"]["text"] = "Transient -> Science {t2 >= u2 + 1; t3 = 0}"
    del new["elements"]["Mission.k56"]
    new["results"] = [e for e in new["results"] if e["id"] != "VTXO-B2"]
    d = diff_evidence(old, new)
    assert d["model"]["changed"] and not d["identical_verdicts"]
    assert [c["id"] for c in d["verdicts"]["changed"]] == ["VTXO-S2"]
    assert [c["id"] for c in d["verdicts"]["removed"]] == ["VTXO-B2"]
    assert [(c["id"], c["changed"]) for c in d["evidence"]] == [("VTXO-R-End", ["trace"])]
    assert [c["id"] for c in d["elements"]["changed"]] == ["Mission.k23"]
    assert d["elements"]["removed"] == ["Mission.k56"]
    text = format_diff(d)
    assert "verdict VTXO-S2: PROVED -> VIOLATED" in text and "element Mission.k23" in text
    # through the CLI: exit 1 when verdicts differ, 0 when identical
    from tafsm.cli import main

    other = tmp_path / "other"
    other.mkdir()
    (other / "evidence.json").write_text(canon.dumps(new), encoding="utf-8")
    assert main(["audit", "diff", vtxo_audit, vtxo_audit]) == 0
    assert main(["audit", "diff", vtxo_audit, str(other), "--json"]) == 1


def test_nn_certificate_becomes_a_section(tmp_path):
    """A real (tiny) f_θ certification through the CLI adapter: section, files, no timings."""
    import numpy as np

    from tafsm.cli._common import UsageError
    from tafsm.cli.audit import nn_section
    from tafsm.missions import get_model
    from verification.nn.certify import certify
    from verification.nn.network import Layer, ReluNetwork

    w = np.zeros((5, 17))
    w[4, 0] = 4.0  # T = 48 + 4 x0 on the unit box: inside (7, 72]
    net = ReluNetwork([Layer(w, np.array([0.0, 0.0, 1.0, 1.0, 48.0]), False)],
                      pre=[("sub", np.zeros(17)), ("div", np.ones(17))],
                      post=[("mul", np.ones(5)), ("add", np.zeros(5))],
                      output_names=["E_J", "e_deg", "k1", "k2", "T_s"],
                      domain=(-np.ones(17), np.ones(17)))
    res = certify(net, (8, 72), net.domain, str(tmp_path / "nn"), max_boxes=4)
    assert res.status == "PROVED"
    s = validate_section(nn_section(str(tmp_path / "nn"), get_model("vtxo")))
    assert s["status"] == "PROVED" and [i["id"] for i in s["items"]] == ["NN-T", "NN-gains"]
    assert "sections/nn-certification/props/T_high.vnnlib" in s["files"]
    assert "stats" not in json.loads(s["_files"]["certificate.json"])
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something-else"}', encoding="utf-8")
    with pytest.raises(UsageError, match="format"):
        nn_section(str(bad), get_model("vtxo"))


def test_smc_document_becomes_a_section(tmp_path):
    from tafsm.cli._common import UsageError
    from tafsm.cli.audit import smc_section
    from tafsm.missions import get_model

    net = get_model("vtxo")
    doc = {"kind": "smc", "query": "Pr[<= 100](<> Mission.Science)", "estimate": 1.0,
           "interval": [0.4, 1.0], "confidence": 0.95, "runs": 4, "successes": 4,
           "failed_runs": 0, "nonconforming_runs": 0, "model_sha256": net.sha256(),
           "stats": {"seconds": 3.2}, "runs_detail": [{"index": 0, "satisfied": True}]}
    p = tmp_path / "smc.json"
    p.write_text(json.dumps(doc), encoding="utf-8")
    s = validate_section(smc_section([str(p)], net))
    assert s["status"] == "INFO" and "stats" not in s["items"][0]["evidence"]
    doc["nonconforming_runs"] = 1  # a run whose trace the supervisor model refuses
    p.write_text(json.dumps(doc), encoding="utf-8")
    assert smc_section([str(p)], net)["status"] == "FAILED"
    doc["model_sha256"] = "0" * 64
    p.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(UsageError, match="another model"):
        smc_section([str(p)], net)
