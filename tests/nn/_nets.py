"""Random small networks for the nn tests (float32-representable weights, as the contract)."""

from __future__ import annotations

import itertools

import numpy as np

from verification.nn.network import Layer, ReluNetwork


def f32(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def random_net(sizes: list[int], seed: int, contract: bool = True) -> ReluNetwork:
    r = np.random.default_rng(seed)
    layers = []
    for k, (a, b) in enumerate(itertools.pairwise(sizes)):
        W = f32(r.normal(size=(b, a)) * np.sqrt(2.0 / a))
        bias = f32(r.normal(size=b) * 0.3)
        layers.append(Layer(W, bias, contract or k < len(sizes) - 2))
    n, m = sizes[0], sizes[-1]
    pre = [("sub", f32(r.normal(size=n) * 0.1)), ("div", f32(0.5 + r.random(n)))]
    post = [("mul", f32(0.5 + r.random(m))), ("add", f32(r.normal(size=m) * 0.2))]
    return ReluNetwork(layers, pre=pre, post=post,
                       input_names=[f"x{i}" for i in range(n)],
                       output_names=[f"y{j}" for j in range(m)],
                       domain=(-np.ones(n), np.ones(n)), meta={"seed": seed})
