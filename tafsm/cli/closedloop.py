"""Closed-loop commands: ``simulate`` (one supervisor ⇄ plant run) and ``smc`` (statistical
model checking over Monte Carlo runs, on a process pool or a Dask cluster)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

from ._common import (
    EXIT_FAIL,
    EXIT_OK,
    EXIT_USAGE,
    UsageError,
    load_model,
    parse_params,
    print_json,
)

#: Run failures caused by the input (bindings, events, gains): exit code 2.
_INPUT_FAILURES = ("no-binding", "undeclared-event", "gains")


def _mission(a: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """The model and its bindings (``--bindings``, or the mission's default ones)."""
    from plants.closedloop import mission

    if a.model == "auv-formation":
        net, default = mission(a.model)
    else:
        net = load_model(a.model)
        default = mission("vtxo")[1] if net.name == "vtxo" else None
    return net, _bindings(a, default)


def _bindings(a: argparse.Namespace, default: dict[str, Any] | None) -> dict[str, Any]:
    if a.bindings:
        try:
            with open(a.bindings, encoding="utf-8") as fh:
                b = json.load(fh)
        except OSError as exc:
            raise UsageError(f"--bindings {a.bindings}: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise UsageError(f"--bindings {a.bindings}:{exc.lineno}:{exc.colno}: {exc.msg}"
                             ) from None
    elif default is None:
        raise UsageError(f"model {a.model}: no default bindings; give --bindings FILE.json")
    else:
        b = default
    if getattr(a, "science_law", None) == "pd" and b.get("vehicle", "spacecraft") != "auv-pair":
        try:
            b["phases"]["Science"].update(law="pd", gains="science_pd")
        except (KeyError, AttributeError):
            raise UsageError("--science-law: the bindings have no Science phase") from None
    if getattr(a, "relpos", False):
        b.setdefault("relpos", {})["enabled"] = True
    from plants.closedloop.bindings import Bindings
    from plants.closedloop.errors import BindingError

    try:
        Bindings.from_dict(b)
    except BindingError as exc:
        raise UsageError(f"bindings: {exc}") from None
    return dict(b)


def _faults(items: list[str] | None) -> list[Any]:
    from plants.closedloop.scenario import Fault

    out = []
    for it in items or ():
        parts = it.split(":")
        if len(parts) != 5:
            raise UsageError(f"--fault takes LOCATION:VISIT:OFFSET_S:DURATION_S:TX,TY,TZ, got "
                             f"{it!r}")
        loc, visit, off, dur, tq = parts
        try:
            tqv = tuple(float(v) for v in tq.split(","))
            f = Fault(loc, int(visit), float(off), float(dur), tqv)  # type: ignore[arg-type]
        except ValueError:
            raise UsageError(f"--fault {it!r}: VISIT is an integer, OFFSET/DURATION/torque "
                             "numbers") from None
        if len(tqv) != 3 or f.visit < 1 or f.duration_s < 0 or f.offset_s < 0:
            raise UsageError(f"--fault {it!r}: need visit >= 1, offset, duration >= 0 and a "
                             "3-component torque [N·m]")
        out.append(f)
    return out


def _gains(a: argparse.Namespace) -> Any:
    if not a.gains:
        if a.certificate:
            raise UsageError("--certificate needs --gains F_THETA.npz")
        return None
    from plants.closedloop.errors import BindingError
    from plants.closedloop.gains import PredictorGains

    try:
        return PredictorGains(a.gains, certificate=a.certificate)
    except BindingError as exc:
        raise UsageError(f"--gains: {exc}") from None


def cmd_simulate(a: argparse.Namespace) -> int:
    from plants.closedloop.conformance import conformance
    from plants.closedloop.runner import simulate, write_json_atomic

    net, b = _mission(a)
    if a.seed < 0:
        raise UsageError("--seed must be >= 0")
    from plants.closedloop.errors import ClosedLoopError

    if not (a.record_dt > 0):
        raise UsageError("--record-dt must be a positive number of seconds")
    if not 0.0 <= a.fault_prob <= 1.0:
        raise UsageError("--fault-prob must be in [0, 1]")
    if a.horizon is not None:
        from tafsm.errors import InvalidDelay
        from tafsm.runtime import to_time

        try:
            to_time(a.horizon)
        except InvalidDelay as exc:
            raise UsageError(f"--horizon: {exc}") from None
    try:
        from plants.closedloop.scenario import ScenarioConfig

        run = simulate(net, bindings=b, params=parse_params(a.param), seed=a.seed,
                       config=ScenarioConfig(fault_prob=a.fault_prob),
                       faults=_faults(a.fault), gains=_gains(a), horizon=a.horizon,
                       backend=a.backend, record_dt=a.record_dt)
        conf = conformance(net, run)
    except ClosedLoopError as exc:
        raise UsageError(str(exc)) from None
    doc = dict(run.summary(), conformance=conf, phases_detail=run.phases,
               scenario=run.scenario)
    figs: list[str] = []
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        run.write_trace(os.path.join(a.out, "trace.jsonl"))
        write_json_atomic(os.path.join(a.out, "envelopes.json"), conf["envelopes"])
        write_json_atomic(os.path.join(a.out, "summary.json"), doc)
        if not a.no_figures:
            from plants.closedloop.figures import write_figures

            figs = write_figures(run, a.out)
    if a.json:
        print_json(dict(run.summary(), conforms=conf["conforms"],
                        replay_ok=conf["replay"]["ok"], envelopes_ok=conf["envelopes"]["ok"],
                        figures=figs))
    else:
        for p in run.phases:
            mx = p["max_pointing_deg"]
            fe = p.get("max_formation_error_m")
            err = ("-" if mx is None else f"{mx:.4f}°") if fe is None else f"{fe:.4f} m"
            print(f"t={p['t_enter']:>12} s  {p['location']:<16} obj={p['obj']}  "
                  f"{p['law']:<8} dur={p['duration_s']:>10} s  max err={err:>10}  "
                  f"E={p['energy_J']:.3g} J")
        for e in run.events:
            print(f"event {e['event']} at t={e['time']} s ({e['signal']} = {e['value']:.4g})")
        for c in conf["envelopes"]["checks"]:
            fv = c["first_violation"]
            print(f"envelope {c['envelope']:<26} bound {c['bound']:<8} worst {c['worst']}"
                  + ("" if fv is None else f"  FIRST VIOLATION at t={fv['time']} in "
                     f"{fv['location']} (value {fv['value']})"))
        rp = conf["replay"]
        print(f"trace replay: {'ok' if rp['ok'] else 'LEAVES THE MODEL at step ' + str(rp['failed_step']) + ': ' + str(rp['reason'])}")
        if run.failure is not None:
            f = run.failure
            print(f"RUN FAILED ({f.kind}) at trace record {f.step}, t={f.time} s, in "
                  f"{f.location}: {f.message}")
        print(f"{net.name}: {'complete' if run.complete else 'INCOMPLETE'}, "
              f"{'conforming' if conf['conforms'] else 'NOT conforming'}, ended at "
              f"t={run.end_time} s, {run.plant_steps} plant steps"
              + (f"; outputs in {a.out}" if a.out else ""))
        if a.out and not a.no_figures and not figs:
            print("matplotlib is not available: figures skipped")
    if run.failure is not None and run.failure.kind in _INPUT_FAILURES:
        print(f"tafsm: error: {run.failure.message}", file=sys.stderr)
        return EXIT_USAGE
    return EXIT_OK if conf["conforms"] else EXIT_FAIL


def cmd_smc(a: argparse.Namespace) -> int:
    from plants.closedloop.campaign import CampaignSpec, smc_campaign
    from plants.closedloop.errors import ClosedLoopError
    from plants.closedloop.query import parse_query
    from plants.closedloop.runner import write_json_atomic
    from plants.closedloop.scenario import ScenarioConfig

    net, b = _mission(a)
    try:
        q = parse_query(a.query, net)
    except ClosedLoopError as exc:
        raise UsageError(str(exc)) from None
    if (a.runs is None) == (a.sprt is None):
        raise UsageError("give --runs N (estimate) or --sprt P (test Pr >= P)")
    if a.runs is not None and a.runs < 1:
        raise UsageError("--runs must be >= 1")
    if not 0.0 <= a.fault_prob <= 1.0:
        raise UsageError("--fault-prob must be in [0, 1]")
    cfg = ScenarioConfig(fault_prob=a.fault_prob).to_json()
    spec = CampaignSpec(model=a.model, params=parse_params(a.param), bindings=b,
                        config=cfg, horizon=None, query=a.query, seed=a.seed,
                        backend=a.backend)
    client = None
    cluster = None
    executor = a.executor
    if a.scheduler:
        executor = "dask"
    elif executor == "dask":
        from dask.distributed import Client, LocalCluster

        cluster = LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=a.workers or 2, threads_per_worker=1, processes=True,
            dashboard_address=None)
        client = Client(cluster)  # type: ignore[no-untyped-call]
    try:
        doc = smc_campaign(spec, runs=a.runs, sprt=a.sprt, delta=a.delta, alpha=a.alpha,
                           beta=a.beta, max_runs=a.max_runs, executor=executor,
                           workers=a.workers, client=client, scheduler=a.scheduler,
                           results_path=a.results, progress=not a.no_progress)
    except ClosedLoopError as exc:
        raise UsageError(str(exc)) from None
    finally:
        if client is not None:
            client.close()  # type: ignore[no-untyped-call]
        if cluster is not None:
            cluster.close()
    doc["model"] = net.name
    doc["model_sha256"] = net.sha256()
    if a.out:
        write_json_atomic(a.out, doc)
    lo, hi = doc["interval"]
    if a.json:
        print_json({k: v for k, v in doc.items() if k != "runs_detail"})
    else:
        print(f"{q.text}")
        print(f"  estimate {doc['estimate']:.4f}  {100 * doc['confidence']:.0f}% "
              f"Clopper-Pearson [{lo:.4f}, {hi:.4f}]  runs {doc['runs']} "
              f"({doc['successes']} satisfied, {doc['failed_runs']} failed, "
              f"{doc['nonconforming_runs']} non-conforming)")
        if "sprt" in doc:
            s = doc["sprt"]
            verdict = {"accept": f"Pr >= {s['p0']} accepted", "reject":
                       f"Pr >= {s['p0']} rejected", None: "undecided"}[s["decision"]]
            print(f"  SPRT (δ={s['delta']}, α={s['alpha']}, β={s['beta']}): {verdict} after "
                  f"{s['runs']} runs")
        if a.out:
            print(f"  evidence (every run's seed) in {a.out}")
    if "sprt" in doc and doc["sprt"]["decision"] != "accept":
        return EXIT_FAIL
    return EXIT_OK


