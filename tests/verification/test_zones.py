"""The zone checker: query semantics, time divergence, deadlock, evidence, budgets."""

from __future__ import annotations

from fractions import Fraction

import pytest

from tafsm import NetworkBuilder
from tafsm.errors import ModelError
from tafsm.expr import ClockRef
from tafsm.ir import Query
from tafsm.missions import get_model
from tafsm.models import fischer
from tafsm.runtime import replay
from verification import dbm
from verification.evidence import PROVED, UNKNOWN, VIOLATED
from verification.queries import parse_query
from verification.zones import EXTRAPOLATIONS, check


def _zeno(reset_loop: bool, loop_guard=None):
    """``a`` (x <= 5) with a self-loop and an exit ``a -> b`` at x >= 5."""
    net = NetworkBuilder("zeno")
    t = net.template("T")
    x = t.clock("x")
    t.location("a", invariant=x <= 5, initial=True)
    t.location("b")
    t.edge("a", "a", guard=loop_guard, reset=[x] if reset_loop else [], name="loop")
    t.edge("a", "b", guard=x >= 5, name="go")
    net.process("P", t)
    return net.build()


def _assert_replays(net, r, params=None):
    assert r.replayed is True and r.trace is not None
    assert replay(net, params, r.trace).ok


def test_result_shape_and_certificate():
    net = fischer.build(n=2, k=2)
    r = check(net, fischer.mutex_query(2))
    assert (r.status, r.holds, r.engine, r.model) == (PROVED, True, "zones", net.name)
    assert r.model_sha256 == net.sha256()
    assert set(r.stats) == {"explored", "stored", "seconds", "peak_mib"}
    assert r.stats["explored"] > 0 and r.stats["stored"] > 0
    for k in ("search", "extrapolation", "abstraction", "subsumption", "max_states", "params"):
        assert k in r.options
    cert = r.certificate
    assert cert["kind"] == "zone-graph" and cert["stored"] == r.stats["stored"]
    assert len(cert["passed_sha256"]) == 64
    assert check(net, fischer.mutex_query(2)).certificate == cert  # deterministic
    assert r.trace is None and r.reason is None


def test_reachability_witness_is_replayed_and_exact():
    net = fischer.build(n=2, k=2)
    r = check(net, "E<> P1.cs")
    assert (r.status, r.holds) == (PROVED, True)
    _assert_replays(net, r)
    assert [s.edges for s in r.trace] == [("P1.request",), ("P1.set",), ("P1.enter",)]
    assert all(isinstance(s.delay, Fraction) for s in r.trace)
    assert r.trace[-1].locations == {"P1": "cs", "P2": "A"}
    r = check(net, "E<> P1.cs && P2.cs")
    assert (r.status, r.holds, r.trace) == (VIOLATED, False, None)
    assert r.certificate is not None


def test_bfs_gives_shortest_witness_dfs_agrees():
    net = fischer.build(n=3, k=2)
    # P3 cannot be requesting while P1 is in cs (it entered req before P1's write)
    assert not check(net, "E<> P1.cs && P2.wait && P3.req").holds
    b = check(net, "E<> P1.cs && P2.wait && P3.wait", search="bfs")
    d = check(net, "E<> P1.cs && P2.wait && P3.wait", search="dfs")
    assert b.holds and d.holds
    _assert_replays(net, b)
    _assert_replays(net, d)
    assert len(b.trace) <= len(d.trace)
    assert len([s for s in b.trace if s.edges]) == 7


def test_invariant_counterexample_weakened_fischer():
    net = fischer.build(n=2, k=2, strict=False)
    r = check(net, fischer.mutex_query(2))
    assert (r.status, r.holds) == (VIOLATED, False)
    _assert_replays(net, r)
    assert r.trace[-1].locations == {"P1": "cs", "P2": "cs"}


def test_clock_constraints_in_the_query():
    net = fischer.build(n=2, k=2)
    r = check(net, "E<> P1.wait && P1.x > 5 && P2.A")
    assert r.holds
    _assert_replays(net, r)
    assert Fraction(r.trace[-1].clocks["P1.x"]) > 5
    assert check(net, "A[] P1.req imply P1.x <= 2").holds
    assert not check(net, "A[] P1.req imply P1.x < 2").holds
    r = check(net, "E<> P1.x - P2.x >= 3")  # diagonal in the query: exact zones, budgeted
    assert r.options["extrapolation"] == "none"
    assert any("diagonal" in n for n in r.options["notes"])
    assert r.status in (PROVED, UNKNOWN)
    if r.status == PROVED:
        _assert_replays(net, r)


