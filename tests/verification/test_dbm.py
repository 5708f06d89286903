"""Property tests of the DBM kernel against brute-force oracles on rational grids.

Oracle principle: a DBM denotes the conjunction of its constraints, which we
evaluate literally (vectorised with numpy) on all points of a grid of step
``1/S`` in ``[0, B]^k``.  Existential quantifiers (delays, reset values) are
resolved on a grid twice as fine, which is exact: the set of witnesses is an
interval whose endpoints lie on the coarse grid, so if non-empty it contains a
fine-grid point.  For completeness checks ("a witness point exists") we use
step ``1/4`` with at most 3 clocks: every elementary region (integer parts +
order of fractional parts) contains such a point, and zones with integer
constants are unions of elementary regions.
"""

from __future__ import annotations

import itertools
import os
import random
from fractions import Fraction
from functools import lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from verification import dbm
from verification.dbm import INF, LE_ZERO, bound

SETTINGS = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
# DBM_TEST_SCALE=20 multiplies every example budget (for occasional stress runs);
# the repository's "thorough" hypothesis profile implies a factor of 10.
SCALE = int(os.environ.get(
    "DBM_TEST_SCALE", "10" if os.environ.get("HYPOTHESIS_PROFILE") == "thorough" else "1"))


def ex(k: int) -> int:
    return k * SCALE


# ---------------------------------------------------------------------------
# Oracles
# ---------------------------------------------------------------------------


def max_const(*zs):
    return max([abs(r >> 1) for Z in zs for r in Z if r < INF] + [0])


def find_on_grids(n, K, small_B, pred):
    """Does ``pred`` (scaled points -> bool array, step 1/4) hold somewhere?

    Searches a small grid first, then the principled bound: a non-empty zone
    over k clocks whose constraints have constants ``|c| <= K`` has a point with
    coordinates ``<= k*K + 1`` (shortest-path potentials).  Returns ``None``
    when the large grid would be too big to enumerate (then: undecided).
    """
    if pred(grid(n, 4, small_B)).any():
        return True
    B = (n - 1) * K + 2
    if B <= small_B:
        return False
    if (4 * B + 1) ** (n - 1) > 400_000:
        return None
    return bool(pred(grid.__wrapped__(n, 4, B)).any())


@lru_cache(maxsize=64)
def grid(n: int, S: int, B: int) -> np.ndarray:
    """All points (scaled by S) of the grid of step 1/S in [0, B]^(n-1); column 0 = 0."""
    ax = range(S * B + 1)
    pts = np.array(list(itertools.product(ax, repeat=n - 1)), dtype=np.int64).reshape(-1, n - 1)
    return np.hstack([np.zeros((len(pts), 1), dtype=np.int64), pts])


def members(D, P: np.ndarray, S: int) -> np.ndarray:
    """Literal semantics of DBM D on scaled points P (coordinates = P / S)."""
    n = round(len(D) ** 0.5)
    ok = np.ones(len(P), dtype=bool)
    for i in range(n):
        for j in range(n):
            raw = D[i * n + j]
            if raw >= INF:
                continue
            c, nonstrict = raw // 2, raw % 2 == 1
            diff = P[:, i] - P[:, j]
            ok &= (diff <= S * c) if nonstrict else (diff < S * c)
    return ok


def shifted(P, d, clocks=None):
    Q = P.copy()
    if clocks is None:
        Q[:, 1:] += d
    else:
        Q[:, clocks] = d
    return Q


def oracle_up(Z, P, S, B):
    P2, ok = 2 * P, np.zeros(len(P), dtype=bool)
    for d in range(2 * S * B + 1):
        Q = shifted(P2, -d)
        ok |= (Q[:, 1:] >= 0).all(axis=1) & members(Z, Q, 2 * S)
    return ok


def oracle_down(Z, P, S, B, extra):
    P2, ok = 2 * P, np.zeros(len(P), dtype=bool)
    for d in range(2 * S * (B + extra) + 1):
        ok |= members(Z, shifted(P2, d), 2 * S)
    return ok


