"""The core commands: show, lint, run, check, synth, export, import and verify (the main job)."""

from __future__ import annotations

import argparse
import json
import os
from typing import Any

from .. import __version__
from ..errors import ModelError
from ..ir import Network
from ._common import (EXIT_FAIL, EXIT_OK, UsageError, load_model, parse_params, print_json,
                      write_text)


# ---- show -------------------------------------------------------------------------------


def cmd_show(a: argparse.Namespace) -> int:
    net = load_model(a.model)
    if a.json:
        print_json({"model": net.name, "model_sha256": net.sha256(), "ir": net.to_json()})
    else:
        print(str(net))
    return EXIT_OK


# ---- lint -------------------------------------------------------------------------------


def cmd_lint(a: argparse.Namespace) -> int:
    from ..lint import findings_json, lint

    net = load_model(a.model)
    findings = lint(net)
    open_ = [f for f in findings if not f.waiver and f.severity in ("error", "warning")]
    if a.json:
        print(findings_json(net, findings))
    else:
        for f in findings:
            print(f)
        waived = sum(1 for f in findings if f.waiver)
        print(f"{net.name}: {len(open_)} finding(s), {waived} waived, "
              f"{sum(1 for f in findings if f.severity == 'info' and not f.waiver)} note(s)")
    return EXIT_FAIL if open_ else EXIT_OK


# ---- run --------------------------------------------------------------------------------


def cmd_run(a: argparse.Namespace) -> int:
    from ..runtime import Supervisor, frac_str

    net = load_model(a.model)
    events = []
    for ev in a.event or ():
        t, sep, ch = ev.partition(":")
        if not sep:
            raise UsageError(f"--event takes TIME:CHANNEL, got {ev!r}")
        events.append((t, ch))
    sink = open(a.trace, "w", encoding="utf-8") if a.trace else None
    try:
        sup = Supervisor(net, parse_params(a.param), trace=sink)
        res = sup.run(until=a.until, events=events, max_steps=a.max_steps)
    finally:
        if sink is not None:
            sink.close()
    out = {
        "model": net.name,
        "model_sha256": net.sha256(),
        "params": dict(sorted(sup.system.params.items())),
        "time": frac_str(res.time),
        "time_unit": net.time_unit,
        "steps": res.steps,
        "ended": res.ended,
        "reason": res.reason,
        "locations": res.locations,
        "safe_mode": sup.in_safe_mode,
    }
    if a.json:
        print_json(out)
    else:
        for rec in sup.records:
            if rec["kind"] in ("edge", "input", "safe-mode"):
                what = rec.get("label") or rec.get("reason")
                print(f"t={rec['time']:>10} {net.time_unit}  {rec['kind']:<9} {what}")
        print(f"{net.name}: {res.reason} at t={frac_str(res.time)} {net.time_unit} after "
              f"{res.steps} step(s); locations {res.locations}")
    return EXIT_FAIL if sup.in_safe_mode else EXIT_OK


# ---- check ------------------------------------------------------------------------------


def _queries(net: Network, a: argparse.Namespace) -> list[Any]:
    from ..ir import Query

    if a.query:
        return [Query(f"Q{i + 1}", q, None) for i, q in enumerate(a.query)]
    if a.queries:
        from verification.queries import load_query_file

        return load_query_file(a.queries)
    return list(net.queries)


def _verdict_table(results: list[Any]) -> str:
    rows = [("requirement", "status", "holds", "expected", "engine", "states", "sec", "query")]
    for r in results:
        st = r.status + (f"({r.bound})" if r.status == "BOUNDED" and r.bound is not None else "")
        if r.value is not None:
            st += f" = {r.value}"
        ok = r.as_expected
        mark = "" if ok is None else ("ok" if ok else "UNEXPECTED")
        stats = r.stats if isinstance(r.stats, dict) else {}
        explored = stats.get("explored", "")
        sec = stats.get("seconds", "")
        sec = f"{sec:.2f}" if isinstance(sec, float) else str(sec)
        rows.append((r.requirement or "-", st, {True: "yes", False: "no", None: "?"}[r.holds],
                     f"{r.expected or '-'} {mark}".strip(), r.engine, str(explored), sec,
                     r.query))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]) - 1)]
    lines = []
    for row in rows:
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths)) + "  " + row[-1])
    return "\n".join(lines)


def _write_traces(results: list[Any], outdir: str) -> None:
    os.makedirs(outdir, exist_ok=True)
    for i, r in enumerate(results):
        if r.trace:
            name = (r.requirement or f"Q{i + 1}").replace("/", "_")
            with open(os.path.join(outdir, f"{name}.json"), "w", encoding="utf-8") as fh:
                json.dump(r.to_json(), fh, indent=2, sort_keys=True)
                fh.write("\n")


