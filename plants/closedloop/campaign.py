"""Campaigns: many closed-loop runs on a process pool (default) or a Dask cluster.

A :class:`CampaignSpec` says what one run is (model, parameters, bindings, scenario
distributions, time bound, query); run ``i`` gets the seed :func:`~plants.closedloop.scenario.run_seed`
``(spec.seed, i)``, so its result depends on ``(spec, i)`` only -- never on the backend, the
worker count or the completion order.  :func:`run_campaign` executes indices
``0 .. n-1`` (serially, on a :class:`concurrent.futures.ProcessPoolExecutor`, or with a
``dask.distributed`` client) with a tqdm progress bar, and returns the results sorted by
index.

Resuming.  With ``results_path`` every finished run is appended to a JSON-lines file as one
line (flushed; the first line is a header holding the spec and its hash).  Started again with
the same spec, the campaign reads that file, keeps the runs already there and computes only
the missing indices; a torn last line (an interrupted write) is ignored and recomputed.  A
file written for another spec is refused (:class:`~plants.closedloop.errors.CampaignError`).

A failed run (NaN, divergence, safe mode...) is recorded with its failure and the campaign
goes on.

Examples
--------
>>> spec = CampaignSpec(horizon="5184200", query="Pr[<= 5184200](<> Mission.Transient)",
...                     backend="python")
>>> res = run_campaign(spec, 3, executor="serial", progress=False)
>>> [r["index"] for r in res], all(r["satisfied"] for r in res)
([0, 1, 2], True)
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from typing import Any

from .errors import CampaignError

__all__ = [
    "CampaignSpec",
    "load_results",
    "run_campaign",
    "run_chunk",
    "run_one",
    "smc_campaign",
]


@dataclass(frozen=True)
class CampaignSpec:
    """One run's recipe (JSON-able): everything but the run index."""

    model: str = "vtxo"
    params: dict[str, int] = field(default_factory=dict)
    bindings: dict[str, Any] | None = None
    config: dict[str, Any] = field(default_factory=dict)
    horizon: str | None = None
    query: str | None = None
    seed: int = 0
    backend: str = "auto"
    record_dt: float = 10.0

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    def sha256(self) -> str:
        """Hash of the spec (what a results file must match to be resumed)."""
        return hashlib.sha256(json.dumps(self.to_json(), sort_keys=True).encode()).hexdigest()


_CACHE: dict[str, Any] = {}


def _context(spec: CampaignSpec) -> tuple[Any, Any, Any, Any]:
    key = spec.sha256()
    hit = _CACHE.get(key)
    if hit is None:
        from . import mission
        from .bindings import Bindings
        from .query import parse_query
        from .scenario import ScenarioConfig

        net, default = mission(spec.model)
        decl = spec.bindings if spec.bindings is not None else default
        if decl is None:
            raise CampaignError(f"model {spec.model!r} has no default bindings; give them")
        b = Bindings.from_dict(decl)
        kw: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v
                              for k, v in spec.config.items()}
        cfg = ScenarioConfig(**kw)
        q = None if spec.query is None else parse_query(spec.query, net)
        hit = (net, b, cfg, q)
        _CACHE.clear()
        _CACHE[key] = hit
    return hit


def run_one(spec: CampaignSpec, index: int) -> dict[str, Any]:
    """Run index ``index`` of ``spec``; a JSON-able result (never raises on a bad run)."""
    from .conformance import conformance
    from .runner import simulate
    from .scenario import run_seed

    net, b, cfg, q = _context(spec)
    seed = run_seed(spec.seed, index)
    horizon = spec.horizon
    if q is not None and horizon is None:
        horizon = str(q.bound)
    run = simulate(net, bindings=b, params=spec.params, seed=seed, config=cfg,
                   horizon=horizon, backend=spec.backend, record_dt=spec.record_dt)
    conf = conformance(net, run)
    out: dict[str, Any] = {
        "index": index, "seed": seed, "complete": run.complete, "ended": run.ended,
        "end_time": run.end_time,
        "failure": None if run.failure is None else run.failure.to_json(),
        "events": len(run.events), "faults": len(run.scenario["faults"]),
        "conforms": conf["conforms"], "replay_ok": conf["replay"]["ok"],
        "envelopes_ok": conf["envelopes"]["ok"],
        "max_science_pointing_deg": run.summary()["max_science_pointing_deg"],
    }
    if q is not None:
        from .query import evaluate

        out["satisfied"] = evaluate(q, run)
    return out