def oracle_free(Z, P, S, B, x, extra):
    P2, ok = 2 * P, np.zeros(len(P), dtype=bool)
    for t in range(2 * S * (B + extra) + 1):
        ok |= members(Z, shifted(P2, t, x), 2 * S)
    return ok


def lex_fw_nonempty(M: np.ndarray) -> np.ndarray:
    """Vectorised Floyd-Warshall over a batch (N, n, n) of raw DBMs; True = non-empty.

    Independent re-implementation (numpy, sentinel BIG) used by the aLU oracle.
    """
    BIG = np.int64(1 << 40)
    M = M.copy()
    n = M.shape[1]
    for k in range(n):
        a = M[:, :, k:k + 1]
        b = M[:, k:k + 1, :]
        s = a + b - ((a | b) & 1)
        s = np.where((a >= BIG) | (b >= BIG), BIG, s)
        M = np.minimum(M, s)
    diag = M[:, np.arange(n), np.arange(n)]
    return (diag >= 1).all(axis=1)


def oracle_alu(Z2, P, S, L, U):
    """For each scaled point v in P: does some v' in Z2 LU-simulate v (v <=_LU v')?

    v <=_LU v' iff per clock: v'=v, or L < v' < v, or U < v < v' (Behrmann et al.).
    The set of such v' is a box; box ∩ Z2 is decided by an exact Floyd-Warshall.
    """
    n = round(len(Z2) ** 0.5)
    BIG = 1 << 40
    base = np.array([BIG if r >= INF else 2 * S * (r // 2) + r % 2 for r in Z2],
                    dtype=np.int64).reshape(n, n)
    M = np.broadcast_to(base, (len(P), n, n)).copy()
    for x in range(1, n):
        vx = P[:, x]
        if L[x] >= 0:
            lo = np.where(vx > S * L[x], 2 * (-S * L[x]), 2 * (-vx) + 1)  # v'>L  |  v'>=v
        else:
            lo = np.full(len(P), 1)  # v' >= 0
        M[:, 0, x] = np.minimum(M[:, 0, x], lo)
        if U[x] >= 0:
            hi = np.where(vx > S * U[x], BIG, 2 * vx + 1)  # none  |  v' <= v
            M[:, x, 0] = np.minimum(M[:, x, 0], hi)
    return lex_fw_nonempty(M)


# ---------------------------------------------------------------------------
# Random zones
# ---------------------------------------------------------------------------

MAXC = 3


def random_op(rnd, n):
    """One random operation (uniform choices; richer zones than hypothesis' own biases)."""
    k = rnd.randrange(9)
    i, j = rnd.sample(range(n), 2)
    if k <= 1:
        return ("constrain", (i, j), rnd.randint(-MAXC, MAXC), rnd.random() < 0.5)
    if k <= 4:
        return ("cut", (i, j), rnd.random(), rnd.random() < 0.5)
    if k <= 6:
        return ("up",)
    if k == 7:
        return ("reset", rnd.randrange(1, n), rnd.choice((0, 0, 1, 2, 3)))
    return rnd.choice([("down",), ("free", rnd.randrange(1, n))])


def cut_constant(D, i, j, u, strict):
    """Constant inside the current range [lo, hi] of x_i - x_j (u in [0, 1))."""
    n = dbm.dim_of(D)
    hi, lo = D[i * n + j], D[j * n + i]
    lo = -(lo >> 1) if lo < INF else None
    hi = (hi >> 1) if hi < INF else None
    if lo is None and hi is None:
        lo, hi = 0, MAXC
    elif lo is None:
        lo = hi - MAXC
    elif hi is None:
        hi = lo + MAXC
    c = max(-2 * MAXC, min(2 * MAXC, lo + int(u * max(hi - lo, 1))))  # usually tightens
    return c, strict and c > lo


def apply_op(D, op):
    kind = op[0]
    if kind == "constrain":
        (i, j), c, strict = op[1], op[2], op[3]
        return dbm.constrain(D, i, j, bound(c, strict))
    if kind == "cut":
        (i, j), u, strict = op[1], op[2], op[3]
        c, strict = cut_constant(D, i, j, u, strict)
        return dbm.constrain(D, i, j, bound(c, strict))
    if kind == "up":
        return dbm.up(D)
    if kind == "down":
        return dbm.down(D)
    if kind == "reset":
        return dbm.reset(D, op[1], op[2])
    if kind == "free":
        return dbm.free(D, op[1])
    raise AssertionError(op)


@st.composite
def zones(draw, n=None, max_ops=10):
    if n is None:
        n = draw(st.integers(2, 4))
    rnd = random.Random(draw(st.integers(0, 2**32)))
    D = dbm.zero(n) if rnd.random() < 0.6 else dbm.universe(n)
    for _ in range(rnd.randint(2, max_ops)):
        D2 = apply_op(D, random_op(rnd, n))
        if D2 is not None:
            D = D2
    return D


@st.composite
def zone_and_op(draw):
    n = draw(st.integers(2, 4))
    rnd = random.Random(draw(st.integers(0, 2**32)))
    return draw(zones(n)), random_op(rnd, n)


@st.composite
def zone_pair(draw):
    n = draw(st.integers(2, 4))
    return draw(zones(n)), draw(zones(n))


def lu_vec(n):
    return st.lists(st.integers(-1, MAXC), min_size=n, max_size=n).map(lambda v: [0] + v[1:])


@st.composite
def zone_lu(draw, pair=False):
    n = draw(st.integers(2, 4))
    Z = draw(zones(n))
    L, U = draw(lu_vec(n)), draw(lu_vec(n))
    if pair:
        return Z, draw(zones(n)), L, U
    return Z, L, U


def dimn(D):
    return dbm.dim_of(D)


# ---------------------------------------------------------------------------
# Bounds
# ---------------------------------------------------------------------------


def test_bound_encoding():
    assert bound(3, False) == 7 and bound(3, True) == 6 and LE_ZERO == bound(0, False) == 1
    for c in range(-5, 6):
        for s in (False, True):
            r = bound(c, s)
            assert dbm.bound_value(r) == c and dbm.bound_is_strict(r) == s
    assert dbm.bound_value(INF) == INF and dbm.bound_is_strict(INF)
    # order on raw values = tightness order
    assert bound(2, True) < bound(2, False) < bound(3, True)


@given(st.integers(-20, 20), st.booleans(), st.integers(-20, 20), st.booleans())
def test_add_bounds(c1, s1, c2, s2):
    r = dbm.add_bounds(bound(c1, s1), bound(c2, s2))
    assert r == bound(c1 + c2, s1 or s2)
    assert dbm.add_bounds(INF, bound(c1, s1)) == INF == dbm.add_bounds(bound(c1, s1), INF)


# ---------------------------------------------------------------------------
# Canonical form
# ---------------------------------------------------------------------------


@st.composite
def raw_dbms(draw):
    n = draw(st.integers(1, 4))
    entries = st.one_of(st.just(INF), st.builds(bound, st.integers(-3, 3), st.booleans()))
    d = draw(st.lists(entries, min_size=n * n, max_size=n * n))
    return n, d


@settings(max_examples=ex(200), **SETTINGS)
@given(raw_dbms())
def test_close_matches_semantics(nd):
    n, d = nd
    D = dbm.close(d)
    if n == 1:
        assert (D is None) == (d[0] < LE_ZERO)
        return
    P = grid(n, 4, 3 * (n - 1) + 1)  # a non-empty system has a point this small
    ref = members(d, P, 4)
    if D is None:
        assert not ref.any()
        assert dbm.is_empty(d)
    else:
        assert dbm.is_canonical(D)
        assert (members(D, P, 4) == ref).all()
        assert ref.any()  # a non-empty integer zone has a point on the 1/4 grid
        assert dbm.close(D) == D


@st.composite
def big_raw_dbms(draw):
    n = draw(st.integers(1, 13))
    rnd = random.Random(draw(st.integers(0, 2**32)))
    p_inf, p_neg = rnd.random(), rnd.random() * 0.5
    d = [INF if rnd.random() < p_inf else
         bound(rnd.randint(-6, 0) if rnd.random() < p_neg else rnd.randint(0, 12), rnd.random() < .5)
         for _ in range(n * n)]
    return n, d


@settings(max_examples=ex(300), **SETTINGS)
@given(big_raw_dbms())
def test_close_kernels_agree(nd):
    """The numpy kernel (large dims) and the pure-Python kernel give identical results."""
    n, d = nd
    a, b = dbm._close_python(d, n), dbm._close_numpy(d, n)
    assert a == b
    if a is not None and n <= 8:
        assert dbm.is_canonical(a)
    # incremental constrain == full closure at every dimension
    if a is not None and n >= 2:
        i, j = 1, 0
        r = bound(3, True)
        ref = dbm.close([min(x, r) if k == i * n + j else x for k, x in enumerate(a)])
        assert dbm.constrain(a, i, j, r) == ref


@settings(max_examples=ex(100), **SETTINGS)
@given(zones())
def test_generated_zones_canonical(D):
    assert dbm.is_canonical(D)
    assert dbm.close(D) == D
    assert not dbm.is_empty(D) and not dbm.is_empty(D, canonical=True)
    assert dbm.key(D) is D and hash(D) == hash(tuple(D))


def test_basic_zones():
    for n in (1, 2, 4):
        assert dbm.is_canonical(dbm.zero(n)) and dbm.is_canonical(dbm.universe(n))
        assert dbm.includes(dbm.universe(n), dbm.zero(n))
        assert dbm.up(dbm.universe(n)) == dbm.universe(n)
        assert dbm.down(dbm.zero(n)) == dbm.zero(n)
    assert dbm.is_empty(None)
    assert dbm.EMPTY is None


# ---------------------------------------------------------------------------
# Operations vs oracle
# ---------------------------------------------------------------------------

B_OPS = 5


@settings(max_examples=ex(300), **SETTINGS)
@given(zone_and_op())
def test_operation_semantics(zo):
    Z, op = zo
    n = dimn(Z)
    S = 2
    P = grid(n, S, B_OPS)
    inZ = members(Z, P, S)
    ext = max_const(Z) + 3  # witnesses (delays, clock values) never need more
    R = apply_op(Z, op)
    kind = op[0]
    if kind == "cut":
        kind, op = "constrain", ("constrain", op[1], *cut_constant(Z, *op[1], op[2], op[3]))
    if kind == "constrain":
        (i, j), c, strict = op[1], op[2], op[3]
        diff = P[:, i] - P[:, j]
        ref = inZ & ((diff < S * c) if strict else (diff <= S * c))
        # satisfies() is decided exactly on the finer 1/4 grid
        sat_ref = find_on_grids(
            n, max_const(Z) + abs(c) + 1, ext,
            lambda Q: members(Z, Q, 4) & (((Q[:, i] - Q[:, j]) < 4 * c) if strict
                                          else ((Q[:, i] - Q[:, j]) <= 4 * c)))
        sat = dbm.satisfies(Z, i, j, bound(c, strict))
        assert sat == sat_ref or sat_ref is None
        assert (R is None) == (not sat)
        if R is None:
            assert not ref.any()
            return
    elif kind == "up":
        ref = oracle_up(Z, P, S, B_OPS)
    elif kind == "down":
        ref = oracle_down(Z, P, S, B_OPS, ext)
    elif kind == "free":
        ref = oracle_free(Z, P, S, B_OPS, op[1], ext)
    elif kind == "reset":
        x, m = op[1], op[2]
        ref = oracle_free(Z, P, S, B_OPS, x, ext) & (P[:, x] == S * m)
    assert dbm.is_canonical(R)
    assert (members(R, P, S) == ref).all()


@settings(max_examples=ex(200), **SETTINGS)
@given(zone_pair())
def test_intersect_includes(pair):
    Z1, Z2 = pair
    n = dimn(Z1)
    P = grid(n, 4, max_const(Z1, Z2) + 3)
    m1, m2 = members(Z1, P, 4), members(Z2, P, 4)
    R = dbm.intersect(Z1, Z2)
    ref_full = dbm.close(list(map(min, Z1, Z2)))
    assert R == ref_full
    if R is None:
        assert not (m1 & m2).any()
    else:
        assert dbm.is_canonical(R)
        assert (members(R, P, 4) == (m1 & m2)).all()
        assert dbm.intersects(Z1, Z2)
    K = max_const(Z1, Z2) + 1
    for A, B, mA, mB in ((Z1, Z2, m1, m2), (Z2, Z1, m2, m1)):
        inc = dbm.includes(A, B)
        if inc:  # soundness
            assert not (mB & ~mA).any()
        else:  # completeness: a point of B outside A exists
            w = find_on_grids(n, K, max_const(Z1, Z2) + 3,
                              lambda Q, A=A, B=B: members(B, Q, 4) & ~members(A, Q, 4))
            assert w in (True, None)
        assert dbm.equal(A, B) == (inc and dbm.includes(B, A))
    assert dbm.includes(Z1, None) and not dbm.includes(None, Z1) and dbm.includes(None, None)


@settings(max_examples=ex(100), **SETTINGS)
@given(zones(), st.data())
def test_constrain_variants(Z, data):
    n = dimn(Z)
    if n < 2:
        return
    cons = data.draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1),
                                        st.builds(bound, st.integers(-MAXC, MAXC), st.booleans()))
                              .filter(lambda t: t[0] != t[1]), max_size=4))
    d = list(Z)
    for i, j, r in cons:
        d[i * n + j] = min(d[i * n + j], r)
    ref = dbm.close(d)
    assert dbm.constrain_all(Z, cons) == ref
    seq = Z
    for i, j, r in cons:
        seq = dbm.constrain(seq, i, j, r)
        if seq is None:
            break
    assert seq == ref
    if cons:
        i, j, r = cons[0]
        d1 = list(Z)
        d1[i * n + j] = min(d1[i * n + j], r)
        assert dbm.close_ij(d1, i, j) == dbm.close(d1)
    assert dbm.from_constraints(n, cons) == dbm.close(
        [min([u] + [r for i, j, r in cons if i * n + j == k]) for k, u in enumerate(dbm.universe(n))])


