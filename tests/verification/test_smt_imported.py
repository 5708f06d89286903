"""The Z3 engine on imported UPPAAL models with C-like functions (``tests/io/models/*.xml``).

1. Agreement with the zone checker: every ``A[]`` / ``E<>`` query of every model's catalogue
   that the zone checker decides gets the same verdict from :func:`verification.smt.check`
   (parameters as the zone checker uses them: the defaults; these models have none), with a
   replayed trace or a re-checked certificate.  The engine used per query is the cheapest
   that concludes (``ENGINE``; the portfolio ``auto`` is the default); the rows in ``SLOW``
   need deep BMC (witnesses of 18-20 steps) or Spacer and take 10-60 s each on a shared
   2-core machine, so they run only with ``TAFSM_SLOW_TESTS=1``.
2. The encoding of C-like code agrees with the interpreter on random discrete states: the
   engine's per-schema enabledness, effects and error states against
   ``System.transitions``, and :class:`tafsm.functions.SymbolicEnv` (also in a private Z3
   context, as the certificate checker runs it) against the compiled functions, on a model
   that uses what the catalogue models do not (bitwise operators, shifts, references to cells
   with a variable index, early returns in loops, loops without a static bound, division).
3. Faithfulness at the edges: an out-of-range write, a static loop bound overrun, and a loop
   that needs more than the unrolling are never turned into a verdict.
4. Certificates re-check from scratch and SMT-LIB export works on these models.
"""

from __future__ import annotations

import functools
import glob
import os
import random
from fractions import Fraction

import pytest
import z3

from tafsm.errors import SemanticsError, TafsmError
from tafsm.io.uppaal import load_uppaal, loads_uppaal
from tafsm.runtime import replay
from tafsm.semantics import System, satisfies
from verification import smt, zones
from verification.certificates import recheck
from verification.evidence import PROVED, UNKNOWN, VIOLATED
from verification.smt.encode import Encoding

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, os.pardir, "io", "models")
FILES = sorted(glob.glob(os.path.join(MODELS, "*.xml")))
NAMES = [os.path.splitext(os.path.basename(f))[0] for f in FILES]
SLOW_OK = os.environ.get("TAFSM_SLOW_TESTS") == "1"

#: (model, query id) -> engine; default "auto".  k-induction (with the untimed-reachability
#: lemma) settles most proofs at once; BMC finds the witnesses without the portfolio's detours.
ENGINE = {
    ("broadcast", "B5"): "bmc",
    ("features", "F1"): "bmc", ("features", "F4"): "bmc", ("features", "F7"): "bmc",
    ("features", "F2"): "kind", ("features", "F3"): "kind", ("features", "F5"): "kind",
    ("features", "F6"): "kind",
    ("train_gate", "Q3"): "bmc", ("train_gate", "Q4"): "bmc",
    ("train_gate", "S1"): "kind", ("train_gate", "S2"): "kind", ("train_gate", "S3"): "kind",
    ("train_gate", "R1"): "kind",
    ("broadcast", "B1"): "kind", ("broadcast", "B3"): "kind", ("broadcast", "B4"): "kind",
    ("fischer", "D1"): "kind",
}
#: rows that need more than a few seconds (see the module docstring), with their budget in
#: Z3 resource units (deterministic: the verdicts cannot flip on a loaded machine; the wall
#: clock is only a loose guard)
SLOW = {("features", "F1"): 500_000_000, ("features", "F4"): 500_000_000,
        ("features", "F7"): 1_000_000_000, ("fischer", "ME1"): 250_000_000,
        ("fischer", "ME2"): 250_000_000}
GUARD = 1800.0


@functools.lru_cache(maxsize=None)
def _load(name: str):
    return load_uppaal(os.path.join(MODELS, f"{name}.xml"))


@functools.lru_cache(maxsize=None)
def _smt(name: str, qid: str):
    """The SMT result of one catalogue row (shared by the tests that look at it)."""
    net = _load(name)
    q = next(x for x in net.queries if x.id == qid)
    return smt.check(net, q, net.default_params(), engine=ENGINE.get((name, qid), "auto"),
                     rlimit=SLOW.get((name, qid), smt.DEFAULT_RLIMIT), time_limit=GUARD)


def _rows():
    out = []
    for name in NAMES:
        for q in _load(name).queries:
            if q.formula.lstrip().startswith(("A[]", "E<>")):
                marks = [] if (name, q.id) not in SLOW else [pytest.mark.skipif(
                    not SLOW_OK, reason="slow (deep BMC / Spacer): TAFSM_SLOW_TESTS=1")]
                out.append(pytest.param(name, q.id, id=f"{name}-{q.id}", marks=marks))
    return out


# ---- 1. agreement with the zone checker ---------------------------------------------------


