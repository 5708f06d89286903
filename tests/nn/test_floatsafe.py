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


def test_float_rounding_above_the_real_maximum_is_not_proved() -> None:
    """y = 3 * (x / 3) equals x in real arithmetic, but float64 gives a value above x at some
    inputs: 'Y > hi is impossible on [0, hi]' is true of the real function and false of the
    network the supervisor runs.  The engine must say VIOLATED (with the float input)."""
    from verification.nn import check
    from verification.nn.network import Layer, ReluNetwork
    from verification.nn.vnnlib import Case, LinCon, Property

    net = ReluNetwork([Layer(np.array([[3.0]]), np.zeros(1), True)], pre=[("div", np.array([3.0]))])
    r = np.random.default_rng(0)
    hi = next(x for x in r.uniform(0.5, 1.0, 10_000) if net.evaluate(np.array([x]))[0] > x)
    # unsafe: -Y + hi < 0, i.e. Y > hi (the real maximum is exactly hi: no real counterexample)
    prop = Property(1, 1, (Case((Fraction(0),), (Fraction(float(hi)),),
                                (LinCon((Fraction(-1),), Fraction(float(hi)), strict=True),)),))
    res = check(net, prop)
    assert res.status == "VIOLATED"
    ce = res.counterexample
    assert ce is not None and net.evaluate(np.array(ce.x))[0] > hi
