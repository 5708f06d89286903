"""Closed-loop benchmark: one full VTXO mission, a 1,000-run SMC estimate on a process pool,
and the same campaign on a 2-worker Dask LocalCluster (ratio against the pool, same run).

    python bench/closed_loop.py [--runs 1000] [--workers 2] [--quick]

Prints the machine load (``uptime``) beside the figures: the machine is shared.  Wall-clock
times; the numba kernel is compiled once before timing (the pool's workers inherit it by
fork; the Dask workers compile it in a warm-up call that is timed separately).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from plants.closedloop.campaign import CampaignSpec, _warmup, smc_campaign
from plants.closedloop.runner import simulate
from tafsm.missions import get_model

#: First science target (Sco X-1, 720 s) complete: commissioning + u4 + u2 + 720 s.
T1 = 5184000 + 120 + 48 + 720
QUERY = f"Pr[<= {T1}]([] (Mission.Science imply pointing_deg <= 0.18))"


def load() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return f"loadavg {os.getloadavg()}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="100 runs, no relpos mission")
    a = ap.parse_args()
    runs = 100 if a.quick else a.runs
    net = get_model("vtxo")
    print(f"load: {load()}")
    t = time.perf_counter()
    _warmup("auto")
    print(f"numba compile of the plant kernel: {time.perf_counter() - t:.1f} s (once per "
          "process)")

    # ---- one full mission ---------------------------------------------------------------
    for relpos in ((False,) if a.quick else (False, True)):
        b = None
        if relpos:
            from plants.closedloop.bindings import VTXO_BINDINGS

            b = json.loads(json.dumps(VTXO_BINDINGS))
            b["relpos"]["enabled"] = True
        t = time.perf_counter()
        run = simulate(net, seed=3, bindings=b)
        wall = time.perf_counter() - t
        sci = sum(1 for p in run.phases if p["location"] == "Science")
        print(f"full VTXO mission{' + relative position' if relpos else ''}: {wall:.2f} s wall "
              f"for {run.sim_seconds:.0f} s simulated ({run.sim_seconds / 86400:.1f} days, "
              f"{sci} science targets, {run.plant_steps} attitude steps at 0.1 s): "
              f"simulated/wall = {run.sim_seconds / wall:.3g}; ended={run.ended}")

    # ---- SMC: process pool vs Dask, interleaved (the load of a shared machine drifts) ----
    spec = CampaignSpec(query=QUERY, config={"fault_prob": 0.2}, seed=2026)
    print(f"SMC {QUERY}: {runs} runs, fault_prob 0.2, {a.repeats} interleaved repeats")
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        LocalCluster = None
    t_pool: list[float] = []
    t_dask: list[float] = []
    ref = None

    def pool_once() -> None:
        nonlocal ref
        t = time.perf_counter()
        doc = smc_campaign(spec, runs=runs, executor="process", workers=a.workers,
                           progress=False)
        t_pool.append(time.perf_counter() - t)
        if ref is None:
            ref = doc
            lo, hi = doc["interval"]
            print(f"  estimate {doc['estimate']:.4f} [{lo:.4f}, {hi:.4f}] (95% Clopper-Pearson),"
                  f" {doc['failed_runs']} failed, {doc['nonconforming_runs']} non-conforming")
        print(f"  process pool ({a.workers} workers): {t_pool[-1]:.2f} s   [{load()}]")

    if LocalCluster is None:
        print("  dask.distributed not installed: Dask figure skipped")
        for _ in range(a.repeats):
            pool_once()
        return 0
    t = time.perf_counter()
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        t_start = time.perf_counter() - t
        t = time.perf_counter()
        client.run(_warmup, "auto")
        print(f"  dask cluster start {t_start:.1f} s, worker warm-up (numba compile) "
              f"{time.perf_counter() - t:.1f} s (not in the figures below)")
        same = True
        for _ in range(a.repeats):
            pool_once()
            t = time.perf_counter()
            dk = smc_campaign(spec, runs=runs, client=client, progress=False)
            t_dask.append(time.perf_counter() - t)
            assert ref is not None
            same = same and json.dumps(dk["runs_detail"], sort_keys=True) == json.dumps(
                ref["runs_detail"], sort_keys=True)
            print(f"  dask LocalCluster ({a.workers} workers, processes): {t_dask[-1]:.2f} s"
                  f"   [{load()}]")
    mp, md = statistics.median(t_pool), statistics.median(t_dask)
    print(f"  median: pool {mp:.2f} s, dask {md:.2f} s, dask/pool = {md / mp:.2f}; "
          f"identical results across back ends and repeats: {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
