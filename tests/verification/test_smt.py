"""The Z3 engine: encoding, BMC, proofs with re-checked certificates, errors, export."""

from __future__ import annotations

import ast
import pathlib
from fractions import Fraction

import pytest
import z3

from tafsm.dsl import NetworkBuilder
from tafsm.expr import And
from tafsm.missions import get_model
from tafsm.models import fischer
from tafsm.runtime import replay
from verification import certificates, smt
from verification.evidence import BOUNDED, PROVED, UNKNOWN, VIOLATED
from verification.queries import LocAtom
from verification.smt.encode import Encoding

ROOT = pathlib.Path(__file__).resolve().parents[2]


# ---- small models ---------------------------------------------------------------------------


def sync_model():
    """Urgent, committed, binary and broadcast synchronisation in one network.

    S sends ``go!`` (urgent channel) from Ready; R1 and R2 receive it; R1 then goes through a
    committed location and broadcasts ``b!``; R2 receives ``b?`` only when ``n == 1``.
    """
    net = NetworkBuilder("syncdemo")
    go = net.channel("go", urgent=True)
    b = net.channel("b", broadcast=True)
    n = net.int("n", 0, 3, 0)
    s = net.template("Snd")
    x = s.clock("x")
    s.location("Idle", initial=True)
    s.location("Ready")
    s.location("Sent")
    s.edge("Idle", "Ready", guard=x >= 2, reset=[x], name="arm")
    s.edge("Ready", "Sent", sync=go.send(), name="send")
    r1 = net.template("R1")
    r1.location("W", initial=True)
    r1.location("C", committed=True)
    r1.location("D")
    r1.edge("W", "C", sync=go.recv(), assign=[(n, n + 1)], name="got")
    r1.edge("C", "D", sync=b.send(), name="bc")
    r2 = net.template("R2")
    y = r2.clock("y")
    r2.location("W", initial=True)
    r2.location("Heard")
    r2.location("Late")
    r2.edge("W", "Heard", guard=n == 1, sync=b.recv(), name="hear")
    r2.edge("W", "Late", guard=y > 5, name="late")
    net.process("S", s)
    net.process("A", r1)
    net.process("B", r2)
    return net.build()


def overflow_model(guarded: bool):
    net = NetworkBuilder("overflow")
    n = net.int("n", 0, 2, 0)
    t = net.template("C")
    x = t.clock("x")
    t.location("L", invariant=x <= 1, initial=True)
    t.edge("L", "L", guard=And(x >= 1, n < 2) if guarded else x >= 1, assign=[(n, n + 1)],
           reset=[x], name="inc")
    net.process("P", t)
    return net.build()


# ---- the encoding -----------------------------------------------------------------------------


def test_vocabulary_and_schemas():
    enc = Encoding(get_model("vtxo"), {"u1": 60})
    voc = enc.vocabulary()
    assert voc["loc.Mission"] == "Int" and voc["x.Mission.t2"] == "Real"
    assert voc["v.Mission.obj"] == "Int" and "p.u2" in voc and "p.u1" not in voc
    assert [s.kind for s in enc.schemas].count("input") == 3
    enc = Encoding(sync_model())
    kinds = sorted({s.kind for s in enc.schemas})
    assert kinds == ["binary", "broadcast", "internal"]
    # broadcast from A: B joins or not (two schemas)
    assert sum(1 for s in enc.schemas if s.kind == "broadcast") == 2


def test_unknown_parameter_is_refused():
    from tafsm.errors import ModelError

    with pytest.raises(ModelError, match="unknown parameter"):
        Encoding(get_model("vtxo"), {"nope": 3})
    with pytest.raises(ModelError, match="outside its declared range"):
        smt.check(get_model("vtxo"), "E<> Mission.End", {"u2": 7})


# ---- VTXO -------------------------------------------------------------------------------------

VTXO_DEEP = {"VTXO-R-Decommissioning", "VTXO-R-End", "VTXO-R-AllTargets"}


