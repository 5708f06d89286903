"""Issue 15, wrong acceptances 1 and 2: forged or partial evidence must not pass.

Certificates are re-checked against the *declared* parameter ranges unless the caller names
others; traces are checked state by state and against the query they claim to witness or
refute.
"""

from __future__ import annotations

import copy
import json

import pytest

from tafsm.errors import ReplayError
from tafsm.missions import get_model
from tafsm.runtime import Supervisor, replay
from verification.certificates import MAX_K, recheck, recheck_trace

VTXO = get_model("vtxo")
# holds for u2 <= 50 only; VTXO declares u2 in [8, 72] (violated at u2 = 72)
Q50 = "A[] (Mission.Transient imply Mission.t2 <= 50)"


@pytest.fixture(scope="module")
def cert50():
    from verification import smt

    r = smt.check(VTXO, Q50, None, param_ranges={"u2": (8, 50)})
    assert r.status == "PROVED" and r.certificate["recheck"]["ok"]
    return r.certificate


def test_a_certificate_for_a_narrower_range_is_refused_by_default(cert50):
    res = recheck(VTXO, cert50)
    assert not res.ok and "(8, 72)" in res.reason and "(8, 50)" in res.reason
    # the same certificate is fine for the question it answers
    assert recheck(VTXO, cert50, param_ranges={"u2": (8, 50)}).ok


def test_an_edited_range_is_refused(cert50):
    forged = copy.deepcopy(cert50)
    forged["param_ranges"]["u2"] = [48, 48]
    assert not recheck(VTXO, forged).ok
    assert not recheck(VTXO, forged, param_ranges={"u2": (8, 50)}).ok
    forged["param_ranges"]["u2"] = [8, 72]  # widened beyond what was proved: obligations fail
    res = recheck(VTXO, forged)
    assert not res.ok and "sat" in res.reason


def test_fixed_parameters_must_be_asked_for(cert50):
    fixed = copy.deepcopy(cert50)
    fixed["params"] = {"u2": 48}
    del fixed["param_ranges"]["u2"]
    res = recheck(VTXO, fixed)
    assert not res.ok and "fixes parameters" in res.reason


@pytest.mark.parametrize("field,value", [("k", 10 ** 6), ("k", "many"), ("param_ranges", [1]),
                                         ("params", {"u2": "4" * 50})])
def test_malformed_certificate_fields_are_refused_not_raised(cert50, field, value):
    forged = dict(cert50, kind="k-inductive") if field == "k" else dict(cert50)
    forged[field] = value
    res = recheck(VTXO, forged, param_ranges={"u2": (8, 50)})
    assert not res.ok and res.reason
    if field == "k" and value == 10 ** 6:
        assert str(MAX_K) in res.reason


# ---- traces -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def witness():
    from verification import zones

    r = zones.check(VTXO, "E<> Mission.End", None)
    assert r.status == "PROVED" and r.trace
    return r


def test_an_engine_witness_is_evidence(witness):
    assert recheck_trace(VTXO, witness.options["params"], witness).ok


def test_a_prefix_of_a_witness_is_refused(witness):
    prefix = [s.to_json() for s in witness.trace[:4]]
    assert prefix[-1]["locations"] == {"Mission": "NextObject"}
    assert replay(VTXO, None, prefix).ok  # a run of the model ...
    res = recheck_trace(VTXO, None, prefix, "E<> Mission.End")  # ... but not a witness
    assert not res.ok and "Mission.End" in res.reason


@pytest.mark.parametrize("edit", ["clocks", "locations", "vars"])
def test_an_edited_recorded_state_is_refused(witness, edit):
    steps = [s.to_json() for s in witness.trace]
    if edit == "clocks":
        steps[3]["clocks"]["Mission.t0"] = "5"
    elif edit == "locations":
        steps[3]["locations"]["Mission"] = "Science"
    else:
        steps[3]["vars"]["Mission.obj"] = 7
    rr = replay(VTXO, None, steps)
    assert not rr.ok and rr.failed_step == 3 and "recorded" in rr.reason
    assert not recheck_trace(VTXO, None, steps, "E<> Mission.End").ok


def test_a_counterexample_must_violate_the_invariant():
    from verification import zones

    paper = get_model("vtxo-paper")
    q = "A[] (Mission.Transient imply Mission.t2 <= u2)"
    r = zones.check(paper, q, None)
    assert r.status == "VIOLATED"
    assert recheck_trace(paper, r.options["params"], r).ok
    assert not recheck_trace(paper, r.options["params"], r.trace, "A[] Mission.t0 >= 0").ok


def test_liveness_counterexamples_are_checked_for_maximality():
    from tafsm.models import fischer
    from verification import zones

    net = fischer.build(n=2, k=2)
    r = zones.check(net, "A<> P1.cs", None)
    assert r.status == "VIOLATED" and r.lasso_start is not None
    assert recheck_trace(net, None, r).ok
    cut = r.trace[: r.lasso_start + 1]  # the cycle cut off: not a lasso any more
    assert not recheck_trace(net, None, cut, "A<> P1.cs", lasso_start=len(cut)).ok


def test_run_traces_replay(tmp_path):
    path = tmp_path / "run.jsonl"
    with Supervisor(VTXO, {"u2": 48}, trace=str(path)) as sup:
        sup.run(until=10 ** 7, events=[(5184300, "accuracy_lost")])
    assert replay(VTXO, None, str(path)).ok
    recs = [json.loads(line) for line in path.read_text().splitlines()]
    assert replay(VTXO, None, recs).ok
    forged = copy.deepcopy(recs)
    forged[4]["time"] = "1"
    assert "recorded time" in replay(VTXO, None, forged).reason
    assert "missing" in replay(VTXO, None, recs[:3] + recs[4:]).reason
    other = copy.deepcopy(recs)
    other[0]["params"]["u2"] = 50
    with pytest.raises(ReplayError, match="parameters"):
        replay(VTXO, {"u2": 48}, other)


def test_a_safe_mode_run_is_not_a_run_of_the_model():
    sup = Supervisor(VTXO)
    sup.delay(10 ** 9)  # past the commissioning invariant: safe mode
    assert sup.in_safe_mode
    rr = replay(VTXO, None, sup.records)
    assert not rr.ok and "safe mode" in rr.reason