@pytest.mark.parametrize("reset_loop, guard, holds", [
    (False, None, True),   # looping without reset is Zeno: every divergent run reaches b
    (True, None, False),   # x reset on the loop: a divergent run stays in a for ever
    (True, "zero", True),  # reset, but only at x <= 0: Zeno again
])
def test_liveness_excludes_zeno_runs(reset_loop, guard, holds):
    net = _zeno(reset_loop, ClockRef("x") <= 0 if guard else None)
    a = check(net, "A<> P.b")
    assert a.holds is holds
    assert "Zeno runs excluded" in a.options["time_divergence"]
    e = check(net, "E[] P.a")
    assert e.holds is (not holds)
    lt = check(net, "P.a --> P.b")
    assert lt.holds is holds
    if not holds:
        for r in (a, e, lt):
            _assert_replays(net, r)
            assert r.lasso_start is not None and 0 <= r.lasso_start < len(r.trace)
            cycle = r.trace[r.lasso_start:]
            assert sum(s.delay for s in cycle) > 0  # the cycle lets time pass
            assert any(s.edges == ("P.loop",) for s in cycle)


def test_time_may_pass_for_ever_is_a_divergent_run():
    net = fischer.build(n=2, k=2)
    r = check(net, "P1.wait --> P1.cs")
    assert (r.status, r.holds) == (VIOLATED, False)
    _assert_replays(net, r)
    assert r.lasso_start == len(r.trace) - 1 and r.trace[-1].edges == ()
    assert check(net, "P1.req --> P1.wait").holds


def _deadlock_net(urgent: bool):
    net = NetworkBuilder("dl")
    t = net.template("T")
    x = t.clock("x")
    t.location("s", initial=True)
    t.location("late", invariant=x <= 2)  # edge only from x >= 3: a timelock
    t.location("later")  # no invariant: x >= 3 is reached by waiting, not a deadlock
    t.location("u", urgent=urgent)  # no time may pass when urgent: x >= 1 never opens
    t.location("end")
    t.edge("s", "late", reset=[x], name="to_late")
    t.edge("s", "later", reset=[x], name="to_later")
    t.edge("s", "u", reset=[x], name="to_u")
    t.edge("late", "end", guard=x >= 3, name="late_end")
    t.edge("later", "end", guard=x >= 3, name="later_end")
    t.edge("u", "end", guard=x >= 1, name="u_end")
    net.process("P", t)
    return net.build()


@pytest.mark.parametrize("urgent", [False, True])
def test_deadlock_means_no_transition_now_or_after_a_delay(urgent):
    net = _deadlock_net(urgent)
    assert check(net, "E<> deadlock && P.late").holds
    assert not check(net, "E<> deadlock && P.later").holds
    assert check(net, "E<> deadlock && P.u").holds is urgent
    assert check(net, "E<> deadlock && P.end").holds
    r = check(net, "A[] (deadlock imply P.end)")
    assert (r.status, r.holds) == (VIOLATED, False)
    _assert_replays(net, r)
    assert r.options["extrapolation"] in ("am", "m")
    r = check(net, "E<> deadlock && P.late", extrapolation="extra-lu")
    assert r.holds and r.options["extrapolation"] == "m"
    assert check(net, "P.s --> P.end").holds is False  # the timelock is a maximal run


def test_bounded_response_with_observer_clock():
    net = fischer.build(n=2, k=2)
    assert check(net, "P1.req --> P1.wait within 2").holds
    r = check(net, "P1.req --> P1.wait within 1")
    assert (r.status, r.holds) == (VIOLATED, False)
    _assert_replays(net, r)
    assert r.trace[-1].edges == () and r.trace[-1].locations["P1"] == "req"
    assert Fraction(r.trace[-1].clocks["P1.x"]) > 1
    assert r.options["within"] == 1
    assert "observer clock" in r.options["time_divergence"]


def test_bounded_response_with_parameters():
    vtxo = get_model("vtxo")
    assert check(vtxo, "Mission.Transient --> Mission.Science within 72", {"u2": 72}).holds
    r = check(vtxo, "Mission.Transient --> Mission.Science within 71", {"u2": 72})
    assert not r.holds and r.options["params"]["u2"] == 72
    _assert_replays(vtxo, r, {"u2": 72})
    assert check(vtxo, "Mission.Transient --> Mission.Science within u2", {"u2": 9}).holds