@settings(max_examples=ex(100), **SETTINGS)
@given(zones())
def test_sup_inf_and_points(Z):
    n = dimn(Z)
    P = grid(n, 4, max_const(Z) + 3)
    inZ = members(Z, P, 4)
    pts = P[inZ]
    K, B0 = max_const(Z) + 1, max_const(Z) + 3

    def somewhere(cond):  # some point of Z satisfies cond (a predicate on scaled coordinates)
        return find_on_grids(n, K, B0, lambda Q: members(Z, Q, 4) & cond(Q))

    for x in range(1, n):
        v, strict = dbm.sup(Z, x)
        if v != INF:
            assert (pts[:, x] <= 4 * v).all()
            if strict:  # supremum approached, not attained: some point in (v - 1, v)
                assert not (pts[:, x] == 4 * v).any()
                assert somewhere(lambda Q, x=x, v=v: (Q[:, x] > 4 * v - 4) & (Q[:, x] < 4 * v)) in (
                    True, None)
            else:
                assert somewhere(lambda Q, x=x, v=v: Q[:, x] == 4 * v) in (True, None)
        lo, lstrict = dbm.inf(Z, x)
        assert (pts[:, x] >= 4 * lo).all()
        if lstrict:
            assert not (pts[:, x] == 4 * lo).any()
        else:
            assert somewhere(lambda Q, x=x, lo=lo: Q[:, x] == 4 * lo) in (True, None)
    # contains_point agrees with the literal semantics
    idx = np.linspace(0, len(P) - 1, 200).astype(int)
    for k in idx:
        v = tuple(Fraction(int(c), 4) for c in P[k])
        assert dbm.contains_point(Z, v) == bool(inZ[k])


