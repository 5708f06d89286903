"""UPPAAL XML import: hand-written models verify to the verdicts their queries expect."""

from __future__ import annotations

import os
from fractions import Fraction

import pytest

from tafsm.errors import RangeError, SemanticsError
from tafsm.export import to_uppaal_xml
from tafsm.functions import LOOP_CAP, CInt, CStmt, SWhile, SymbolicEnv
from tafsm.io.uppaal import load_uppaal, loads_uppaal
from tafsm.ir import Effect
from tafsm.runtime import Supervisor, replay
from tafsm.semantics import System
from tafsm.validate import validate

HERE = os.path.dirname(__file__)
MODELS = os.path.join(HERE, "models")
ALL = sorted(f[:-4] for f in os.listdir(MODELS) if f.endswith(".xml"))


def model(name: str):
    return load_uppaal(os.path.join(MODELS, name + ".xml"))


def test_the_models_are_there():
    assert {"train_gate", "fischer", "broadcast", "features"} <= set(ALL)


@pytest.mark.parametrize("name", ALL)
def test_imports_and_validates(name):
    net = model(name)
    assert validate(net) == []
    assert net.queries, "every hand-written model carries queries"
    assert all(q.expected in ("holds", "fails") for q in net.queries)
    str(net)  # `tafsm show` renders it


@pytest.mark.parametrize("name", ALL)
def test_queries_verify_as_expected_with_the_zone_checker(name):
    from verification.zones import check

    net = model(name)
    for q in net.queries:
        r = check(net, q)
        assert r.status in ("PROVED", "VIOLATED"), (q.id, r.status, r.reason)
        assert r.holds == (q.expected == "holds"), (name, q.id, q.formula, r.status)
        if r.trace:
            assert r.replayed
            assert replay(net, None, r.trace).ok


@pytest.mark.parametrize("name", ALL)
def test_xml_ir_xml_ir_is_stable(name):
    net = model(name)
    xml = to_uppaal_xml(net)
    again = loads_uppaal(xml)
    assert again.sha256() == net.sha256()
    assert to_uppaal_xml(again) == xml


def test_train_gate_structure():
    net = model("train_gate")
    assert [p.name for p in net.processes] == ["Train0", "Train1", "Train2", "Gate"]
    gate = net.template("Gate_tmpl")  # the template named in 'system' became process Gate
    assert [f.name for f in gate.functions] == ["enqueue", "dequeue", "front", "tail"]
    # select e : id_t expanded: three leave edges, three appr edges from Free, three from Occ
    assert len(gate.edges) == 3 + 1 + 3 + 3 + 1
    assert isinstance(gate.edges[3].sync.index, CInt)  # go[front()]!
    assert any(isinstance(u, Effect) and isinstance(u.stmt, CStmt) for u in gate.edges[0].updates)
    deq = gate.functions[1]
    loop = next(s for s in deq.body.items if isinstance(s, SWhile))
    assert loop.bound == 3  # while (i < len), len in int[0,3], i from 0: statically bounded
    q = {x.id: x.formula for x in net.queries}
    assert "int[0,2]" in q["S1"]  # typedef in a quantifier replaced by its range


def test_train_gate_queue_runs_on_the_supervisor():
    net = model("train_gate")
    sup = Supervisor(net)
    # train 1 approaches: the gate enqueues it and becomes occupied
    sup.fire(["Train1.e3", "Gate.e5"])
    assert sup.vars["Gate.len"] == 1 and sup.vars["Gate.list[0]"] == 1
    sup.delay(Fraction(1))
    sup.fire(["Train2.e3", "Gate.e9"])  # train 2 approaches the occupied gate: enqueued, stop
    assert sup.locations["Gate"] == "id5"
    sup.fire(["Gate.e10", "Train2.e1"])  # stop[tail()]! -> train 2 stops
    assert sup.locations["Train2"] == "Stop"
    assert [sup.vars[f"Gate.list[{i}]"] for i in range(4)] == [1, 2, 0, 0]
    sup.delay(Fraction(10))
    sup.fire(["Train1.e0"])
    sup.delay(Fraction(3))
    sup.fire(["Train1.e2", "Gate.e1"])  # leave[1]? with e == front(): dequeue()
    assert sup.vars["Gate.len"] == 1 and sup.vars["Gate.list[0]"] == 2
    assert sup.vars["Gate.list[1]"] == 0