def test_sup_inf():
    net = fischer.build(n=2, k=2)
    assert check(net, "sup{P1.req}: P1.x").value == "2"
    assert check(net, "sup: P1.x").value == "inf"
    assert check(net, "sup: id").value == "2"
    assert check(net, "inf{P1.cs}: P1.x").value == ">2"
    assert check(net, "inf{P1.wait}: P1.x").value == "0"
    assert check(net, "sup{P1.cs && P2.cs}: P1.x").value is None
    z = _zeno(True)
    assert check(z, "sup{P.a}: P.x").value == "5"
    assert check(z, "sup{P.b}: P.x").value == "inf"
    r = check(get_model("vtxo"), "sup{Mission.Science}: Mission.t3")
    assert (r.status, r.value) == (PROVED, str(452 * 3600))


def test_budgets_give_unknown_with_stats():
    net = fischer.build(n=4, k=2)
    r = check(net, fischer.mutex_query(4), max_states=50)
    assert r.status == UNKNOWN and r.holds is None
    assert "state budget" in r.reason and r.stats["stored"] > 50
    r = check(net, fischer.mutex_query(4), time_limit=0.0)
    assert r.status == UNKNOWN and "time limit" in r.reason


def test_range_error_in_a_reachable_state_is_unknown():
    net = NetworkBuilder("range")
    n = net.int("n", 0, 2, 0)
    t = net.template("T")
    t.location("a", initial=True)
    t.edge("a", "a", assign=[(n, n + 1)], name="inc")
    net.process("P", t)
    r = check(net.build(), "A[] n <= 2")
    assert r.status == UNKNOWN and "semantics error" in r.reason


def test_query_objects_and_asts():
    net = fischer.build(n=2, k=2)
    q = Query("M1", fischer.mutex_query(2), "holds")
    r = check(net, q)
    assert (r.requirement, r.expected, r.as_expected) == ("M1", "holds", True)
    ast = parse_query("E<> P2.cs", net)
    assert check(net, ast).holds
    with pytest.raises(TypeError):
        check(net, 42)  # type: ignore[arg-type]


@pytest.mark.parametrize("ex", EXTRAPOLATIONS)
def test_abstractions_agree(ex):
    net = fischer.build(n=3, k=2)
    assert check(net, fischer.mutex_query(3), extrapolation=ex).holds
    assert check(net, "E<> P1.cs && P2.wait", extrapolation=ex).holds
    weak = fischer.build(n=2, k=2, strict=False)
    r = check(weak, fischer.mutex_query(2), extrapolation=ex)
    assert not r.holds
    _assert_replays(weak, r)


def test_diagonal_model_falls_back_to_exact_zones():
    net = NetworkBuilder("diag")
    t = net.template("T")
    x, y = t.clock("x"), t.clock("y")
    t.location("a", invariant=x <= 3, initial=True)
    t.location("b")
    t.edge("a", "a", guard=x >= 1, reset=[x], name="tick")
    t.edge("a", "b", guard=y - x >= 2, name="go")
    net.process("P", t)
    m = net.build()
    r = check(m, "E<> P.b", max_states=1000)
    assert r.options["extrapolation"] == "none"
    assert r.holds is True
    _assert_replays(m, r)
    r = check(m, "A[] P.a", max_states=200)
    assert r.status in (VIOLATED, UNKNOWN)


@pytest.mark.parametrize("ex", EXTRAPOLATIONS)
def test_sup_beyond_every_constant_is_exact(ex):
    """x is never compared with anything, yet bounded: 5 phases of 3 time units each."""
    net = NetworkBuilder("chain")
    t = net.template("T")
    x, y = t.clock("x"), t.clock("y")
    for i in range(4):
        t.location(f"l{i}", invariant=y <= 3, initial=(i == 0))
    t.location("stop", invariant=y <= 3)
    for i in range(3):
        t.edge(f"l{i}", f"l{i + 1}", guard=y >= 3, reset=[y])
    t.edge("l3", "stop", guard=y >= 3, reset=[y])
    net.process("P", t)
    m = net.build()
    del x
    assert check(m, "sup: P.x", extrapolation=ex).value == "15"
    assert check(m, "inf{P.stop}: P.x", extrapolation=ex).value == "12"