@pytest.mark.parametrize("name,qid", _rows())
def test_smt_agrees_with_zones_on_the_catalogue(name, qid):
    net = _load(name)
    q = next(x for x in net.queries if x.id == qid)
    params = net.default_params()
    z = zones.check(net, q, params)
    assert z.status in (PROVED, VIOLATED), (qid, z.status, z.reason)
    r = _smt(name, qid)
    assert r.status in (PROVED, VIOLATED), (qid, r.status, r.reason)
    assert r.holds == z.holds, (qid, r.status, z.status)
    if r.trace is not None:
        assert r.replayed is True and replay(net, params, r.trace).ok
    else:
        assert r.certificate is not None and r.certificate["recheck"]["ok"]


def test_the_catalogues_are_covered():
    """Every A[] / E<> query is a row (none silently dropped); L1 (-->) is refused."""
    assert sorted(NAMES) == ["broadcast", "features", "fischer", "train_gate"]
    assert len(_rows()) == 5 + 7 + 4 + 8
    net = _load("train_gate")
    r = smt.check(net, next(q for q in net.queries if q.id == "L1"))
    assert r.status == UNKNOWN and "unsupported by smt engine" in r.reason


# ---- 2. the encoding of C-like code against the interpreter -------------------------------

EXTRA = """<nta><declaration>
int[-50,50] x; int[0,7] y; int[-100,100] r; int[0,3] a[4]; int[0,3] j; bool b;
int bits(int p, int q) { return ((p &amp; q) ^ (p | 3)) + (p &lt;&lt; (q % 4)) - (p &gt;&gt; (q % 3)) + (~p &amp; 7); }
int early(int n) { int i; for (i = 0; i &lt; 8; i++) { if (i * i &gt; n) return i; } return -1; }
void setref(int &amp;c, int v) { c = v; }
void twice(int &amp;c) { c += 1; c += 1; }
int loopy(int n) { int s = 0; int k = n; while (k &gt; 0) { s += k; k -= 2; } return s; }
int divs(int p, int q) { return p / q + p % q; }
void shift_arr() { int i; for (i = 0; i &lt; 3; i++) a[i] = a[i + 1]; a[3] = 0; }
void write_sym() { a[j] = x; }
bool anyp() { for (i : int[0,3]) if (a[i] &gt; 2) return true; return false; }
int pick(int v[4], int k) { return k &gt;= 0 &amp;&amp; k &lt; 4 ? v[k] : v[0] + v[1] * 2; }
int cnt(int m) { int c = 0; do { c++; m = m / 2; } while (m != 0); return c; }
</declaration><template><name>P</name><location id="a"><name>A</name></location>
<location id="h"><name>Hit</name></location><init ref="a"/>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = bits(x, y)</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = early(x)</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">setref(a[j], y % 4)</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">twice(a[j])</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = loopy(x)</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = divs(x, y)</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">shift_arr(), write_sym()</label></transition>
<transition><source ref="a"/><target ref="a"/><label kind="assignment">r = pick(a, x), j = cnt(y) - 1</label></transition>
<transition><source ref="a"/><target ref="h"/><label kind="guard">anyp() &amp;&amp; a[j] != 1 || x &lt;= 0 &amp;&amp; b</label></transition>
<transition><source ref="h"/><target ref="a"/><label kind="guard">(x &gt; 0 ? early(x) : bits(x, y)) == 3</label></transition>
</template><system>system P;</system></nta>"""


def _extra():
    return loads_uppaal(EXTRA, "extra.xml")


def _random_state(sysm: System, rnd: random.Random) -> tuple[tuple[int, ...], tuple[int, ...]]:
    locs = tuple(rnd.randrange(len(p.location_names)) for p in sysm.processes)
    vals = [0] * len(sysm.var_names)
    for off, d in sysm.var_slots.values():
        for k in range(d.size or 1):
            vals[off + k] = rnd.randint(d.lo, d.hi)
    return locs, tuple(vals)


def _num(t):
    t = z3.simplify(t if not isinstance(t, (bool, int)) else
                    (z3.BoolVal(t) if isinstance(t, bool) else z3.IntVal(t)))
    if z3.is_int_value(t):
        return t.as_long()
    assert z3.is_true(t) or z3.is_false(t), t
    return z3.is_true(t)