def test_symbolic_execution_matches_the_interpreter():
    z3 = pytest.importorskip("z3")
    net = model("train_gate")
    s = System(net)
    gate = next(i for i, p in enumerate(s.processes) if p.name == "Gate")
    fe = s.processes[gate].edges[0]  # leave[0]? : 0 == front(), dequeue()
    states = []
    for lst, n in (([0, 1, 2, 0], 3), ([0, 2, 0, 0], 2), ([0, 0, 0, 0], 1), ([1, 0, 0, 0], 1)):
        states.append(lst + [n])
    ctx = z3.Context()  # private: independent of whatever else uses Z3's default context
    for vals in states:
        cells = [z3.Int(f"v{i}", ctx) for i in range(len(vals))]
        env = SymbolicEnv(s, gate, cells, z3=z3, ctx=ctx)
        guard = env.bool_term(fe.edge.data_guard)
        for u in fe.edge.updates:
            env.update(u)
        sub = [(c, z3.IntVal(v, ctx)) for c, v in zip(cells, vals)]
        got_guard = z3.is_true(z3.simplify(z3.substitute(guard, *sub)))
        assert got_guard == fe.data_guard(tuple(vals))
        concrete = list(vals)
        for kind, _what, fn, _lo, _hi in fe.updates:
            fn(concrete)
        sym = [z3.simplify(z3.substitute(t, *sub)).as_long() for t in env.vals]
        assert sym == concrete
        assert z3.is_true(z3.simplify(z3.substitute(env.ok, *sub)))
        assert z3.is_true(z3.simplify(env.complete))


_FUNC = """<nta><declaration>int[0,5] n; int[0,3] k = 1;
{decl}</declaration>
<template><name>P</name><location id="a"><name>A</name></location><init ref="a"/>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">{upd}</label></transition>
</template><system>Q = P(); system Q;</system></nta>"""


def _run_once(decl: str, upd: str):
    from xml.sax.saxutils import escape

    from tafsm.semantics import ConcreteSemantics

    net = loads_uppaal(_FUNC.format(decl=escape(decl), upd=escape(upd)))
    s = System(net)
    sem = ConcreteSemantics(s)
    sem.enabled(sem.initial_states()[0])  # takes the edge: raises if its update fails
    return s, s.transitions(s.initial())


def test_function_range_error_is_a_range_error():
    with pytest.raises(RangeError):
        _run_once("void f() { n = 9; }", "f()")


def test_local_range_checked():
    with pytest.raises(RangeError, match="outside its range"):
        _run_once("void f() { int[0,2] x = 0; x = k + 5; }", "f()")


def test_unbounded_while_hits_the_loop_cap():
    with pytest.raises(SemanticsError, match=f"more than {LOOP_CAP}"):
        _run_once("void f() { int i = 0; while (k > 0) { i = 0; } }", "f()")


def test_reference_parameters_and_calls():
    s, js = _run_once(
        "void inc(int &v) { v++; }\nint twice(int x) { return 2 * x; }\n"
        "void g() { inc(n); inc(n); n = twice(n) - 1; }", "g()")
    (j,) = js
    assert s.describe_state(j.target)["vars"]["n"] == 3


def test_bool_and_ternary_and_bitwise_in_updates():
    s, js = _run_once("bool b; int[0,7] m;", "b = k > 0, m = (k ? 6 : 2) | 1, n = k <? 0 + 2")
    (j,) = js
    v = s.describe_state(j.target)["vars"]
    assert (v["b"], v["m"], v["n"]) == (1, 7, 1)


def test_loader_accepts_xml_paths():
    from tafsm.loader import load_model

    net = load_model(os.path.join(MODELS, "fischer.xml"))
    assert net.name == "fischer"


def test_query_comments():
    net = model("fischer")
    q = {x.id: x for x in net.queries}
    assert set(q) == {"ME1", "R1", "D1", "ME2"}
    assert q["ME2"].expected == "fails" and q["R1"].expected == "holds"