@pytest.mark.parametrize("search", ["bfs", "dfs"])
def test_csma_lasso_delays_stay_small(search):
    """Issue 12 item 4: a lasso of CSMA/CD squeezes a strict guard on each turn of a loop; a
    forward choice of the simplest delay per step compounded the denominators there (6674
    digits).  The earliest firing times on the coarsest grid keep every delay short, exact
    and replayed."""
    import json

    from tafsm.models import csma
    from verification.evidence import TraceStep

    r = check(csma.build(n=2), "Station1.Retry --> Station1.Transm", search=search)
    assert r.status == "VIOLATED" and r.replayed and r.lasso_start is not None
    assert len(r.trace) > 10
    for s in r.trace:
        assert len(str(s.delay.numerator)) + len(str(s.delay.denominator)) < 20
        for c in s.clocks.values():
            assert len(str(c)) < 20
    back = [TraceStep.from_json(d) for d in json.loads(json.dumps(r.to_json()))["trace"]]
    assert [s.delay for s in back] == [s.delay for s in r.trace]


def test_huge_exact_delays_serialise_and_parse_back():
    """Evidence stays exact beyond Python's 4300-digit int/str limit."""
    import json

    from verification.evidence import TraceStep

    d = Fraction(10**5000 + 1, 3**4000)
    st = TraceStep(d, ("P.e0",), {"P.x": "0"}, {"P": "a"}, {})
    back = TraceStep.from_json(json.loads(json.dumps(st.to_json())))
    assert back.delay == d


def test_integral_delays_when_the_path_allows():
    """Delays are integers when integer firing times exist, and halves for ``0 < x < 1``."""
    net = NetworkBuilder("grid")
    t = net.template("T")
    x = t.clock("x")
    t.location("a", initial=True)
    t.location("b")
    t.location("c")
    t.edge("a", "b", guard=(x > 0) & (x < 1))
    t.edge("b", "c", guard=x > 3)
    net.process("P", t)
    m = net.build()
    r = check(m, "E<> P.c")
    _assert_replays(m, r)
    assert [str(s.delay) for s in r.trace] == ["1/2", "3"]  # x = 7/2 > 3
    r = check(m, "E<> P.b")
    assert [str(s.delay) for s in r.trace] == ["1/2"]


def test_global_baseline_is_extra_plus_m_and_says_so():
    """The ``"global"`` baseline runs Extra+_M (``extra_lu_plus(Z, M, M)``) with one global M,
    and its evidence says Extra+M, not Extra_M (the two differ on this zone)."""
    from verification.zg.extrapolation import GLOBAL_EXTRA_M

    r = check(fischer.build(n=2, k=2), fischer.mutex_query(2), extrapolation="global")
    assert r.options["extrapolation"] == "global" and r.certificate["abstraction"] == "global"
    assert r.options["abstraction"].startswith("Extra+M zones, one global maximal constant")
    Z = dbm.from_constraints(3, [(0, 2, -2), (1, 2, -2), (2, 1, 6)])
    M = [-1, 3, 1]
    assert dbm.extra_m(Z, M) != dbm.extra_lu_plus(Z, M, M)
    L, U = GLOBAL_EXTRA_M.select([-1, 0, 0], [-1, 0, 0], M, None)
    assert GLOBAL_EXTRA_M.extrapolate(Z, L, U, None) == dbm.extra_lu_plus(Z, M, M)


def test_extrapolation_strategies_by_name_or_object():
    from verification.zg import extrapolation as X

    net = fischer.build(n=2, k=2)
    for name, strategy in X.EXTRAPOLATIONS.items():
        a = check(net, "E<> P1.cs", extrapolation=name)
        b = check(net, "E<> P1.cs", extrapolation=strategy)
        assert a.options["extrapolation"] == b.options["extrapolation"] == strategy.name
        assert a.stats["explored"] == b.stats["explored"]
    # the symmetric counterpart is chosen for deadlock, and named in the evidence
    r = check(net, "A[] not deadlock")
    assert r.options["extrapolation"] == "am" and r.options["requested_extrapolation"] == "lu"
    with pytest.raises(ModelError, match="unknown extrapolation 'alu'"):
        check(net, "E<> P1.cs", extrapolation="alu")