def run_chunk(spec_json: dict[str, Any], indices: list[int]) -> list[dict[str, Any]]:
    """Run several indices (one task of a pool or a Dask worker)."""
    spec = CampaignSpec(**spec_json)
    return [run_one(spec, i) for i in indices]


def _warmup(backend: str) -> bool:
    """Compile the plant kernel in this process (so forked workers inherit it)."""
    from ._kernel import SegmentParams, SegmentState, resolve_backend, run_segment

    if resolve_backend(backend) == "numba":
        import numpy as np

        run_segment(SegmentState.initial([1.0, 0, 0, 0], [0.0, 0, 0], 0),
                    SegmentParams(law=0, gains=np.array([0.1, 0.1, 0, 0, 0, 0, 0])), 1,
                    backend="numba")
    return True


def load_results(path: str, spec: CampaignSpec) -> dict[int, dict[str, Any]]:
    """Finished runs recorded in ``path`` for ``spec`` (empty if the file does not exist).

    Raises
    ------
    CampaignError
        The file belongs to another spec, or a line other than the last is not JSON.
    """
    if not os.path.exists(path):
        return {}
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        return {}
    try:
        head = json.loads(lines[0])
    except json.JSONDecodeError:
        raise CampaignError(f"{path}:1: not a campaign results file (no JSON header)") from None
    if head.get("kind") != "campaign" or head.get("spec_sha256") != spec.sha256():
        raise CampaignError(f"{path}:1: results of another campaign (spec sha256 "
                            f"{head.get('spec_sha256')!r}, this one {spec.sha256()!r}); "
                            "use another file")
    out: dict[int, dict[str, Any]] = {}
    for ln_no, ln in enumerate(lines[1:], start=2):
        try:
            r = json.loads(ln)
        except json.JSONDecodeError:
            if ln_no == len(lines):  # torn last line of an interrupted campaign
                continue
            raise CampaignError(f"{path}:{ln_no}: not JSON") from None
        out[int(r["index"])] = r
    return out


def _chunks(idx: list[int], size: int) -> list[list[int]]:
    return [idx[i:i + size] for i in range(0, len(idx), size)]


