"""Benchmark of the ReLU bound engine on a 17-64-64-64-5 network (f_θ's largest size).

One command: ``python bench/nn.py [--eps 0.05] [--seed 0]``.  Prints, for the box
``x0 ± eps`` (normalised inputs): the bound width of every output by the interval, linear
(CROWN back-substitution) and complete (B&B + LP/MILP) stages, with the ratio interval/linear
measured in the same run; then the time per property (``Y_j <= t``, one that holds just above
the exact maximum and one violated just below it), which the issue asks to be <= 60 s.
"""

from __future__ import annotations

import argparse
import itertools
import time
from fractions import Fraction

import numpy as np

from verification.nn.bab import Options, bound_rows, check
from verification.nn.network import Layer, ReluNetwork
from verification.nn.vnnlib import Case, LinCon, Property


def network(seed: int) -> ReluNetwork:
    r = np.random.default_rng(seed)
    sizes = [17, 64, 64, 64, 5]
    layers = [Layer((r.normal(size=(b, a)) * np.sqrt(2 / a)).astype(np.float32).astype(float),
                    (r.normal(size=b) * 0.1).astype(np.float32).astype(float), True)
              for a, b in itertools.pairwise(sizes)]
    return ReluNetwork(layers, pre=[("sub", np.zeros(17)), ("div", np.ones(17))],
                       post=[("mul", np.ones(5)), ("add", np.zeros(5))])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--eps", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-nodes", type=int, default=3000)
    ap.add_argument("--net", metavar="F.npz",
                    help="also measure a trained f_θ (contract file) over its declared domain")
    a = ap.parse_args()
    if a.net:
        trained(a.net, a.max_nodes)
    net = network(a.seed)
    x0 = np.random.default_rng(a.seed + 5).normal(size=17)
    lo, hi = x0 - a.eps, x0 + a.eps
    opts = Options(max_nodes=a.max_nodes, time_limit=120.0)
    print(f"network 17-64-64-64-5 (seed {a.seed}), box x0 +- {a.eps}")
    rows = []
    for j in range(5):
        e = [Fraction(0)] * 5
        e[j] = Fraction(1)
        m = [-v for v in e]
        res = {}
        for meth in ("interval", "linear", "complete"):
            t = time.process_time()
            lo_u = bound_rows(net, lo, hi, [e], [Fraction(0)], meth, opts)
            lo_l = bound_rows(net, lo, hi, [m], [Fraction(0)], meth, opts)
            res[meth] = (-lo_l[1], lo_u[1], lo_u[0], time.process_time() - t)
        rows.append(res)
        w = {k: v[1] - v[0] for k, v in res.items()}
        print(f"  Y_{j}: width interval {w['interval']:.4g}  linear {w['linear']:.4g}  "
              f"complete {w['complete']:.4g}  (exact max in [{res['complete'][2]:.6g}, "
              f"{res['complete'][1]:.6g}])  interval/linear {w['interval'] / w['linear']:.1f}x"
              f"  cpu {res['complete'][3]:.1f} s")
    wi = np.mean([r["interval"][1] - r["interval"][0] for r in rows])
    wl = np.mean([r["linear"][1] - r["linear"][0] for r in rows])
    wc = np.mean([r["complete"][1] - r["complete"][0] for r in rows])
    print(f"mean width: interval {wi:.4g}, linear {wl:.4g} ({wi / wl:.1f}x tighter), "
          f"complete {wc:.4g} ({wl / wc:.1f}x tighter than linear)")
    flo = tuple(Fraction(float(v)) for v in lo)
    fhi = tuple(Fraction(float(v)) for v in hi)
    times = []
    for j, r in enumerate(rows):
        exact_lo, up = r["complete"][2], r["complete"][1]
        gap = max(r["linear"][1] - up, 1e-3)
        for name, t_ in (("holds", up + 0.1 * gap), ("violated", exact_lo - 0.1 * gap)):
            co = [Fraction(0)] * 5
            co[j] = Fraction(-1)
            p = Property(17, 5, (Case(flo, fhi, (LinCon(tuple(co), Fraction(t_)),)),))
            t0, c0 = time.monotonic(), time.process_time()
            res = check(net, p, Options(max_nodes=a.max_nodes, time_limit=60.0))
            dt, dc = time.monotonic() - t0, time.process_time() - c0
            times.append(dt)
            print(f"  property Y_{j} <= {t_:.6g} ({name}): {res.status} in {dt:.2f} s wall "
                  f"({dc:.2f} s CPU), {res.stats['nodes']} nodes, {res.stats['lp']} LPs")
    print(f"time per property: max {max(times):.2f} s, median {float(np.median(times)):.2f} s "
          "(limit 60 s)")


def trained(path: str, max_nodes: int) -> None:
    """Widths on a trained f_θ: the declared domain and centred sub-boxes of 10 % and 2 % of
    its width; complete stage on the 2 % box; the six certification properties timed there."""
    from verification.nn import load_npz, output_bounds
    from verification.nn.bab import check_case
    from verification.nn.certify import certification_properties

    net = load_npz(path)
    assert net.domain is not None
    lo, hi = net.domain
    names = net.output_names or [f"y{j}" for j in range(net.n_out)]
    print(f"trained f_θ {path}: layers {[L.W.shape for L in net.layers]}")
    c = 0.5 * (lo + hi)
    for frac in (1.0, 0.1, 0.02):
        w = 0.5 * (hi - lo) * frac
        meths = ("interval", "linear", "complete") if frac == 0.02 else ("interval", "linear")
        wid = {}
        for m in meths:
            L, Uu = output_bounds(net, c - w, c + w, m, Options(max_nodes=200, time_limit=30.0))
            wid[m] = Uu - L
        ratio = wid["interval"] / wid["linear"]
        line = "  ".join(f"{nm} {wid['interval'][j]:.4g}/{wid['linear'][j]:.4g}"
                         + (f"/{wid['complete'][j]:.4g}" if "complete" in wid else "")
                         for j, nm in enumerate(names))
        print(f"  box {frac:>4} of the domain: width interval/linear{'/complete' if frac == 0.02 else ''}"
              f": {line}; interval/linear min {ratio.min():.2f}x, mean {ratio.mean():.2f}x")
    w = 0.5 * (hi - lo) * 0.02
    for nm, p in certification_properties(net, c - w, c + w, (8, 72)).items():
        t0 = time.monotonic()
        r = check_case(net, p.cases[0], Options(max_nodes=max_nodes, time_limit=60.0))
        print(f"  property {nm} on the 2 % box: {r.status} in {time.monotonic() - t0:.2f} s "
              f"wall, {r.stats.get('nodes', 0)} nodes")


if __name__ == "__main__":
    main()
