"""Benchmarks of the Z3 engine: ``python bench/smt.py [--quick]``.

1. BMC time per depth, incremental (one solver, assumption literals) against the baseline
   measured in the same run (a fresh solver per depth), for Fischer N = 2..6 (mutual exclusion,
   which holds: every depth is explored) and the two VTXO models (``E<> Mission.End``: the
   search stops at the witness, 26 steps in ``vtxo``).
2. Proof times: Fischer mutual exclusion N = 2..6 (``engine="auto"``: k-induction/Houdini and
   Spacer in parallel with deep BMC), certificate re-check included.
3. Every A[] / E<> query of both VTXO catalogues (target: each under 10 s on 2 cores).
4. Parameter synthesis of u2 (the transient duration T) on vtxo and vtxo-paper.

Wall-clock seconds; the ratios compare two measurements of this run only.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tafsm.missions import get_model
from tafsm.models import fischer
from verification import smt
from verification.smt.bmc import Budget, bmc
from verification.smt.encode import Encoding
from verification.smt.engine import build_problem, parse


def table(rows: list[tuple], head: tuple) -> str:
    cols = [head] + [tuple(str(c) for c in r) for r in rows]
    w = [max(len(r[i]) for r in cols) for i in range(len(head))]
    out = ["  ".join(h.ljust(w[i]) for i, h in enumerate(head)),
           "  ".join("-" * w[i] for i in range(len(head)))]
    out += ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in cols[1:]]
    return "\n".join(out)


def bmc_run(net, query, depth, incremental, params=None):
    text, ast, _ = parse(net, query)
    enc = Encoding(net, params)
    prob = build_problem(enc, ast, text)
    t0 = time.monotonic()
    o = bmc(prob, depth, incremental=incremental, budget=Budget(None, time.monotonic() + 300))
    return time.monotonic() - t0, o


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (Fischer N <= 4)")
    a = ap.parse_args()
    ns = [2, 3, 4] if a.quick else [2, 3, 4, 5, 6]
    fdepth = 10

    print("== 1. BMC time per depth: incremental vs fresh solver per depth (baseline)")
    rows = []
    cases = [(f"fischer-{n}", fischer.build(n=n, k=2), fischer.mutex_query(n), fdepth, None)
             for n in ns]
    cases += [("vtxo", get_model("vtxo"), "E<> Mission.End", 30, None),
              ("vtxo-paper", get_model("vtxo-paper"), "E<> Mission.End", 30, None),
              ("vtxo (S1, holds)", get_model("vtxo"), "A[] (deadlock imply Mission.End)", 20,
               None)]
    for name, net, q, depth, params in cases:
        ti, oi = bmc_run(net, q, depth, True, params)
        tb, ob = bmc_run(net, q, depth, False, params)
        assert (oi.kind, oi.depth) == (ob.kind, ob.depth)
        per = [f"{x * 1000:.0f}" for x in oi.seconds_per_depth]
        reached = oi.depth + 1 if oi.kind == "clear" else oi.depth
        rows.append((name, oi.kind, oi.depth, f"{ti:.2f}", f"{tb:.2f}",
                     f"{tb / ti:.2f}x" if ti > 0 else "-",
                     f"{ti / max(reached, 1) * 1000:.0f}",
                     " ".join(per[-4:])))
    print(table(rows, ("model / query", "outcome", "depth", "incr s", "fresh s",
                       "speed-up", "ms/depth", "last depths (ms)")))

    print("\n== 2. Proofs: Fischer mutual exclusion (auto portfolio, re-check included)")
    rows = []
    for n in ns:
        net = fischer.build(n=n, k=2)
        t0 = time.monotonic()
        r = smt.check(net, fischer.mutex_query(n), time_limit=120)
        dt = time.monotonic() - t0
        rows.append((f"fischer-{n}", r.status, r.stats.get("engine"), f"{dt:.2f}",
                     f"{r.stats.get('rlimit_used', 0) / 1e6:.1f}",
                     r.stats.get("recheck_seconds", "-"),
                     r.stats.get("chc", {}).get("seconds", "-"),
                     r.stats.get("kind", {}).get("result", "-")))
    print(table(rows, ("model", "status", "by", "total s", "Munits", "recheck s", "spacer s",
                       "k-ind")))

    print("\n== 3. VTXO catalogues (A[] / E<>; symbolic parameters; target < 10 s each)")
    rows = []
    worst = 0.0
    for model in ("vtxo", "vtxo-paper"):
        net = get_model(model)
        for q in net.queries:
            if not q.formula.lstrip().startswith(("A[]", "E<>")):
                continue
            t0 = time.monotonic()
            r = smt.check(net, q, time_limit=30)
            dt = time.monotonic() - t0
            worst = max(worst, dt)
            rows.append((model, q.id, r.status, r.stats.get("engine"),
                         r.stats.get("trace_depth", "-"), f"{dt:.2f}",
                         "ok" if dt < 10 else "SLOW"))
    print(table(rows, ("model", "query", "status", "by", "trace", "seconds", "<10s")))
    print(f"worst: {worst:.2f} s")
    # baseline for the portfolio: BMC only (what the deep witnesses cost alone)
    net = get_model("vtxo")
    t0 = time.monotonic()
    smt.check(net, "E<> Mission.End", engine="bmc")
    tb = time.monotonic() - t0
    t0 = time.monotonic()
    smt.check(net, "E<> Mission.End")
    ta = time.monotonic() - t0
    print(f"E<> Mission.End: auto {ta:.2f} s vs bmc-only {tb:.2f} s (ratio {ta / tb:.2f})")

    print("\n== 4. Synthesis of u2 (u1, u4 universally quantified)")
    rows = []
    for model in ("vtxo", "vtxo-paper"):
        net = get_model(model)
        t0 = time.monotonic()
        res = smt.synth(net, "A[] (Mission.Transient imply Mission.t2 <= u2)", ["u2"],
                        time_limit=120)
        dt = time.monotonic() - t0
        rows.append((model, " u ".join(f"[{x}, {y}]" for x, y in res.intervals) or "empty",
                     res.stats["checks"], f"{dt:.2f}", res.digest[:12]))
    t0 = time.monotonic()
    allq = smt.synth(get_model("vtxo"), None, ["u2"], time_limit=120)
    dt = time.monotonic() - t0
    rows.append(("vtxo (all 8 A[] queries)",
                 "; ".join(" u ".join(f"[{x}, {y}]" for x, y in r.intervals) for r in allq[:1])
                 + " (each)", sum(r.stats["checks"] for r in allq), f"{dt:.2f}", "-"))
    print(table(rows, ("model", "u2 safe", "checks", "seconds", "digest")))


if __name__ == "__main__":
    main()