def run_campaign(
    spec: CampaignSpec,
    n: int,
    *,
    executor: str = "process",
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    results_path: str | None = None,
    progress: bool = True,
    chunk: int | None = None,
    stop: Callable[[list[dict[str, Any]]], bool] | None = None,
) -> list[dict[str, Any]]:
    """Run indices ``0 .. n-1`` of ``spec`` and return their results sorted by index.

    Parameters
    ----------
    spec : CampaignSpec
    n : int
        Number of runs.
    executor : ``"process"`` (default), ``"dask"`` or ``"serial"``.
    workers : int, optional
        Pool size (default: the CPU count).
    client, scheduler : optional
        A ``dask.distributed.Client``, or a scheduler address to connect one (implies
        ``executor="dask"``).
    results_path : str, optional
        JSON-lines file to resume from and append to.
    progress : bool
        Show a tqdm progress bar (on standard error).
    chunk : int, optional
        Runs per task (default: about ``n / (8 workers)``).
    stop : callable, optional
        Called with the results so far *as an index-ordered prefix*; True stops the
        campaign (the SPRT uses it).  Runs are then submitted in waves.

    Raises
    ------
    CampaignError
        Bad ``n`` / executor, or a results file of another spec.
    """
    if n < 1:
        raise CampaignError(f"number of runs must be >= 1; got {n}")
    if client is not None or scheduler is not None:
        executor = "dask"
    if executor not in ("process", "dask", "serial"):
        raise CampaignError(f"executor must be 'process', 'dask' or 'serial'; got {executor!r}")
    done: dict[int, dict[str, Any]] = {}
    sink = None
    if results_path is not None:
        done = load_results(results_path, spec)
        # rewrite header + the valid records (drops a torn last line), then append
        from .runner import write_lines_atomic

        head = json.dumps({"kind": "campaign", "spec": spec.to_json(),
                           "spec_sha256": spec.sha256()}, sort_keys=True)
        write_lines_atomic(results_path, [head] + [json.dumps(done[i], sort_keys=True)
                                                   for i in sorted(done)])
        sink = open(results_path, "a", encoding="utf-8")  # noqa: SIM115 (appended per run)
    todo = [i for i in range(n) if i not in done]
    from tqdm import tqdm  # type: ignore[import-untyped]

    bar = tqdm(total=n, initial=n - len(todo), disable=not progress, file=sys.stderr,
               desc="runs", unit="run")

    def record(rs: Iterable[dict[str, Any]]) -> None:
        for r in rs:
            done[int(r["index"])] = r
            if sink is not None:
                sink.write(json.dumps(r, sort_keys=True) + "\n")
                sink.flush()
            bar.update(1)

    def prefix() -> list[dict[str, Any]]:
        out = []
        for i in range(n):
            if i not in done:
                break
            out.append(done[i])
        return out

    sj = spec.to_json()
    try:
        nw = workers or os.cpu_count() or 1
        size = chunk or max(1, min(32, len(todo) // (8 * nw) or 1))
        waves = [todo] if stop is None else _chunks(todo, max(size * nw, 1))
        if stop is not None and stop(prefix()):
            waves = []
        if executor == "serial":
            for wave in waves:
                for c in _chunks(wave, size):
                    record(run_chunk(sj, c))
                if stop is not None and stop(prefix()):
                    break
        elif executor == "process":
            import multiprocessing as mp

            _warmup(spec.backend)
            ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
            with ProcessPoolExecutor(max_workers=nw, mp_context=ctx) as ex:
                for wave in waves:
                    futs = [ex.submit(run_chunk, sj, c) for c in _chunks(wave, size)]
                    for f in as_completed(futs):
                        record(f.result())
                    if stop is not None and stop(prefix()):
                        break
        else:
            own = None
            if client is None:
                from dask.distributed import Client

                if scheduler is None:
                    raise CampaignError("the dask executor needs a client or a scheduler "
                                        "address")
                own = client = Client(scheduler)  # type: ignore[no-untyped-call]
            try:
                from dask.distributed import as_completed as das_completed

                client.run(_warmup, spec.backend)
                for wave in waves:
                    futs = client.map(run_chunk, [sj] * len(_chunks(wave, size)),
                                      _chunks(wave, size), pure=False)
                    for f in das_completed(futs):  # type: ignore[no-untyped-call]
                        record(f.result())
                    if stop is not None and stop(prefix()):
                        break
            finally:
                if own is not None:
                    own.close()  # type: ignore[no-untyped-call]
    finally:
        bar.close()
        if sink is not None:
            sink.close()
    return prefix() if stop is not None else [done[i] for i in sorted(done) if i < n]


def smc_campaign(spec: CampaignSpec, *, runs: int | None = None, sprt: float | None = None,
                 delta: float = 0.01, alpha: float = 0.05, beta: float = 0.05,
                 max_runs: int = 100_000, **kw: Any) -> dict[str, Any]:
    """Estimate ``spec.query`` over ``runs`` runs (Clopper–Pearson) or test ``Pr >= sprt``.

    Returns the evidence document: query, estimate, interval, runs, failed runs and every
    run's index, seed and outcome (each replayable with ``tafsm simulate --seed``).
    """
    from .smc import SPRT, estimate_summary

    if spec.query is None:
        raise CampaignError("an SMC campaign needs a query")
    if (runs is None) == (sprt is None):
        raise CampaignError("give exactly one of runs (estimate) or sprt (hypothesis test)")
    test = None
    if sprt is not None:
        test = SPRT(sprt, delta, alpha, beta)

        def stop(prefix: list[dict[str, Any]]) -> bool:
            t = SPRT(sprt, delta, alpha, beta)
            for r in prefix:
                if t.add(bool(r["satisfied"])):
                    return True
            return False

        res = run_campaign(spec, max_runs, stop=stop, **kw)
        for r in res:
            if test.add(bool(r["satisfied"])):
                break
        res = res[:test.n]
    else:
        assert runs is not None
        res = run_campaign(spec, runs, **kw)
    outcomes = [bool(r["satisfied"]) for r in res]
    doc: dict[str, Any] = {"kind": "smc", "query": spec.query, "spec": spec.to_json(),
                           "spec_sha256": spec.sha256(),
                           "failed_runs": sum(1 for r in res if not r["complete"]),
                           "nonconforming_runs": sum(1 for r in res if not r["conforms"]),
                           "runs_detail": [{"index": r["index"], "seed": r["seed"],
                                            "satisfied": r["satisfied"],
                                            "complete": r["complete"],
                                            "failure": r["failure"]} for r in res]}
    doc.update(estimate_summary(outcomes, alpha))
    if test is not None:
        doc["sprt"] = test.to_json()
    return doc