@pytest.mark.parametrize("model", ["vtxo", "vtxo-paper"])
def test_vtxo_catalogue_verdicts(model):
    """Every A[] / E<> query of both catalogues: the expected verdict, replayed traces,
    re-checked certificates; other query kinds are UNKNOWN, never a guess."""
    net = get_model(model)
    for q in net.queries:
        engine = "bmc" if q.id in VTXO_DEEP else "auto"
        r = smt.check(net, q, engine=engine, time_limit=30)
        assert r.engine == "smt" and r.requirement == q.id
        if q.formula.lstrip().startswith(("A[]", "E<>")):
            assert r.status in (PROVED, VIOLATED), (q.id, r.status, r.reason)
            if model == "vtxo":
                assert r.as_expected, (q.id, r.status)
            if r.trace is not None:
                assert r.replayed
                assert replay(net, r.stats["params"], r.trace).ok
            if r.certificate is not None:
                assert r.certificate["recheck"]["ok"]
        else:
            assert r.status == UNKNOWN and "unsupported by smt engine" in r.reason
    if model == "vtxo-paper":
        s2 = smt.check(net, "A[] (Mission.Transient imply Mission.t2 <= u2)")
        assert s2.status == VIOLATED and not s2.holds


def test_vtxo_dwell_is_one_inductive_for_all_parameters():
    net = get_model("vtxo")
    r = smt.check(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", engine="kind")
    assert r.status == PROVED and r.certificate["k"] == 1
    assert r.certificate["param_ranges"] == {"u1": [10, 600], "u2": [8, 72], "u4": [10, 600]}
    r = smt.check(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", engine="chc")
    assert r.status == PROVED and r.certificate["engine"] == "chc"


def test_vtxo_witness_to_end():
    net = get_model("vtxo")
    r = smt.check(net, "E<> Mission.End", {"u1": 60, "u2": 48, "u4": 120}, engine="bmc")
    assert r.status == PROVED and r.replayed
    assert r.trace[0].edges == ("Mission.k04",) and r.trace[0].delay == 5184000
    assert sum(1 for s in r.trace if s.edges) == r.stats["trace_depth"] == 26


# ---- classic families -------------------------------------------------------------------------


@pytest.mark.parametrize("n", [2, 3])
def test_fischer(n):
    ok = fischer.build(n=n, k=2)
    broken = fischer.build(n=n, k=2, wait=1)
    m = smt.check(ok, fischer.mutex_query(n), time_limit=60)
    assert m.status == PROVED and m.certificate["recheck"]["ok"]
    b = smt.check(broken, fischer.mutex_query(n))
    assert b.status == VIOLATED and b.replayed
    locs = b.trace[-1].locations if b.trace[-1].edges else b.trace[-2].locations
    assert list(locs.values()).count("cs") >= 2
    d = smt.check(ok, "A[] not deadlock", time_limit=60)
    assert d.status == PROVED


@pytest.mark.parametrize("family,kw", [("csma", {"n": 2}), ("train-gate", {"n": 2}),
                                        ("train-gate", {"n": 2, "strict": False})])
def test_classic_families_agree_with_zones(family, kw):
    from tafsm.models import build
    from verification import zones

    net = build(family, **kw)
    if family == "csma":
        results = smt.check_all(net, time_limit=60)
    else:  # no-deadlock takes 15-45 s with Spacer here; bench/smt.py covers it
        results = [smt.check(net, q, time_limit=60) if q.id != "no-deadlock" else None
                   for q in net.queries]
    assert len(results) == len(net.queries)
    for q, r in zip(net.queries, results):
        if r is None:
            continue
        assert r.requirement == q.id and r.model_sha256 == net.sha256()
        if not q.formula.lstrip().startswith(("A[]", "E<>")):
            assert r.status == UNKNOWN
            continue
        z = zones.check(net, q)
        assert r.status in (PROVED, VIOLATED), (q.id, r.status, r.reason)
        assert r.holds == z.holds and r.as_expected is not False, q.id


# ---- urgency, committed, broadcast ------------------------------------------------------------


def test_sync_semantics():
    net = sync_model()
    # the urgent go! fires as soon as S is Ready: S never waits in Ready
    r = smt.check(net, "E<> S.Ready && S.x > 0")
    assert r.status == VIOLATED and r.certificate is not None
    # after go, A is committed and must broadcast before anything else; B hears it (n == 1)
    r = smt.check(net, "E<> B.Heard")
    assert r.status == PROVED and r.replayed
    # B may also be Late first (y > 5 before S is armed? no: arm at x >= 2, go is urgent,
    # A commits; but arm may wait), so B.Late is reachable and then the broadcast goes unheard
    r = smt.check(net, "E<> B.Late && A.D")
    assert r.status == PROVED
    # committed: time never passes in A.C
    r = smt.check(net, "E<> A.C && S.x > 0")
    assert r.status == VIOLATED
    from verification import zones

    for q in ("E<> B.Heard", "E<> B.Late && A.D", "E<> A.C && S.x > 0", "E<> S.Ready && S.x > 0",
              "E<> deadlock", "A[] (A.D imply n == 1)"):
        a = zones.check(net, q)
        b = smt.check(net, q)
        assert a.holds == b.holds, q


def test_deadlock_query(make_timer):
    net = make_timer()
    r = smt.check(net, "E<> deadlock", {"T": 10})
    assert r.status == PROVED and r.trace[-1].locations["P"] in ("Done", "Bad")
    r = smt.check(get_model("vtxo"), "A[] (deadlock imply Mission.End)", {"u1": 60, "u2": 48,
                                                                         "u4": 120})
    assert r.status == PROVED


# ---- parameters -------------------------------------------------------------------------------


def test_symbolic_parameters_counterexample_picks_values(make_timer):
    net = make_timer()
    r = smt.check(net, "A[] !P.Bad")  # T symbolic in [1, 100]
    assert r.status == VIOLATED and r.stats["params"]["T"] > 40
    assert replay(net, r.stats["params"], r.trace).ok
    assert r.options["symbolic_params"] == {"T": [1, 100]}
    r = smt.check(net, "A[] !P.Bad", {"T": 40})
    assert r.status == PROVED and r.certificate["params"] == {"T": 40}
    r = smt.check(net, "A[] !P.Bad", param_ranges={"T": (1, 40)})
    assert r.status == PROVED and r.certificate["param_ranges"] == {"T": [1, 40]}


# ---- statuses ---------------------------------------------------------------------------------


def test_bmc_alone_is_bounded_never_proved():
    net = fischer.build(n=2, k=2)  # runs of any length: BMC alone cannot conclude
    r = smt.check(net, "A[] !(P1.cs && P2.cs)", engine="bmc", depth=5)
    assert r.status == BOUNDED and r.bound == 5 and r.holds is None
    r = smt.check(get_model("vtxo"), "A[] (Mission.Transient imply Mission.t2 <= u2)",
                  time_limit=0.001)
    assert r.status in (BOUNDED, UNKNOWN) and r.certificate is None


def test_out_of_range_assignment_is_reported():
    r = smt.check(overflow_model(False), "A[] P.L")
    assert r.status == UNKNOWN and "n = n + 1" in r.reason and "[0, 2]" in r.reason
    r = smt.check(overflow_model(True), "A[] P.L")
    assert r.status == PROVED and r.certificate["recheck"]["ok"]
    r = smt.check(overflow_model(False), "E<> n == 2")  # reached before the error
    assert r.status == PROVED


def test_unsupported_queries():
    net = fischer.build(n=2, k=2)
    for q in ("P1.req --> P1.wait", "A<> P1.cs", "E[] P1.A", "sup{P1.req}: P1.x"):
        r = smt.check(net, q)
        assert r.status == UNKNOWN and "unsupported by smt engine" in r.reason


# ---- traces -----------------------------------------------------------------------------------


def fast_slow_model():
    """Reach Goal in one slow step (wait 10) or three fast ones (wait 1 each)."""
    net = NetworkBuilder("fastslow")
    t = net.template("M")
    x = t.clock("x")
    for loc in ("S", "A", "B", "Goal"):
        t.location(loc, initial=loc == "S")
    t.edge("S", "Goal", guard=x >= 10, name="slow")
    t.edge("S", "A", guard=x >= 1, reset=[x], name="a")
    t.edge("A", "B", guard=x >= 1, reset=[x], name="b")
    t.edge("B", "Goal", guard=x > 1, name="c")
    net.process("P", t)
    return net.build()


def test_fastest_trace():
    net = fast_slow_model()
    short = smt.check(net, "E<> P.Goal")
    assert [s.edges for s in short.trace if s.edges] == [("P.slow",)]
    fast = smt.check(net, "E<> P.Goal", fastest=True, depth=6)
    assert fast.replayed and [s.edges for s in fast.trace if s.edges] == [("P.a",), ("P.b",), ("P.c",)]
    info = fast.stats["fastest"]
    assert info["infimum"] == "3" and info["attained"] is False
    total = sum((s.delay for s in fast.trace), Fraction(0))
    assert Fraction(3) < total <= Fraction(3) + Fraction(1, 1000)


# ---- certificates -----------------------------------------------------------------------------


def test_certificate_recheck_and_tampering():
    net = get_model("vtxo")
    q = "A[] (Mission.Science imply (Mission.obj >= 1 && Mission.obj <= 8))"
    r = smt.check(net, q, engine="chc")
    cert = dict(r.certificate)
    ok = certificates.recheck(net, cert)
    assert ok.ok and set(ok.obligations) == {"initiation", "consecution", "safety"}
    # "true" (plus the checker's type invariant) does not exclude obj == 0 in Science
    bogus = certificates.recheck(net, dict(cert, invariant="(assert true)\n"))
    assert not bogus.ok and bogus.obligations["safety"] == "sat"
    tight = dict(cert, invariant="(declare-fun |x.Mission.t2| () Real)\n"
                                 "(assert (<= |x.Mission.t2| 0.0))\n")
    bad = certificates.recheck(net, tight)
    assert not bad.ok and bad.obligations["initiation"] == "sat"
    assert not certificates.recheck(get_model("vtxo-paper"), cert).ok  # other model
    other = certificates.recheck(net, cert, "A[] (Mission.Science imply Mission.obj >= 2)")
    assert not other.ok
    assert not certificates.recheck(net, cert, params={"u2": 8}).ok
    # the dwell property: the location invariant alone suffices, so "true" is a valid proof
    dwell = smt.check(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", engine="chc")
    assert certificates.recheck(net, dict(dwell.certificate, invariant="(assert true)\n")).ok
    foreign = dict(cert, invariant="(declare-fun z () Int)\n(assert (> z 0))\n")
    assert "not a state variable" in certificates.recheck(net, foreign).reason


def test_k_inductive_certificate_is_rechecked():
    # x == y always (reset together); P.B entered only with x >= 2: not 1-inductive alone
    net = NetworkBuilder("kind")
    t = net.template("M")
    x = t.clock("x")
    y = t.clock("y")
    t.location("A", invariant=x <= 3, initial=True)
    t.location("B")
    t.edge("A", "A", guard=x >= 3, reset=[x, y])
    t.edge("A", "B", guard=x >= 2)
    net.process("P", t)
    m = net.build()
    r = smt.check(m, "A[] (P.B imply P.y >= 2)", engine="kind")
    assert r.status == PROVED and r.certificate["recheck"]["ok"]


def test_checker_does_not_import_the_engine():
    src = (ROOT / "verification" / "certificates.py").read_text()
    tree = ast.parse(src)
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names.append(node.module or "")
    assert not any("smt" in n for n in names), names


# ---- SMT-LIB ----------------------------------------------------------------------------------


def _cvc5(text: str) -> str:
    cvc5 = pytest.importorskip("cvc5")
    slv = cvc5.Solver()
    sm = cvc5.SymbolManager(slv.getTermManager())
    p = cvc5.InputParser(slv, sm)
    body = text.replace("(check-sat)", "").replace("(exit)", "")
    p.setStringInput(cvc5.InputLanguage.SMT_LIB_2_6, body, "tafsm")
    while True:
        cmd = p.nextCommand()
        if cmd.isNull():
            break
        cmd.invoke(slv, sm)
    return str(slv.checkSat())


@pytest.mark.parametrize("net,query,k", [
    (get_model("vtxo-paper"), "A[] (Mission.Transient imply Mission.t2 <= u2)", 3),
    (get_model("vtxo"), "A[] (deadlock imply Mission.End)", 3),
    (fischer.build(n=2, k=2, wait=1), "A[] !(P1.cs && P2.cs)", 6),
    (fischer.build(n=2, k=2), "A[] !(P1.cs && P2.cs)", 6),
    (sync_model(), "E<> B.Heard", 4),
], ids=["paper-dwell", "vtxo-deadlock", "fischer-broken", "fischer", "sync"])
def test_smtlib_is_solver_independent(net, query, k):
    text = smt.to_smtlib(net, query, depth=k)
    assert "(set-logic QF_LIRA)" in text and "(check-sat)" in text
    engine = smt.check(net, query, engine="bmc", depth=k)
    assert engine.status != UNKNOWN
    expect = "unsat" if engine.status == BOUNDED else "sat"
    ctx = z3.Context()
    s = z3.Solver(ctx=ctx)
    s.from_string(text)
    assert str(s.check()) == expect
    assert _cvc5(text) == expect


def test_smtlib_chc_form():
    net = get_model("vtxo")
    text = smt.to_smtlib(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", form="chc")
    assert "(set-logic HORN)" in text
    s = z3.SolverFor("HORN", ctx=z3.Context())
    s.from_string(text)
    assert s.check() == z3.sat  # an invariant exists: the property holds


def test_locatom_programmatic_query():
    net = fischer.build(n=2, k=2)
    r = smt.check(net, ("E<>", And(LocAtom("P1", "cs"), LocAtom("P2", "wait"))))
    assert r.status == PROVED and r.replayed
    # P2 cannot wait out P1's delay in req (x <= K < WAIT): unreachable, with a certificate
    r = smt.check(net, ("E<>", And(LocAtom("P1", "cs"), LocAtom("P2", "req"))))
    assert r.status == VIOLATED and r.certificate["recheck"]["ok"]


def test_answers_are_deterministic():
    """Same inputs, byte-identical evidence (fresh Z3 context per call, no engine race)."""
    import json

    def doc(r):
        d = r.to_json()
        d.pop("stats")
        return json.dumps(d, sort_keys=True, default=str)

    cases = [(fischer.build(n=2, k=2, wait=1), fischer.mutex_query(2)),
             (get_model("vtxo"), "E<> Mission.SafeHold"),
             (get_model("vtxo"), "A[] (Mission.Science imply Mission.obj >= 1)")]
    for net, q in cases:
        a = smt.check(net, q)
        smt.check(get_model("vtxo-paper"), "E<> Mission.End")  # unrelated work in between
        b = smt.check(net, q)
        assert doc(a) == doc(b), q


def test_bmc_exhaustion_is_a_checked_proof(make_timer):
    """Every run of the timer model has at most one step: BMC alone sees everything."""
    net = make_timer()
    r = smt.check(net, "A[] !P.Bad", {"T": 30}, engine="bmc")
    assert r.status == PROVED and r.stats["exhausted_at"] >= 2
    assert r.certificate["kind"] == "exhaustive" and r.certificate["recheck"]["ok"]
    k = r.certificate["k"]
    assert set(r.certificate["recheck"]["obligations"]) == {
        *(f"no-bad-at-{i}" for i in range(k)), f"no-run-of-{k}-steps"}
    # a model where unreachable states have long runs into bad states: from n = 5 the only
    # run is 5 -> 6 -> 7; from n = 3 (unreachable) 3 -> 2 -> 1 -> 0 reaches the bad state
    b = NetworkBuilder("chain")
    n = b.int("n", 0, 9, 5)
    t = b.template("C")
    t.clock("x")
    t.location("L", initial=True)
    t.edge("L", "L", guard=(n >= 5) & (n < 7), assign=[(n, n + 1)], name="up")
    t.edge("L", "L", guard=(n < 5) & (n > 0), assign=[(n, n - 1)], name="down")
    b.process("P", t)
    chain = b.build()
    r = smt.check(chain, "A[] n != 0", engine="bmc")
    assert r.status == PROVED and r.certificate["kind"] == "exhaustive"
    assert r.certificate["recheck"]["ok"] and r.stats["exhausted_at"] >= 3  # cores: not minimal
    # read as a 3-induction step the same claim is false: the checker must refuse it
    kcert = dict(r.certificate, kind="k-inductive")
    assert not certificates.recheck(chain, kcert).ok
    r = smt.check(net, "E<> P.Bad", {"T": 30}, engine="bmc")
    assert r.status == VIOLATED and r.certificate["recheck"]["ok"]


def diagonal_deadlock_model():
    """One edge ``l0 -> l0`` with guard ``c0 - c1 < 1`` resetting ``c1``: after waiting 1 and
    taking it, ``c0 - c1 == 1`` for ever (a difference does not change with delay): deadlock."""
    net = NetworkBuilder("diagdead")
    t = net.template("T0")
    c0 = t.clock("c0")
    c1 = t.clock("c1")
    t.location("l0", initial=True)
    t.edge("l0", "l0", guard=c0 - c1 < 1, reset=[c1], name="e2")
    net.process("P0", t)
    return net.build()


def test_diagonal_deadlock_matches_the_concrete_semantics():
    from tafsm.semantics import ConcreteSemantics, System

    net = diagonal_deadlock_model()
    r = smt.check(net, "E<> deadlock")
    assert r.status == PROVED and [s.edges for s in r.trace if s.edges] == [("P0.e2",)]
    sem = ConcreteSemantics(System(net))
    s = sem.initial_states()[0]
    for st in r.trace:  # follow the witness on the concrete semantics
        s = sem.delay(s, st.delay)
        if st.edges:
            (s,) = [sem.fire(s, j) for j in sem.enabled(s) if j.ids == st.edges]
    assert all(not sem.enabled(sem.delay(s, Fraction(d))) for d in (0, 1, 7, 10**6))
    assert smt.check(net, "A[] not deadlock").status == VIOLATED


def test_diagonal_deadlock_zones_agree():
    """Found by the thorough differential profile: LU extrapolation is unsound with diagonal
    guards, so the zone checker must switch it off and still find this deadlock."""
    from verification import zones

    assert zones.check(diagonal_deadlock_model(), "E<> deadlock").holds is True
