"""Deterministic SMT budgets: Z3 resource units decide where a search stops, the wall clock
only guards (issue 13: results that are evidence must not depend on the machine's speed)."""

from __future__ import annotations

import pytest

from tafsm.errors import ModelError
from tafsm.models import fischer
from verification import smt
from verification.evidence import BOUNDED, UNKNOWN
from verification.smt.bmc import Budget


def test_resource_budget_decides_where_the_search_stops():
    net = fischer.build(n=3, k=2)
    q = fischer.mutex_query(3)
    a = smt.check(net, q, rlimit=2_000_000, time_limit=600)
    b = smt.check(net, q, rlimit=2_000_000, time_limit=300)
    assert a.status == BOUNDED and "rlimit 2000000" in a.reason
    assert (a.status, a.bound, a.reason) == (b.status, b.bound, b.reason)
    assert a.stats["rlimit_used"] == b.stats["rlimit_used"] <= 2_000_000
    assert a.options["rlimit"] == 2_000_000


def test_wall_clock_guard_says_the_answer_depends_on_the_machine():
    r = smt.check(fischer.build(n=3, k=2), fischer.mutex_query(3), rlimit=10**12,
                  time_limit=0.001)
    assert r.status in (BOUNDED, UNKNOWN) and r.certificate is None
    assert "depends on the machine's speed" in r.reason


def test_budget_phases_never_exceed_the_whole():
    import z3

    s = z3.Solver()
    b = Budget(units=1000).opened(s)
    p = b.phase(s, units=5000)
    assert p.units == 1000 and b.left(p.start) == 1000
    assert Budget().arm(s) and not Budget(units=0).opened(s).arm(s)


def test_usage_errors_are_model_errors():
    net = fischer.build(n=2, k=2)
    with pytest.raises(ModelError, match="unknown smt engine"):
        smt.check(net, "E<> P1.cs", engine="spacer")
    with pytest.raises(ModelError, match="unknown SMT-LIB form"):
        smt.to_smtlib(net, "E<> P1.cs", form="dimacs")
    from verification.check import check

    with pytest.raises(ModelError, match="unknown engine"):
        check(net, "E<> P1.cs", engine="magic")


def test_checks_in_threads_give_the_sequential_answers():
    """Each check runs in its own fresh context; concurrent checks are serialised."""
    import threading

    net = fischer.build(n=2, k=2)
    queries = ["E<> P1.cs", fischer.mutex_query(2)]
    alone = [smt.check(net, q).to_json() for q in queries]
    got: dict[int, dict] = {}

    def run(i: int) -> None:
        got[i] = smt.check(net, queries[i]).to_json()

    ths = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in ths:
        t.start()
    for t in ths:
        t.join(120)
    for i in range(2):
        for k in ("status", "trace", "certificate"):
            a, b = alone[i].get(k), got[i].get(k)
            if k == "certificate" and a is not None:
                a, b = {**a, "recheck": None}, {**b, "recheck": None}
            assert a == b, (i, k)


def test_default_units_follow_the_time_limit():
    from verification.smt.engine import UNITS_PER_SECOND

    r = smt.check(fischer.build(n=2, k=2), "E<> P1.cs", time_limit=7)
    assert r.options["rlimit"] == 7 * UNITS_PER_SECOND and r.options["time_limit"] == 7