@pytest.mark.parametrize("name", ["train_gate", "features"])
def test_symbolic_execution_of_every_edge_matches_the_interpreter(name):
    """Differential test of SymbolicEnv against the interpreter on random discrete states:
    guards, updates (functions with loops, by-value arrays, references) and range errors."""
    import random

    z3 = pytest.importorskip("z3")
    net = model(name)
    s = System(net)
    rnd = random.Random(7)
    decls = {}
    for q, (off, d) in s.var_slots.items():
        for k in range(d.size or 1):
            decls[off + k] = (d.lo, d.hi)
    n = len(s.var_names)
    ctx = z3.Context()  # private: independent of whatever else uses Z3's default context
    cells = [z3.Int(f"v{i}", ctx) for i in range(n)]
    checked = 0
    for p in s.processes:
        for fe in p.edges:
            if fe.data_guard is None and not any(k == "effect" for k, *_ in fe.updates):
                continue
            for _ in range(6):
                vals = [rnd.randint(*decls[i]) for i in range(n)]
                sub = [(c, z3.IntVal(v, ctx)) for c, v in zip(cells, vals)]
                env = SymbolicEnv(s, p.index, cells, z3=z3, ctx=ctx)
                try:
                    want_guard = fe.data_guard(tuple(vals)) if fe.data_guard else True
                    concrete = list(vals)
                    for kind, _w, fn, _lo, _hi in fe.updates:
                        if kind == "effect":
                            fn(concrete)
                        elif kind == "assign":
                            off, size, idx, _b = _w
                            v = fn(concrete)
                            slot = off + (idx(concrete) if idx else 0)
                            assert _lo <= v <= _hi
                            concrete[slot] = v
                    failed = False
                except (RangeError, AssertionError):
                    failed = True
                g = env.bool_term(fe.edge.data_guard)
                for u in fe.edge.updates:
                    if not hasattr(u, "clock"):
                        env.update(u)
                ok = z3.is_true(z3.simplify(z3.substitute(env.ok, *sub)))
                assert ok == (not failed), (fe.id, vals)
                if not failed:
                    assert z3.is_true(z3.simplify(z3.substitute(g, *sub))) == bool(want_guard)
                    sym = [z3.simplify(z3.substitute(t, *sub)).as_long() for t in env.vals]
                    assert sym == concrete, (fe.id, vals)
                checked += 1
    assert checked > 10


def test_typedef_dimensions_and_select():
    text = """<nta><declaration>typedef int[0,2] id_t; chan c[id_t]; int[0,5] a[id_t];
</declaration><template><name>P</name><location id="a"><name>A</name></location><init ref="a"/>
<transition><source ref="a"/><target ref="a"/><label kind="select">i : id_t, j : int[0,1]</label>
<label kind="guard">a[i] &lt; 5</label><label kind="synchronisation">c[i]!</label>
<label kind="assignment">a[i] += j</label></transition></template>
<template><name>Q</name><location id="b"><name>B</name></location><init ref="b"/>
<transition><source ref="b"/><target ref="b"/><label kind="select">k : id_t</label>
<label kind="synchronisation">c[k]?</label></transition></template>
<system>system P, Q;</system></nta>"""
    net = loads_uppaal(text)
    assert net.channel("c").size == 3 and len(net.ints[0].initial_cells()) == 3
    assert len(net.template("P_tmpl").edges) == 6 and len(net.template("Q_tmpl").edges) == 3
    e = net.template("P_tmpl").edges[5]
    assert e.label() == "A -> A {a[2] < 5; c[2]!; a[2] = a[2] + 1}"


def test_global_functions_see_globals_template_functions_see_locals():
    text = """<nta><declaration>int[0,9] n = 1; int g() { return n; }</declaration>
<template><name>P</name><declaration>int[0,9] n = 5; int[0,9] r; int h() { return n; }
</declaration><location id="a"><name>A</name></location><init ref="a"/>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = g() + h()</label>
</transition></template><system>Q = P(); system Q;</system></nta>"""
    s = System(loads_uppaal(text))
    (j,) = s.transitions(s.initial())
    assert s.describe_state(j.target)["vars"] == {"n": 1, "Q.n": 5, "Q.r": 6}
