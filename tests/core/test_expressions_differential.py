"""The expression back-end layer agrees with itself: on random IR expressions, the concrete
semantics (:class:`tafsm.semantics.System`), the shared Z3 translation
(:class:`tafsm.expressions.z3terms.Translator`), the symbolic executor that uses it
(:class:`tafsm.functions.SymbolicEnv`) and the interval analysis
(:func:`tafsm.expressions.intervals.interval`) give the same answers."""

from __future__ import annotations

import itertools

import pytest
import z3
from hypothesis import given, settings
from hypothesis import strategies as st

from tafsm.dsl import NetworkBuilder
from tafsm.errors import SemanticsError
from tafsm.expr import And, BinOp, BoolConst, Cmp, IntConst, Neg, Not, Or, Ref
from tafsm.expressions import carith
from tafsm.expressions.intervals import TOP, interval, iv_div, iv_mod, select
from tafsm.expressions.z3terms import Leaf, Translator
from tafsm.functions import SymbolicEnv
from tafsm.semantics import System

RANGES = {"a": (-4, 4), "b": (-3, 5)}
ARR = (3, 0, 3)  # size, lo, hi
K = 3
T = (2, -1, 0)


def _network():
    net = NetworkBuilder("exprs")
    net.int("a", *RANGES["a"])
    net.int("b", *RANGES["b"])
    net.int("arr", ARR[1], ARR[2], size=ARR[0])
    net.const("K", K)
    net.const("T", T)
    t = net.template("P")
    t.location("l", initial=True)
    net.system(t)
    return net.build()


SYSTEM = System(_network())
RESOLVE = SYSTEM._resolver(None, None, {})


def _leaf_ref(name):
    return Ref(name, "const" if name in ("K", "T") else "int")


ints = st.recursive(
    st.one_of(
        st.integers(-6, 6).map(IntConst),
        st.sampled_from(["a", "b", "K"]).map(_leaf_ref),
    ),
    lambda sub: st.one_of(
        st.tuples(st.sampled_from("+-*/%"), sub, sub).map(lambda t: BinOp(*t)),
        sub.map(Neg),
        st.tuples(st.sampled_from(["arr", "T"]), sub).map(lambda t: _leaf_ref(t[0])[t[1]]),
    ),
    max_leaves=6,
)
bools = st.recursive(
    st.one_of(
        st.booleans().map(BoolConst),
        st.tuples(st.sampled_from(["<", "<=", "==", "!=", ">=", ">"]), ints, ints)
        .map(lambda t: Cmp(*t)),
    ),
    lambda sub: st.one_of(
        st.lists(sub, min_size=1, max_size=3).map(lambda xs: And(*xs)),
        st.lists(sub, min_size=1, max_size=3).map(lambda xs: Or(*xs)),
        sub.map(Not),
    ),
    max_leaves=5,
)
valuations = st.tuples(
    st.integers(*RANGES["a"]), st.integers(*RANGES["b"]),
    st.lists(st.integers(ARR[1], ARR[2]), min_size=ARR[0], max_size=ARR[0]),
)

class _Vocab:
    """Z3 symbols of the valuation in a private context, made per example: nothing depends on
    what else in the process uses (or interrupts) Z3's contexts."""

    def __init__(self):
        self.ctx = z3.Context()
        self.sym = {"a": z3.Int("a", self.ctx), "b": z3.Int("b", self.ctx)}
        self.cells = tuple(z3.Int(f"arr{k}", self.ctx) for k in range(ARR[0]))

    def leaf(self, name):
        if name in self.sym:
            return Leaf((self.sym[name],), (RANGES[name],))
        if name == "arr":
            return Leaf(self.cells, ((ARR[1], ARR[2]),) * ARR[0], True)
        if name == "K":
            return Leaf((K,), ((K, K),))
        return Leaf(T, tuple((x, x) for x in T), True)

    def subst(self, term, val):
        a, b, arr = val
        ctx = self.ctx
        pairs = [(self.sym["a"], z3.IntVal(a, ctx)), (self.sym["b"], z3.IntVal(b, ctx))]
        pairs += [(c, z3.IntVal(v, ctx)) for c, v in zip(self.cells, arr)]
        t = term if not isinstance(term, (bool, int)) else (
            z3.BoolVal(term, ctx) if isinstance(term, bool) else z3.IntVal(term, ctx))
        return z3.simplify(z3.substitute(t, *pairs))


