"""Parameter synthesis on models whose safe region is known by construction."""

from __future__ import annotations

import json

import pytest

from tafsm.dsl import NetworkBuilder
from tafsm.missions import get_model
from tafsm.runtime import replay
from verification import certificates
from verification.evidence import TraceStep
from verification.smt import SynthResult, synth
from verification.smt.engine import SMTUsageError


def _check_evidence(res: SynthResult, net):
    for eid, ev in res.evidence.items():
        if ev["kind"] == "counterexample":
            steps = [TraceStep.from_json(s) for s in ev["trace"]]
            assert replay(net, ev["params"], steps).ok, eid
        else:
            cert = ev["certificate"]
            chk = certificates.recheck(net, cert, param_ranges={
                k: tuple(v) for k, v in cert["param_ranges"].items()})
            assert chk.ok, eid


def test_single_bound_interval(make_timer):
    net = make_timer(40, name="window")
    res = synth(net, "A[] !P.Bad", ["T"], time_limit=60)
    assert res.intervals == [[1, 40]] and res.complete
    (o,) = res.outside
    assert o["below"] is None and o["above"]["value"] == 41 and o["above"]["status"] == "violated"
    ev = res.evidence[o["above"]["evidence"]]
    assert ev["params"]["T"] == 41
    assert res.holds_at({"T": 40}) is True and res.holds_at({"T": 41}) is False
    assert res.holds_at({"T": 100}) is False
    _check_evidence(res, net)


def test_union_of_intervals(make_timer):
    net = make_timer(40, 60, name="window")  # unsafe exactly for T in [41, 60]
    res = synth(net, "A[] !P.Bad", ["T"], time_limit=90)
    assert res.intervals == [[1, 40], [61, 100]] and res.complete
    lo, hi = res.outside
    assert lo["above"]["value"] == 41 and hi["below"]["value"] == 60
    assert res.unsafe and res.unsafe[0]["box"] == [[41, 60]]
    _check_evidence(res, net)


def test_serialisation_and_digest(make_timer):
    net = make_timer(40, name="window")
    a = synth(net, "A[] !P.Bad", ["T"], time_limit=60)
    b = synth(net, "A[] !P.Bad", ["T"], time_limit=60)
    doc = json.loads(a.dumps())
    assert doc["format"] == "tafsm-synth/1" and doc["model_sha256"] == net.sha256()
    assert doc["parameters"] == ["T"] and doc["intervals"] == [[1, 40]]
    assert doc["digest"] == a.digest == b.digest  # deterministic, citeable
    assert "P.Bad" in str(a) and "[1, 40]" in str(a)


def test_vtxo_transient_duration():
    net = get_model("vtxo")
    res = synth(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", ["u2"], time_limit=60)
    assert res.intervals == [[8, 72]] and res.outside[0]["below"] is None
    assert res.universal == {"u1": [10, 600], "u4": [10, 600]}
    paper = synth(get_model("vtxo-paper"), "A[] (Mission.Transient imply Mission.t2 <= u2)",
                  ["u2"], time_limit=60)
    assert paper.intervals == [] and paper.complete and paper.unsafe[0]["box"] == [[8, 72]]
    _check_evidence(paper, get_model("vtxo-paper"))


def test_two_parameters():
    net = NetworkBuilder("twoparam")
    T = net.parameter("T", 1, 60, default=10)
    U = net.parameter("U", 1, 30, default=10)
    t = net.template("W")
    x = t.clock("x")
    y = t.clock("y")
    t.location("A", invariant=x <= T, initial=True)
    t.location("B", invariant=y <= U)
    t.location("Bad")
    t.location("Done")
    t.edge("A", "B", guard=x >= T, reset=[y], name="ab")
    t.edge("A", "Bad", guard=x > 40, name="badT")
    t.edge("B", "Bad", guard=y > 20, name="badU")
    t.edge("B", "Done", guard=y >= U, name="done")
    net.process("P", t)
    m = net.build()
    res = synth(m, "A[] !P.Bad", ["T", "U"], time_limit=120)
    assert res.complete
    for tv, uv in [(40, 20), (1, 1), (30, 15), (41, 20), (40, 21), (60, 30)]:
        assert res.holds_at({"T": tv, "U": uv}) is (tv <= 40 and uv <= 20), (tv, uv)
    _check_evidence(res, m)


def test_synth_whole_catalogue_and_errors():
    net = get_model("vtxo")
    out = synth(net, None, ["u2"], {"u1": 60, "u4": 120}, time_limit=60)
    assert isinstance(out, list) and len(out) == 8  # the A[] queries of the catalogue
    assert all(r.intervals == [[8, 72]] for r in out)
    with pytest.raises(SMTUsageError, match="safety"):
        synth(net, "E<> Mission.End", ["u2"])
    with pytest.raises(SMTUsageError, match="one or two"):
        synth(net, "A[] true", [])
    with pytest.raises(SMTUsageError, match="unknown parameter 'zzz'"):
        synth(net, "A[] true", ["zzz"])
    from tafsm.errors import ModelError

    assert issubclass(SMTUsageError, ModelError)  # the CLI turns it into exit 2