def _agree_on_states(net, n_states: int, seed: int) -> int:
    """The engine's encoding and the interpreter on ``n_states`` random discrete states."""
    rnd = random.Random(seed)
    checked = 0
    enc = Encoding(net, net.default_params())  # z3's main context, as the numerals below
    sysm = enc.system
    cur = enc.cur
    err = enc.error()
    for _ in range(n_states):
        locs, vals = _random_state(sysm, rnd)
        try:
            joints = sysm.transitions((locs, vals))
            sysm.invariant((locs, vals))
            # a failing update raises where its joint can be taken (clocks are 0 below)
            zero = (Fraction(0),) * sysm.dim
            raised = any(j.error is not None and satisfies(zero, j.guard) for j in joints)
            joints = [j for j in joints if j.error is None]
        except (SemanticsError, ValueError):
            raised = True
        sub = [(v, z3.IntVal(c)) for v, c in zip(cur.L + cur.V, locs + vals)]
        sub += [(x, z3.RealVal(0)) for x in cur.X[1:]]
        assert _num(z3.substitute(err, *sub)) is raised, (locs, vals)
        if raised:
            continue
        want = {j.ids: j.target[1] for j in joints}
        got = {}
        for sc in enc.schemas:
            if _num(enc.disc_enabled(sc, list(locs), list(vals))):
                nv, _resets, ok, _errs = enc.effects(sc, list(vals))
                assert _num(ok) is True, sc.describe()
                got[sc.ids] = tuple(_num(v) for v in nv)
        assert got == want, (locs, vals)
        checked += 1
    return checked


@pytest.mark.parametrize("name", NAMES + ["extra"])
def test_encoding_matches_the_interpreter_on_random_states(name):
    net = _extra() if name == "extra" else _load(name)
    assert _agree_on_states(net, 15 if name != "extra" else 25, seed=11) > 0


def _sym_vs_concrete(net, rounds: int, seed: int, ctx=None) -> int:
    """SymbolicEnv on symbolic cells (substituted afterwards) against the compiled updates of
    every edge: value of the guard, cells after the updates, ``ok`` iff no error, and the
    unrolling ``complete`` wherever the interpreter terminates."""
    from tafsm.functions import SymbolicEnv

    rnd = random.Random(seed)
    sysm = System(net)
    n = len(sysm.var_names)
    cells = [z3.Int(f"c{i}", ctx) for i in range(n)]
    done = 0
    for p in sysm.processes:
        for fe in p.edges:
            env = SymbolicEnv(sysm, p.index, cells, ctx=ctx)  # once per edge, then substituted
            g = env.bool(fe.edge.data_guard)
            for u in fe.edge.updates:
                if not hasattr(u, "clock"):
                    env.update(u)
            for _ in range(rounds):
                _, vals = _random_state(sysm, rnd)
                concrete = list(vals)
                try:
                    want_guard = fe.data_guard(tuple(vals)) if fe.data_guard else True
                    for kind, what, fn, lo, hi in fe.updates:
                        if kind == "effect":
                            fn(concrete)
                        elif kind == "assign":
                            off, _size, idx, _name = what
                            v = fn(concrete)
                            slot = off + (idx(concrete) if idx else 0)
                            if not (lo <= v <= hi and 0 <= slot - off < (_size or 1)):
                                raise SemanticsError("range")
                            concrete[slot] = v
                    failed = False
                except (SemanticsError, ValueError):
                    failed = True
                sub = [(c, z3.IntVal(v, ctx)) for c, v in zip(cells, vals)]

                def ev(t, sub=sub):  # type: ignore[no-untyped-def]
                    return _num(z3.substitute(t, *sub))

                assert ev(env.complete) is True, (fe.id, vals)
                assert ev(env.ok) is (not failed), (fe.id, vals)
                if not failed:
                    assert ev(g) is bool(want_guard), (fe.id, vals)
                    assert [ev(t) for t in env.vals] == concrete, (fe.id, vals)
                done += 1
    return done


def test_symbolic_executor_matches_the_interpreter_on_random_inputs():
    net = _extra()
    assert _sym_vs_concrete(net, 30, seed=3) >= 300
    # in a private context, as verification.certificates runs it
    assert _sym_vs_concrete(net, 10, seed=4, ctx=z3.Context()) >= 100


# ---- 3. faithfulness at the edges -------------------------------------------------------------


def _one(decl: str, guard: str = "", assign: str = ""):
    g = f'<label kind="guard">{guard}</label>' if guard else ""
    a = f'<label kind="assignment">{assign}</label>' if assign else ""
    return loads_uppaal(f"""<nta><declaration>{decl}</declaration><template><name>P</name>
<location id="a"><name>A</name></location><location id="h"><name>Hit</name></location>
<init ref="a"/><transition><source ref="a"/><target ref="a"/>{a}</transition>
<transition><source ref="a"/><target ref="h"/>{g}</transition></template>
<system>system P;</system><queries><query><formula>E&lt;&gt; P.Hit</formula></query>
</queries></nta>""")