# ---------------------------------------------------------------------------
# Extrapolations and aLU subsumption
# ---------------------------------------------------------------------------


@settings(max_examples=ex(300), **SETTINGS)
@given(zone_lu())
def test_extrapolations(zlu):
    Z, L, U = zlu
    M = [0] + [max(a, b) for a, b in zip(L[1:], U[1:])]
    em = dbm.extra_m(Z, M)
    el = dbm.extra_lu(Z, L, U)
    ep = dbm.extra_lu_plus(Z, L, U)
    epm = dbm.extra_lu_plus(Z, M, M)
    for E in (em, el, ep, epm):
        assert dbm.is_canonical(E)
        assert dbm.includes(E, Z)  # over-approximation
    # Extra_M <= Extra_LU <= Extra+_LU   (with M = max(L, U))
    assert dbm.includes(el, em) and dbm.includes(ep, el) and dbm.includes(epm, em)
    # all are below the aLU abstraction: E is LU-simulated by Z
    assert dbm.alu_included(ep, Z, L, U)
    assert dbm.alu_included(el, Z, L, U)
    assert dbm.alu_included(em, Z, M, M) and dbm.alu_included(epm, Z, M, M)
    # idempotence
    assert dbm.extra_m(em, M) == em
    assert dbm.extra_lu(el, L, U) == el
    assert dbm.extra_lu_plus(ep, L, U) == ep