def _exit_for(results: list[Any]) -> int:
    for r in results:
        if r.as_expected is False:
            return EXIT_FAIL
        if r.expected is None and r.holds is False:
            return EXIT_FAIL
        if r.status in ("UNKNOWN", "BOUNDED") and r.expected is not None:
            return EXIT_FAIL
    return EXIT_OK


def cmd_check(a: argparse.Namespace) -> int:
    from verification.check import check_queries, report

    net = load_model(a.model)
    params = parse_params(a.param)
    opts: dict[str, Any] = {}
    if a.time_limit is not None:
        opts["time_limit"] = a.time_limit
    results = check_queries(net, _queries(net, a), params, a.engine, **opts)
    if a.trace_out:
        _write_traces(results, a.trace_out)
    if a.json:
        print(report(net, results, params).dumps())
    else:
        print(f"model {net.name}  sha256 {net.sha256()[:16]}  params {params or 'defaults'}")
        print(_verdict_table(results))
    return _exit_for(results)


# ---- synth ------------------------------------------------------------------------------


def cmd_synth(a: argparse.Namespace) -> int:
    from verification import smt

    net = load_model(a.model)
    names = [p for p in a.param if "=" not in p]
    fixed = parse_params([p for p in a.param if "=" in p])
    if not names:
        raise UsageError("synth needs at least one --param NAME to synthesise")
    res = smt.synth(net, a.query, names, fixed)
    results = res if isinstance(res, list) else [res]
    if a.json:
        print_json([r.to_json() for r in results])
    else:
        for r in results:
            print(r)
    return EXIT_OK


# ---- export / import --------------------------------------------------------------------


def cmd_export(a: argparse.Namespace) -> int:
    net = load_model(a.model)
    if a.format == "uppaal":
        from ..export import to_uppaal_queries, to_uppaal_xml

        write_text(to_uppaal_xml(net), a.output)
        if a.output not in (None, "-"):
            write_text(to_uppaal_queries(net), os.path.splitext(a.output)[0] + ".q")
    elif a.format == "tchecker":
        from ..export import to_tchecker

        write_text(to_tchecker(net), a.output)
    elif a.format == "smtlib":
        from verification import smt

        if not a.query:
            raise UsageError("export smtlib needs --query")
        write_text(smt.to_smtlib(net, a.query, parse_params(a.param)), a.output)
    return EXIT_OK


def cmd_import(a: argparse.Namespace) -> int:
    from ..io.uppaal import load_uppaal

    net = load_uppaal(a.file)
    if a.json:
        print_json({"model": net.name, "model_sha256": net.sha256(), "ir": net.to_json()})
    else:
        print(str(net))
    return EXIT_OK


# ---- verify: the main job ---------------------------------------------------------------


def _robust_safety(net: Any, params: dict[str, int]) -> list[Any]:
    """The catalogue's safety (``A[]``) requirements over the *whole* declared ranges of the
    parameters not fixed by ``--param``, decided by the SMT engine (the zone checker decides
    one valuation only).  Requirement ids get the suffix ``@ranges``."""
    from verification.check import check_queries
    from verification.queries import parse_query

    free = {p.name: (p.lo, p.hi) for p in net.params if p.name not in params}
    safety = [q for q in net.queries if parse_query(q.formula, net).kind == "A[]"]
    if not free or not safety:
        return []
    print("-- robustness: smt, parameters symbolic over "
          + ", ".join(f"{n} in [{lo}, {hi}]" for n, (lo, hi) in free.items()))
    out = check_queries(net, safety, params, "smt")
    for r in out:
        r.requirement = f"{r.requirement}@ranges"
    return out


