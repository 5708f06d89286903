"""The query language: forms, precedence, names, quantifiers, errors, compilation, files."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tafsm.errors import ModelError
from tafsm.expr import And, ClockConstraint, Cmp, IntConst, Not, Or, Ref, same
from tafsm.missions import get_model
from tafsm.models import fischer
from tafsm.semantics import System
from verification.queries import (
    Deadlock,
    Eventually,
    Inf,
    Invariant,
    LeadsTo,
    LocAtom,
    PossiblyAlways,
    QuerySyntaxError,
    Reach,
    Sup,
    compile_formula,
    load_query_file,
    parse_formula,
    parse_query,
)


@pytest.fixture(scope="module")
def vtxo():
    return get_model("vtxo")


@pytest.fixture(scope="module")
def fis():
    return fischer.build(n=3, k=2)


def test_path_quantifiers(vtxo):
    assert isinstance(parse_query("E<> Mission.End", vtxo), Reach)
    assert isinstance(parse_query("A[] Mission.t0 <= COMM", vtxo), Invariant)
    assert isinstance(parse_query("E[] !Mission.End", vtxo), PossiblyAlways)
    assert isinstance(parse_query("A<> Mission.End", vtxo), Eventually)
    q = parse_query("Mission.Transient --> Mission.Science", vtxo)
    assert isinstance(q, LeadsTo) and q.within is None
    q = parse_query("Mission.Transient --> Mission.Science within 72", vtxo)
    assert q.within.key() == IntConst(72).key()
    q = parse_query("Mission.Transient --> Mission.Science within u2 + 24", vtxo)
    assert str(q.within) == "u2 + 24"


def test_sup_inf_forms(vtxo):
    q = parse_query("sup{Mission.Transient}: Mission.t2", vtxo)
    assert isinstance(q, Sup) and q.e.name == "Mission.t2"
    assert str(q) == "sup{Mission.Transient}: Mission.t2"
    q = parse_query("sup: Mission.obj", vtxo)
    assert isinstance(q, Sup) and same(q.p, parse_formula("true", vtxo))
    assert same(q.e, Ref("Mission.obj", "int"))
    q = parse_query("inf{Mission.Science}: Mission.t3", vtxo)
    assert isinstance(q, Inf)


def test_atoms_and_names(vtxo):
    p = parse_formula("Mission.Science && Mission.t3 <= DUR[Mission.obj] && Mission.obj >= 1",
                      vtxo)
    assert isinstance(p, And)
    loc, clk, cmp_ = p.args
    assert loc.key() == LocAtom("Mission", "Science").key()
    assert isinstance(clk, ClockConstraint) and clk.x.name == "Mission.t3" and clk.y is None
    assert str(clk.bound) == "DUR[Mission.obj]"
    assert isinstance(cmp_, Cmp) and cmp_.left.key() == Ref("Mission.obj", "int").key()
    assert parse_formula("deadlock", vtxo).key() == Deadlock().key()
    # constants fold; parameters stay symbolic
    assert str(parse_formula("Mission.t2 <= u2", vtxo)) == "Mission.t2 <= u2"
    assert parse_formula("DUR[2] == 5400", vtxo).key() == ("bool", True)


def test_clock_terms(fis):
    c = parse_formula("P1.x - P2.x <= 3", fis)
    assert (c.x.name, c.y.name, c.op, str(c.bound)) == ("P1.x", "P2.x", "<=", "3")
    c = parse_formula("3 < P1.x", fis)
    assert (c.x.name, c.op, str(c.bound)) == ("P1.x", ">", "3")
    c = parse_formula("P1.x + 1 <= K", fis)
    assert (c.op, str(c.bound)) == ("<=", "K - 1")
    c = parse_formula("P1.x < P2.x", fis)
    assert (c.x.name, c.y.name, c.op, str(c.bound)) == ("P1.x", "P2.x", "<", "0")
    n = parse_formula("P1.x != 2", fis)
    assert isinstance(n, Not) and n.arg.op == "=="


def test_precedence(fis):
    # && binds tighter than ||; the keyword forms bind looser than the symbols
    p = parse_formula("P1.A || P1.req && P2.A", fis)
    assert isinstance(p, Or) and isinstance(p.args[1], And)
    p = parse_formula("not P1.A && P2.A", fis)  # not (P1.A && P2.A)
    assert isinstance(p, Not) and isinstance(p.arg, And)
    p = parse_formula("!P1.A && P2.A", fis)  # (!P1.A) && P2.A
    assert isinstance(p, And) and isinstance(p.args[0], Not)
    p = parse_formula("P1.A imply P2.A imply P3.A", fis)  # right associative
    assert str(p) == "!P1.A || !P2.A || P3.A"
    p = parse_formula("P1.A and P2.A or P3.A", fis)
    assert isinstance(p, Or)
    assert str(parse_formula("1 + 2 * 3 - id % 2", fis)) == "7 - id % 2 != 0"  # int as condition


def test_quantifiers_and_process_arrays(fis):
    p = parse_formula("forall (i : int[1,3]) P(i).A", fis)
    assert str(p) == "P1.A && P2.A && P3.A"
    p = parse_formula("exists (i : int[2,3]) P(i).cs", fis)
    assert str(p) == "P2.cs || P3.cs"
    p = parse_formula("sum (i : int[1,3]) P(i).pid == 6", fis)  # template arguments fold
    assert p.key() == ("bool", True)
    p = parse_formula("forall (i : int[1,0]) P(i).cs", fis)  # empty range
    assert p.key() == ("bool", True)
    p = parse_formula("(sum (i : int[1,2]) id) < 3", fis)
    assert str(p) == "id + id < 3"
    m = parse_query(fischer.mutex_query(3), fis)
    assert isinstance(m, Invariant) and str(m).count("!(") == 6


def test_round_trip(fis, vtxo):
    for text in [fischer.mutex_query(3), "E<> P1.x - P2.x > 1 && id == 2",
                 "P1.req --> P1.wait within 2 * K - 1", "sup{P1.req}: P1.x",
                 "A[] !deadlock", "inf{id != 0}: P2.x"]:
        q = parse_query(text, fis)
        assert parse_query(str(q), fis) == q
    for q in vtxo.queries:
        a = parse_query(q.formula, vtxo)
        assert parse_query(str(a), vtxo) == a


@settings(max_examples=60, deadline=None)
@given(st.recursive(
    st.sampled_from(["P1.A", "P2.cs", "id == 1", "P1.x <= 2", "P1.x - P2.x > 1", "deadlock",
                     "true", "id + 1 < K", "P3.x == K"]),
    lambda inner: st.one_of(
        st.tuples(inner, inner).map(lambda t: f"({t[0]} && {t[1]})"),
        st.tuples(inner, inner).map(lambda t: f"({t[0]} || {t[1]})"),
        inner.map(lambda t: f"!({t})"),
        st.tuples(inner, inner).map(lambda t: f"({t[0]} imply {t[1]})")),
    max_leaves=8))
def test_printed_formulas_parse_back(text):
    net = fischer.build(n=3, k=2, catalogue=False)
    p = parse_formula(text, net)
    assert parse_formula(str(p), net).key() == p.key()


@pytest.mark.parametrize("text, col, fragment", [
    ("E<> Mission.Nowhere", 13, "no location or variable 'Nowhere'"),
    ("E<> Misson.End", 5, "unknown name 'Misson' (did you mean 'Mission'?)"),
    ("E<> Mission.End &&", 19, "unexpected end of query"),
    ("Mission.End", 1, "needs a path quantifier"),
    ("A[] Mission.t0 < 3 < 4", 20, "chained comparison"),
    ("A[] Mission.t0 * 2 < 3", 16, "clocks cannot be used with '*'"),
    ("E<> (Mission.End", 17, "expected ')'"),
    ("A[] Mission.End + 1", 5, "is not an integer expression"),
    ("E<> Mission.End $", 17, "unexpected character '$'"),
    ("Mission.Science --> Mission.End within Mission.obj", 40, "constant expression"),
    ("sup: Mission.t1, Mission.t2", 16, "only one expression"),
])
def test_errors_name_the_column(vtxo, text, col, fragment):
    with pytest.raises(QuerySyntaxError) as ei:
        parse_query(text, vtxo)
    assert ei.value.column == col, str(ei.value)
    assert fragment in str(ei.value)
    assert isinstance(ei.value, ModelError)
    assert f"column {col}" in str(ei.value)


def test_process_array_errors(fis):
    with pytest.raises(QuerySyntaxError, match=r"no process instantiates template P\(7\)"):
        parse_query("E<> P(7).cs", fis)
    with pytest.raises(QuerySyntaxError, match="not a constant expression"):
        parse_query("E<> forall (i : int[1, id]) P(i).cs", fis)


def test_compiled_dnf(fis):
    s = System(fis)
    f = compile_formula(parse_formula("(P1.req || P2.req) && (P1.x <= 1 || P2.x > 2)", fis), s)
    assert len(f.terms) == 2 and f.has_clocks and not f.has_deadlock
    locs, vals = s.initial()
    assert f.zone_terms((locs, vals)) == []  # nobody requesting initially
    req = s.processes[0].location_names.index("req")
    state = ((req,) + locs[1:], vals)
    terms = f.zone_terms(state)
    xi = s.clock_index["P1.x"]
    yi = s.clock_index["P2.x"]
    assert terms[0] == ([(xi, 0, 3)], None)  # P1.x <= 1 : raw 2*1+1
    assert terms[1] == ([(0, yi, -4)], None)  # P2.x > 2 : -P2.x < -2, raw 2*(-2)
    low, up = f.clock_constants()
    assert low == {yi: 2} and up == {xi: 1}
    g = compile_formula(parse_formula("P1.cs && !deadlock || id == 3", fis), s)
    assert g.has_deadlock and not g.is_discrete
    h = compile_formula(parse_formula("!(P1.cs && P2.cs)", fis), s)
    assert h.is_discrete and h.holds_discrete(s.initial())
    neq = compile_formula(parse_formula("P1.x != 2", fis), s)
    assert [t.clocks[0].op for t in neq.terms] == ["<", ">"]


def test_bounds_over_int_ranges(vtxo):
    s = System(vtxo)
    f = compile_formula(parse_formula("Mission.t3 <= DUR[Mission.obj]", vtxo), s)
    _low, up = f.clock_constants()
    assert up == {s.clock_index["Mission.t3"]: 452 * 3600}


def test_query_file(tmp_path, vtxo):
    p = tmp_path / "v.q"
    p.write_text(
        "// a comment\n"
        "// @id S1 expected=holds kind=safety never stuck\n"
        "A[] (deadlock imply Mission.End)\n"
        "\n"
        "E<> Mission.End   // trailing comment\n"
        "// @id B1 expected=fails\n"
        "Mission.Transient --> Mission.Science within 10\n")
    qs = load_query_file(str(p))
    assert [(q.id, q.expected, q.kind) for q in qs] == [
        ("S1", "holds", "safety"), ("Q5", None, ""), ("B1", "fails", "")]
    assert qs[0].description == "never stuck"
    assert qs[1].formula == "E<> Mission.End"
    for q in qs:
        parse_query(q.formula, vtxo)
    bad = tmp_path / "bad.q"
    bad.write_text("// @id X expected=maybe\nE<> Mission.End\n")
    with pytest.raises(ModelError, match="expected= must be holds or fails"):
        load_query_file(str(bad))


def test_the_query_language_lives_in_tafsm_and_is_re_exported():
    import tafsm.query as language
    import verification.queries as zq

    for name in ("parse_query", "parse_formula", "load_query_file", "const_value", "LocAtom",
                 "Deadlock", "Reach", "LeadsTo", "QuerySyntaxError"):
        assert getattr(zq, name) is getattr(language, name), name
    assert issubclass(language.QuerySyntaxError, ModelError)