def test_extrapolation_examples():
    # x >= 5 with M(x) = 2: becomes x > 2
    Z = dbm.constrain(dbm.up(dbm.zero(2)), 0, 1, bound(-5, False))
    assert dbm.to_str(dbm.extra_m(Z, [0, 2])) == "x1>2"
    # upper bound beyond L is dropped, lower bound kept
    Z = dbm.constrain(dbm.up(dbm.zero(2)), 1, 0, bound(4, False))
    assert dbm.extra_lu_plus(Z, [0, 3], [0, 10]) == dbm.universe(2)
    assert dbm.extra_lu_plus(Z, [0, 4], [0, 10]) == Z
    # clock without constants is freed entirely
    Z = dbm.constrain(dbm.up(dbm.zero(3)), 1, 0, bound(1, False))
    assert dbm.extra_m(Z, [0, 5, -1]) == dbm.from_constraints(3, [(1, 0, bound(1, False))])
    assert dbm.extra_lu_plus(Z, [0, 5, -1], [0, 5, -1]) == dbm.extra_m(Z, [0, 5, -1])


@settings(max_examples=ex(300), **SETTINGS)
@given(zone_lu(pair=True))
def test_alu_against_bruteforce(zz):
    Z1, Z2, L, U = zz
    n = dimn(Z1)
    S, B = 4, max_const(Z1, Z2) + 3
    P = grid(n, S, B)
    pts = P[members(Z1, P, S)]
    sim = oracle_alu(Z2, pts, S, L, U)
    res = dbm.alu_included(Z1, Z2, L, U)
    if res:  # soundness: every point of Z1 is simulated by a point of Z2
        assert sim.all(), pts[~sim][:3]
    elif sim.all():  # completeness: look for a non-simulated point further out
        K = max(max_const(Z1, Z2), *L, *U) * 2 + 1
        w = find_on_grids(n, K, B, lambda Q: ~oracle_alu(Z2, Q, S, L, U) & members(Z1, Q, S))
        assert w in (True, None)
    if dbm.includes(Z2, Z1):
        assert res


