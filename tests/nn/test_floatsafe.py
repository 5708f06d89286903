"""The float64 evaluation margin bounds the true rounding error (exact rational reference)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from verification.nn.floatsafe import eval_error_bound, frac_down, frac_up, input_boxes

from ._nets import random_net


def _exact(net, x):  # type: ignore[no-untyped-def]
    z = [Fraction(float(v)) for v in x]
    for op, v in net.pre:
        z = [_op(op, a, Fraction(float(c))) for a, c in zip(z, v)]
    for L in net.layers:
        z = [sum((Fraction(float(w)) * a for w, a in zip(row, z)), Fraction(float(b)))
             for row, b in zip(L.W, L.b)]
        if L.relu:
            z = [max(a, Fraction(0)) for a in z]
    for op, v in net.post:
        z = [_op(op, a, Fraction(float(c))) for a, c in zip(z, v)]
    return z


def _op(op, a, c):  # type: ignore[no-untyped-def]
    return {"sub": a - c, "add": a + c, "mul": a * c, "div": a / c}[op]


def test_margin_covers_float64_rounding() -> None:
    net = random_net([4, 7, 7, 3], 11)
    lo, hi = -np.ones(4), np.ones(4)
    E = eval_error_bound(net, lo, hi)
    r = np.random.default_rng(0)
    worst = np.zeros(3)
    for _ in range(60):
        x = lo + (hi - lo) * r.random(4)
        y = net.evaluate(x)
        ex = _exact(net, x)
        err = np.array([abs(Fraction(float(a)) - b) for a, b in zip(y, ex)], dtype=float)
        worst = np.maximum(worst, err)
        assert np.all(err <= E)
    assert np.all(E < 1e-10)        # a margin, not a blanket


def test_outward_and_inward_boxes() -> None:
    net = random_net([2, 3, 1], 0)
    lo = (Fraction(1, 10), Fraction(-1, 3))
    hi = (Fraction(2, 10), Fraction(1, 7))
    l0, u0, xlo, xhi = input_boxes(net, lo, hi)
    for i in range(2):
        assert Fraction(float(xlo[i])) >= lo[i] and Fraction(float(xhi[i])) <= hi[i]
    a, c = net.pre_exact()
    for i in range(2):
        ends = sorted([a[i] * lo[i] + c[i], a[i] * hi[i] + c[i]])
        assert Fraction(float(l0[i])) <= ends[0] and Fraction(float(u0[i])) >= ends[1]
    q = Fraction(1, 3)
    assert Fraction(frac_down(q)) <= q <= Fraction(frac_up(q))