@pytest.mark.parametrize("case,decl,guard,assign,zone,smt_reason", [
    ("out-of-range-write", "int[0,3] n; void inc() { n++; }", "n == 3 &amp;&amp; false", "inc()",
     UNKNOWN, "the semantics raises in a state reachable in 3 step(s): P: A -> A: inc()"),
    ("overflow-after-the-unrolling",  # the interpreter raises after 32763 iterations
     "int f() { int i = 5; while (i != 3) { i++; } return i; }",
     "f() == 3", "", UNKNOWN, "the semantics raises in a state reachable in 0 step(s)"),
    ("beyond-the-unrolling",
     "int[0,200] g = 100; int f() { int s = 0; while (s + 0 &lt; g) { s = s + 1; } return s; }",
     "f() == 100", "", PROVED, "the SMT encoding is incomplete in a state reachable in 0 step"),
])
def test_errors_and_unrolling_limits_are_never_verdicts(case, decl, guard, assign, zone,
                                                         smt_reason):
    net = _one(decl, guard, assign)
    z = zones.check(net, net.queries[0])
    assert z.status == zone, z.reason
    r = smt.check(net, net.queries[0], time_limit=GUARD)
    assert r.status == UNKNOWN and r.reason.startswith(smt_reason), r.reason
    if case == "beyond-the-unrolling":
        assert "data guard 'f() == 100'" in r.reason and "static bound" in r.reason
    else:
        assert "the interpreter:" in r.reason  # the interpreter's own message is quoted


def test_a_static_loop_bound_overrun_is_an_error_state():
    """The interpreter raises SemanticsError past a loop's static bound; the executor's ``ok``
    is false exactly there (and the unrolling is complete)."""
    from tafsm.functions import (CInt, FBin, FCall, FIncDec, FLocal, FModel, FNum, FType,
                                 FunctionDef, SBlock, SExpr, SLocal, SReturn, SWhile,
                                 SymbolicEnv)

    net = _one("int[0,5] g;", "g == 0")
    sysm = System(net)
    t = FType("int", 0, 10)
    i = FLocal("i", 0, t)
    body = SBlock((SLocal("i", 0, t, FNum(0)),
                   SWhile(FBin("<", i, FModel("g")), SExpr(FIncDec("++", False, i)), bound=2),
                   SReturn(i)))
    e = CInt(FCall(FunctionDef("f", None, t, (), body, 1), ()))
    run = e.compile(sysm, sysm._resolver(None, None, {}))
    g = z3.Int("g")
    env = SymbolicEnv(sysm, None, [g])
    v = env.int(e)
    for k in range(6):
        sub = (g, z3.IntVal(k))
        try:
            want = run([k])
        except SemanticsError:
            want = None
        assert _num(z3.substitute(env.complete, sub)) is True
        assert _num(z3.substitute(env.ok, sub)) is (want is not None), k
        if want is not None:
            assert _num(z3.substitute(v, sub)) == want == k


def test_a_reference_to_a_cell_with_a_variable_index():
    net = _one("int[0,3] a[3]; int[0,2] j = 1; void set(int &amp;x) { x = 2; }", "a[1] == 2",
               "set(a[j])")
    r = smt.check(net, net.queries[0], time_limit=GUARD)
    assert r.status == PROVED and r.replayed


# ---- 4. certificates and SMT-LIB ------------------------------------------------------------


def test_certificates_recheck_from_scratch():
    net = _load("train_gate")
    q = next(x for x in net.queries if x.id == "S2")  # A[] Gate.list[N] == 0
    r = _smt("train_gate", "S2")
    assert r.status == PROVED
    cert = r.certificate
    again = recheck(net, cert, q, {})
    assert again.ok and set(again.obligations.values()) == {"unsat"}
    # the checker is not fooled by a certificate for another property
    assert not recheck(net, cert, "A[] not Gate.Occ", {}).ok
    assert not recheck(net, cert, "E<> Gate.Occ", {}).ok
    weak = dict(cert, invariant="(assert true)")
    assert not recheck(net, weak, q, {}).ok


def test_smtlib_export_of_a_model_with_functions():
    net = _load("train_gate")
    text = smt.to_smtlib(net, "E<> Gate.Occ", {}, depth=2)
    assert "(check-sat)" in text
    s = z3.Solver(ctx=z3.Context())
    s.from_string(text)
    assert s.check() == z3.sat  # a witness of one step exists
    text = smt.to_smtlib(net, "E<> Train(0).Cross and Train(1).Cross", {}, depth=3)
    s = z3.Solver(ctx=z3.Context())
    s.from_string(text)
    assert s.check() == z3.unsat
    chc = smt.to_smtlib(net, "A[] Gate.list[N] == 0", {}, form="chc")
    assert "(set-logic HORN)" in chc


def test_a_function_model_error_is_reported_not_raised():
    """A construct the executor refuses (none are left in the supported subset) would come
    back as UNKNOWN "cannot encode ..."; here: every imported model encodes."""
    for name in NAMES:
        net = _load(name)
        try:
            Encoding(net, {}, ctx=z3.Context()).trans()
        except TafsmError as exc:  # pragma: no cover - a regression
            pytest.fail(f"{name}: {exc}")