@settings(max_examples=ex(80), **SETTINGS)
@given(zone_lu())
def test_extra_below_alu_bruteforce(zlu):
    Z, L, U = zlu
    n = dimn(Z)
    S, B = 4, (6 if n <= 3 else 4)
    P = grid(n, S, B)
    for E in (dbm.extra_lu_plus(Z, L, U), dbm.extra_lu(Z, L, U)):
        pts = P[members(E, P, S)]
        assert oracle_alu(Z, pts, S, L, U).all()


def test_alu_examples():
    up0 = dbm.up(dbm.zero(2))
    x_le = lambda c: dbm.constrain(up0, 1, 0, bound(c, False))
    # with L(x) = 2 (lower-bound guards up to 2) every x <= c with c > 2 is simulated by x <= 3
    assert dbm.alu_included(x_le(5), x_le(3), [0, 2], [0, 2])
    assert not dbm.alu_included(x_le(5), x_le(2), [0, 2], [0, 2])
    assert not dbm.alu_included(x_le(5), x_le(3), [0, 4], [0, 4])
    assert dbm.alu_included(None, x_le(1), [0, 1], [0, 1])
    assert not dbm.alu_included(x_le(1), None, [0, 1], [0, 1])
    # no constants at all: everything is simulated by anything
    assert dbm.alu_included(dbm.universe(3), dbm.zero(3), [0, -1, -1], [0, -1, -1])