def cmd_verify(a: argparse.Namespace) -> int:
    """Lint, check the catalogue with every available engine, write the exports."""
    from ..lint import lint

    net = load_model(a.model)
    params = parse_params(a.param)
    print(f"== tafsm {__version__}: {net.name} (sha256 {net.sha256()[:16]}), "
          f"time unit {net.time_unit}")
    findings = lint(net)
    open_ = [f for f in findings if not f.waiver and f.severity in ("error", "warning")]
    print(f"-- lint: {len(open_)} open finding(s), {sum(1 for f in findings if f.waiver)} waived")
    for f in findings:
        if f.severity != "info":
            print(f"   {f}")
    from verification.check import check_queries

    engines = []
    try:
        import verification.zones  # noqa: F401

        engines.append("zones")
    except ImportError:
        pass
    try:
        import verification.smt  # noqa: F401

        engines.append("smt")
    except ImportError:
        pass
    engine = "both" if len(engines) == 2 else (engines[0] if engines else None)
    code = EXIT_FAIL if open_ else EXIT_OK
    if engine is None:
        print("-- check: no verification engine is installed")
        code = EXIT_FAIL
    else:
        print(f"-- check: engine {engine}")
        results = check_queries(net, None, params, engine)
        print(_verdict_table(results))
        code = max(code, _exit_for(results))
        if "smt" in engines:
            robust = _robust_safety(net, params)
            if robust:
                print(_verdict_table(robust))
                code = max(code, _exit_for(robust))
                results = results + robust
        if a.out:
            _write_traces(results, os.path.join(a.out, "traces"))
            from verification.check import report

            os.makedirs(a.out, exist_ok=True)
            with open(os.path.join(a.out, f"{net.name}-check.json"), "w", encoding="utf-8") as fh:
                fh.write(report(net, results, params).dumps() + "\n")
    if a.out:
        try:
            from ..export import to_tchecker, to_uppaal_queries, to_uppaal_xml
        except ImportError:
            print("-- export: UPPAAL export not available")
        else:
            os.makedirs(a.out, exist_ok=True)
            base = os.path.join(a.out, net.name)
            write_text(to_uppaal_xml(net), base + ".xml")
            write_text(to_uppaal_queries(net), base + ".q")
            written = [base + ".xml", base + ".q"]
            try:
                write_text(to_tchecker(net), base + ".tck")
                written.append(base + ".tck")
            except ModelError as exc:
                print(f"-- export: TChecker refused: {exc}")
            print(f"-- export: wrote {', '.join(written)}")
    print(f"== {net.name}: {'all as expected' if code == EXIT_OK else 'FINDINGS OR FAILURES'}")
    return code


# ---- argument parsing -------------------------------------------------------------------


def register(sub: Any) -> None:
    """Add the core sub-commands to the ``tafsm`` parser's sub-parsers."""
    s = sub.add_parser("show", help="print a model's declarations, locations and edges")
    s.add_argument("model")
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_show)

    s = sub.add_parser("lint", help="static mission-logic checks")
    s.add_argument("model")
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_lint)

    s = sub.add_parser("run", help="execute the supervisor")
    s.add_argument("model")
    s.add_argument("--param", action="append", metavar="NAME=VALUE")
    s.add_argument("--until", default="1e8", help="time bound (model time unit)")
    s.add_argument("--event", action="append", metavar="TIME:CHANNEL",
                   help="deliver an input event at an absolute time")
    s.add_argument("--trace", metavar="FILE.jsonl", help="write the JSON-lines trace")
    s.add_argument("--max-steps", type=int, default=1_000_000)
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_run)

    s = sub.add_parser("check", help="model-check queries (default: the model's catalogue)")
    s.add_argument("model")
    s.add_argument("--query", action="append", metavar="Q")
    s.add_argument("--queries", metavar="FILE.q")
    s.add_argument("--param", action="append", metavar="NAME=VALUE")
    s.add_argument("--engine", choices=["zones", "smt", "both"], default="zones")
    s.add_argument("--time-limit", type=float, default=None, metavar="SECONDS")
    s.add_argument("--trace-out", metavar="DIR")
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_check)

    s = sub.add_parser("synth", help="synthesise the parameter values for which queries hold")
    s.add_argument("model")
    s.add_argument("--query", default=None)
    s.add_argument("--param", action="append", required=True,
                   metavar="NAME | NAME=VALUE", help="a parameter to synthesise, or one to fix")
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_synth)

    s = sub.add_parser("export", help="write the model in another tool's format")
    s.add_argument("format", choices=["uppaal", "tchecker", "smtlib"])
    s.add_argument("model")
    s.add_argument("-o", "--output", default=None)
    s.add_argument("--query", default=None)
    s.add_argument("--param", action="append", metavar="NAME=VALUE")
    s.set_defaults(fn=cmd_export)

    s = sub.add_parser("import", help="read another tool's model")
    s.add_argument("format", choices=["uppaal"])
    s.add_argument("file")
    s.add_argument("--json", action="store_true")
    s.set_defaults(fn=cmd_import)

    s = sub.add_parser("verify", help="the main job: lint, check the catalogue, export")
    s.add_argument("model", nargs="?", default="vtxo")
    s.add_argument("--param", action="append", metavar="NAME=VALUE")
    s.add_argument("--out", default="tafsm-out", help="directory for reports and exports")
    s.set_defaults(fn=cmd_verify)