def _bounds(name, idx):
    if name in RANGES:
        return RANGES[name]
    if name == "arr":
        return ARR[1], ARR[2]
    if name == "K":
        return K, K
    return select([(x, x) for x in T], idx or TOP)


def _cells(val):
    a, b, arr = val
    out = [0] * len(SYSTEM.var_names)
    out[SYSTEM.var_slots["a"][0]] = a
    out[SYSTEM.var_slots["b"][0]] = b
    for k, v in enumerate(arr):
        out[SYSTEM.var_slots["arr"][0] + k] = v
    return out


def _concrete(fn, vals):
    try:
        return fn(vals), True
    except SemanticsError:
        return None, False


@settings(max_examples=150, deadline=None, derandomize=True)
@given(ints, valuations)
def test_integer_expressions_agree(e, val):
    vals = _cells(val)
    want, ok = _concrete(SYSTEM.compile_int(e, RESOLVE), vals)
    voc = _Vocab()
    term, df, iv = Translator(voc.leaf).int_term(e)
    assert z3.is_true(voc.subst(df, val)) == ok, (str(e), val)
    env = SymbolicEnv(SYSTEM, None, vals, ctx=voc.ctx)
    got_sym = z3.simplify(env.int_term(e))
    assert z3.is_true(z3.simplify(env.ok)) == ok, (str(e), val)
    static = interval(e, _bounds)
    if ok:
        assert voc.subst(term, val).as_long() == want, (str(e), val)
        assert got_sym.as_long() == want, (str(e), val)
        for end, cmp in ((static[0], lambda x: x <= want), (static[1], lambda x: x >= want)):
            assert end is None or cmp(end), (str(e), val, static, want)
        assert (iv[0] is None or iv[0] <= want) and (iv[1] is None or want <= iv[1])


@settings(max_examples=120, deadline=None, derandomize=True)
@given(bools, valuations)
def test_conditions_agree(e, val):
    vals = _cells(val)
    want, ok = _concrete(SYSTEM.compile_bool(e, RESOLVE), vals)
    voc = _Vocab()
    term, df = Translator(voc.leaf).bool_term(e)
    assert z3.is_true(voc.subst(df, val)) == ok, (str(e), val)
    env = SymbolicEnv(SYSTEM, None, vals, ctx=voc.ctx)
    got_sym = z3.simplify(env.bool_term(e))
    assert z3.is_true(z3.simplify(env.ok)) == ok, (str(e), val)
    if ok:
        assert z3.is_true(voc.subst(term, val)) == want, (str(e), val)
        assert z3.is_true(got_sym) == want, (str(e), val)


@pytest.mark.parametrize("op", ["/", "%"])
def test_interval_division_is_sound_and_exact_at_the_corners(op):
    f = iv_div if op == "/" else iv_mod
    boxes = [(-5, 5), (-5, -1), (0, 7), (2, 2), (-3, 0), (1, 4)]
    for a, b in itertools.product(boxes, boxes):
        vals = [carith.c_arith(op, x, y) for x in range(a[0], a[1] + 1)
                for y in range(b[0], b[1] + 1) if y != 0]
        lo, hi = f(a, b)
        if not vals:
            continue
        assert lo <= min(vals) and max(vals) <= hi, (op, a, b)
        if op == "/":  # corners are exact for division
            assert (lo, hi) == (min(vals), max(vals)), (a, b)


def test_z3_c_division_matches_the_concrete_one():
    ctx = z3.Context()
    x, y = z3.Ints("x y", ctx)
    for a, b in itertools.product(range(-5, 6), [-3, -2, -1, 1, 2, 3]):
        for f, g in ((carith.z3_c_div, carith.c_div), (carith.z3_c_mod, carith.c_mod)):
            sub = ((x, z3.IntVal(a, ctx)), (y, z3.IntVal(b, ctx)))
            assert z3.simplify(z3.substitute(f(x, y), *sub)).as_long() == g(a, b)
            assert z3.simplify(f(z3.IntVal(a, ctx), b)).as_long() == g(a, b)
            assert f(a, b) == g(a, b)