# ---------------------------------------------------------------------------
# Concrete points
# ---------------------------------------------------------------------------


@settings(max_examples=ex(150), **SETTINGS)
@given(zones())
def test_sample(Z):
    v = dbm.sample(Z)
    assert len(v) == dimn(Z) and v[0] == 0
    assert all(isinstance(c, Fraction) for c in v)
    assert dbm.contains_point(Z, v)
    assert dbm.sample(Z) == v  # deterministic
    assert max(c.denominator for c in v) <= 12


@settings(max_examples=ex(200), **SETTINGS)
@given(zones(), st.data())
def test_delay_interval_exact(Z, data):
    n = dimn(Z)
    v = (Fraction(0),) + tuple(Fraction(data.draw(st.integers(0, 24)), 4) for _ in range(n - 1))
    iv = dbm.delay_interval(Z, v)
    # brute force on the 1/8 grid (endpoints of the true interval lie on the 1/4 grid)
    ds = [Fraction(k, 8) for k in range(8 * (max_const(Z) + 3))]
    inside = [dbm.contains_point(Z, tuple([Fraction(0)] + [c + d for c in v[1:]])) for d in ds]
    if iv is None:
        assert not any(inside)
        return
    lo, ls, hi, hs = iv

    def in_iv(d):
        return (d > lo or (d == lo and not ls)) and (hi >= INF or d < hi or (d == hi and not hs))

    assert [in_iv(d) for d in ds] == inside
    shift = lambda d: tuple([Fraction(0)] + [c + d for c in v[1:]])
    assert dbm.contains_point(Z, shift(lo)) == (not ls)
    if hi < INF:
        assert dbm.contains_point(Z, shift(hi)) == (not hs)
    d = dbm.simplest_in(*iv)
    assert in_iv(d) and dbm.contains_point(Z, shift(d))


def test_simplest_in():
    F = Fraction
    assert dbm.simplest_in(F(1), True, F(2), True) == F(3, 2)
    assert dbm.simplest_in(F(1), False, F(2), True) == 1
    assert dbm.simplest_in(F(1), True, INF, True) == 2
    assert dbm.simplest_in(F(1, 2), True, F(1), True) == F(2, 3)
    assert dbm.simplest_in(F(7, 3), False, F(7, 3), False) == F(7, 3)
    with pytest.raises(ValueError):
        dbm.simplest_in(F(1), True, F(1), False)


def _simplest_by_denominators(lo, ls, hi, hs):
    """The definition: try denominators 1, 2, ... and the least numerator for each."""
    q = 1
    while True:
        t = lo * q
        p = t.numerator // t.denominator
        if p < t or ls:
            p += 1
        cand = Fraction(p, q)
        if hi >= INF or cand < hi or (cand == hi and not hs):
            return cand
        q += 1


def test_simplest_in_matches_definition():
    import random

    rnd = random.Random(7)
    for _ in range(2000):
        a = Fraction(rnd.randint(0, 300), rnd.randint(1, 40))
        b = a + Fraction(rnd.randint(0, 30), rnd.randint(1, 50))
        ls, hs = rnd.random() < 0.5, rnd.random() < 0.5
        if a == b and (ls or hs):
            continue
        assert dbm.simplest_in(a, ls, b, hs) == _simplest_by_denominators(a, ls, b, hs)
        assert dbm.simplest_in(a, ls, INF, hs) == _simplest_by_denominators(a, ls, INF, hs)
    # logarithmic, not linear, in the denominator
    assert dbm.simplest_in(Fraction(93911, 1806), True, 52, True) == Fraction(52 * 1807 - 1, 1807)
    assert dbm.simplest_in(Fraction(10**30 - 1, 10**30), True, 1, True).denominator > 10**30