def _common(s: argparse.ArgumentParser) -> None:
    s.add_argument("model")
    s.add_argument("--fault-prob", type=float, default=0.0,
                   help="probability of a sampled torque fault in the first science visit "
                   "(replay a campaign's run with its --seed and --fault-prob)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE")
    s.add_argument("--bindings", metavar="FILE.json",
                   help="location/event bindings (default: the VTXO bindings)")
    s.add_argument("--science-law", choices=["smc", "pd"], default="smc",
                   help="science-phase controller (PD for comparison)")
    s.add_argument("--relpos", action="store_true",
                   help="also run the formation's relative-position channel")
    s.add_argument("--backend", choices=["auto", "numba", "python"], default="auto",
                   help="plant kernel back end")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--json", action="store_true")


def register(sub: Any) -> None:
    s = sub.add_parser("simulate", help="one closed-loop run: supervisor ⇄ plant (MODEL: vtxo, "
                       "auv-formation, or a model with --bindings)")
    _common(s)
    s.add_argument("--out", metavar="DIR", help="write trace, envelope report and figures")
    s.add_argument("--horizon", metavar="T", help="stop at supervisor time T (default: the "
                   "end of the mission)")
    s.add_argument("--fault", action="append",
                   metavar="LOCATION:VISIT:OFFSET_S:DURATION_S:TX,TY,TZ",
                   help="inject a torque step [N·m] into a visit of a location")
    s.add_argument("--gains", metavar="F_THETA.npz", help="transient gains from f_θ")
    s.add_argument("--certificate", metavar="CERT.json",
                   help="use f_θ only inside this certificate's boxes (tafsm nn certify)")
    s.add_argument("--record-dt", type=float, default=1.0, help="sampling of the figures [s]")
    s.add_argument("--no-figures", action="store_true")
    s.set_defaults(fn=cmd_simulate)

    s = sub.add_parser("smc", help="statistical model checking of the closed loop")
    _common(s)
    s.add_argument("--query", required=True, help="'Pr[<= T](<> φ)' or 'Pr[<= T]([] ψ)'")
    s.add_argument("--runs", type=int, help="number of runs (Clopper-Pearson estimate)")
    s.add_argument("--sprt", type=float, metavar="P", help="sequential test of Pr >= P")
    s.add_argument("--delta", type=float, default=0.01, help="SPRT indifference region")
    s.add_argument("--alpha", type=float, default=0.05)
    s.add_argument("--beta", type=float, default=0.05)
    s.add_argument("--max-runs", type=int, default=100_000, help="SPRT run limit")
    s.add_argument("--executor", choices=["process", "dask", "serial"], default="process",
                   help="process pool (default), a local Dask cluster, or serial")
    s.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler")
    s.add_argument("--workers", type=int, help="pool / local cluster size")
    s.add_argument("--results", metavar="FILE.jsonl", help="resumable per-run results")
    s.add_argument("--out", metavar="FILE.json", help="write the evidence document")
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(fn=cmd_smc)
