"""Soundness first: every bound contains dense samples and the exact MILP optimum."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from verification.nn.bab import Options, _Clock, _Search, bound_rows, check, output_bounds
from verification.nn.bounds import compute_node_bounds, milp_max
from verification.nn.vnnlib import Case, LinCon, Property

from ._nets import random_net


def _box(seed: int, n: int, width: float) -> tuple[np.ndarray, np.ndarray]:
    r = np.random.default_rng(seed + 99)
    c = r.uniform(-1, 1, n)
    w = width * (0.2 + r.random(n))
    return c - w, c + w


def _samples(net, lo, hi, n=4000, seed=0):  # type: ignore[no-untyped-def]
    r = np.random.default_rng(seed)
    X = lo + (hi - lo) * r.random((n, len(lo)))
    X = np.vstack([X, lo, hi, 0.5 * (lo + hi)])
    return net.evaluate(X)


@settings(max_examples=12)
@given(seed=st.integers(0, 10_000), width=st.floats(0.05, 1.0),
       hidden=st.lists(st.integers(2, 8), min_size=1, max_size=2),
       last_relu=st.booleans())
def test_interval_linear_lp_bounds_contain_samples(seed, width, hidden, last_relu):  # type: ignore[no-untyped-def]
    net = random_net([3, *hidden, 2], seed, contract=last_relu)
    lo, hi = _box(seed, 3, width)
    Y = _samples(net, lo, hi, seed=seed)
    widths = {}
    for m in ("interval", "linear", "lp"):
        L, U = output_bounds(net, lo, hi, m)
        assert np.all(Y >= L) and np.all(Y <= U), m
        widths[m] = float(np.sum(U - L))
    assert widths["lp"] <= widths["interval"] + 1e-9


@settings(max_examples=6)
@given(seed=st.integers(0, 10_000), width=st.floats(0.1, 0.8))
def test_complete_bracket_contains_milp_optimum_and_samples(seed, width):  # type: ignore[no-untyped-def]
    net = random_net([3, 6, 5, 1], seed)
    lo, hi = _box(seed, 3, width)
    Y = _samples(net, lo, hi, seed=seed)
    low, up = bound_rows(net, lo, hi, [[Fraction(1)]], [Fraction(0)], "complete",
                         Options(max_nodes=400))
    assert float(Y.max()) <= up
    # the exact MILP on the root agrees with the bracket
    s = _Search(net, tuple(Fraction(v) for v in lo), tuple(Fraction(v) for v in hi),
                [[Fraction(1)]], [Fraction(0)], [False], Options(), _Clock(60))
    nb = compute_node_bounds(net, s.l0, s.u0, s.obj, {})
    r = milp_max(net, nb.bounds, s.l0, s.u0, s.obj, {}, s.s_range(nb))
    assert r["status"] == 0
    assert low - 1e-6 <= r["value"] <= up + 1e-6
    assert up - low <= 1e-5 * (1 + abs(up))   # complete: the bracket closed


def _upper_prop(net, lo, hi, j, t):  # type: ignore[no-untyped-def]
    co = [Fraction(0)] * net.n_out
    co[j] = Fraction(-1)
    flo = tuple(Fraction(float(v)) for v in lo)
    fhi = tuple(Fraction(float(v)) for v in hi)
    # unsafe: Y_j >= t   <=>  -Y_j + t <= 0
    return Property(net.n_in, net.n_out, (Case(flo, fhi, (LinCon(tuple(co), Fraction(t)),)),))


@settings(max_examples=10)
@given(seed=st.integers(0, 10_000), frac=st.floats(-0.3, 0.3))
def test_check_verdicts_agree_with_exact_maximum(seed, frac):  # type: ignore[no-untyped-def]
    net = random_net([4, 6, 6, 2], seed)
    lo, hi = _box(seed, 4, 0.5)
    _, up = bound_rows(net, lo, hi, [[Fraction(1), Fraction(0)]], [Fraction(0)], "complete",
                         Options(max_nodes=400))
    t = up + frac * (1 + abs(up))
    r = check(net, _upper_prop(net, lo, hi, 0, t), Options(max_nodes=400))
    if r.status == "PROVED":
        assert t > up - 1e-6                          # never proved above the true maximum
        assert float(_samples(net, lo, hi)[:, 0].max()) < t
    elif r.status == "VIOLATED":
        ce = r.counterexample
        assert ce is not None
        x = np.array(ce.x)
        assert np.all(x >= lo) and np.all(x <= hi)
        assert net.evaluate(x)[0] >= t                # the counterexample replays
    if abs(frac) > 0.05:
        assert r.status != "UNKNOWN"                  # complete away from ties


def test_trust_milp_agrees_with_rigorous_mode() -> None:
    net = random_net([3, 8, 8, 1], 7)
    lo, hi = _box(7, 3, 0.6)
    low, up = bound_rows(net, lo, hi, [[Fraction(1)]], [Fraction(0)], "complete")
    for t in (up + 0.05, low - 0.05):
        p = _upper_prop(net, lo, hi, 0, t)
        a = check(net, p, Options(trust_milp=False)).status
        b = check(net, p, Options(trust_milp=True)).status
        assert a == b == ("PROVED" if t > up else "VIOLATED")


def test_results_are_deterministic() -> None:
    net = random_net([3, 8, 8, 1], 3)
    lo, hi = _box(3, 3, 0.5)
    _, up = bound_rows(net, lo, hi, [[Fraction(1)]], [Fraction(0)], "complete")
    p = _upper_prop(net, lo, hi, 0, up + 0.01)
    a, b = check(net, p).to_json(), check(net, p).to_json()
    for d in (a, b):
        d["stats"].pop("seconds")
        d["stats"].pop("cpu_seconds")
    assert a == b