# ---------------------------------------------------------------------------
# Printing
# ---------------------------------------------------------------------------


@settings(max_examples=ex(60), **SETTINGS)
@given(zones())
def test_constraints_roundtrip(Z):
    n = dimn(Z)
    assert dbm.from_constraints(n, dbm.constraints(Z)) == Z
    mins = dbm.constraints(Z, minimal=True)
    assert dbm.from_constraints(n, mins) == Z
    assert set(mins) <= set(dbm.constraints(Z))
    assert isinstance(dbm.to_str(Z), str)


def test_to_str():
    n = 3
    Z = dbm.from_constraints(n, [(1, 0, bound(3, False)), (2, 1, bound(2, True))])
    assert dbm.to_str(Z, ["x", "y"]) == "x<=3 && y-x<2"
    assert dbm.to_str(Z, ["", "x", "y"], minimal=False) == "x<=3 && x-y>-2 && x-y<=3 && y<5"
    assert dbm.to_str(dbm.universe(3)) == "true"
    assert dbm.to_str(None) == "false"
    assert dbm.to_str(dbm.zero(2)) == "x1==0"
    Z = dbm.from_constraints(3, [(1, 2, bound(3, False)), (2, 1, bound(-1, True))])
    assert dbm.to_str(Z, ["x", "y"]) == "x-y>1 && x-y<=3"
    with pytest.raises(ValueError):
        dbm.to_str(Z, ["x"])


# ---------------------------------------------------------------------------
# Boundary cases (strictness at the constant) that random generation rarely hits
# ---------------------------------------------------------------------------


def test_boundary_cases():
    F = Fraction
    fc = dbm.from_constraints
    # aLU: x1 > 1 vs x2 - x1 <= 1 with L(x2) = 2: points with large x2 are simulated
    # by lowering x2 into (2, x1 + 1], which is non-empty since x1 > 1.
    Z1 = fc(3, [(0, 1, bound(-1, True))])
    Z2 = fc(3, [(2, 1, bound(1, False))])
    P = grid(3, 4, 8)
    pts = P[members(Z1, P, 4)]
    for L2, expected in ((2, True), (3, False)):
        L, U = [0, -1, L2], [0, 5, -1]
        assert dbm.alu_included(Z1, Z2, L, U) == expected
        assert oracle_alu(Z2, pts, 4, L, U).all() == expected
    # Extra_M on a diagonal: x1 - x2 >= 5 becomes x1 - x2 > 2 when M = 2
    Z = fc(3, [(2, 1, bound(-5, False))])
    assert dbm.extra_m(Z, [0, 2, 2]) == fc(3, [(2, 1, bound(-2, True))])
    assert dbm.extra_lu_plus(Z, [0, 2, 2], [0, 2, 2]) == fc(3, [(0, 1, bound(-2, True))])
    # intersection with the strict version of the same bound
    Z1, Z2 = fc(2, [(1, 0, bound(2, False))]), fc(2, [(1, 0, bound(2, True))])
    assert dbm.intersect(Z1, Z2) == Z2 and dbm.includes(Z1, Z2) and not dbm.includes(Z2, Z1)
    # sampling just above a strict lower bound
    assert dbm.sample(fc(2, [(0, 1, bound(0, True)), (1, 0, bound(1, True))])) == (0, F(1, 2))
    assert dbm.sample(fc(2, [(0, 1, bound(0, True))])) == (0, 1)
    assert dbm.sample(fc(3, [(1, 2, bound(0, True)), (1, 0, bound(1, False))])) == (0, 0, 1)
    # delays: strict diagonal violated exactly at the constant
    Z = fc(3, [(1, 2, bound(1, True))])
    assert dbm.delay_interval(Z, (0, 1, 0)) is None
    assert dbm.delay_interval(Z, (0, F(1, 2), 0)) == (0, False, INF, True)
    # satisfies at the boundary
    Z = fc(2, [(1, 0, bound(2, False))])
    assert dbm.satisfies(Z, 0, 1, bound(-2, False)) and not dbm.satisfies(Z, 0, 1, bound(-2, True))
