"""``tafsm audit``: the certification folder (``audit MODEL --out DIR``), its independent
re-check (``audit check DIR``) and the comparison of two audits (``audit diff OLD NEW``).

This module is the composition root of the audit: the f_theta certification
(``verification.nn``) and the closed-loop / SMC campaigns (``plants.closedloop``) are imported
here, never by :mod:`verification.audit`, and handed to it as extension sections (schema in
:mod:`verification.audit.sections`).  A provider is a module exposing
``audit_section(network, params) -> dict`` (one ``tafsm-audit-section/1`` document, or
``None`` when it has nothing to say about this model); a provider that is not installed is noted
in ``run.json`` and skipped.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from typing import Any

from ._common import EXIT_FAIL, EXIT_OK, UsageError, parse_params, print_json

#: Modules that may contribute an extension section, in report order.
SECTION_PROVIDERS: tuple[str, ...] = (
    "verification.nn.audit",
    "plants.closedloop.audit",
)


def _sections(a: argparse.Namespace, net: Any, params: dict[str, int]
              ) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    docs: list[dict[str, Any]] = []
    notes: list[dict[str, Any]] = []
    if a.no_sections:
        return docs, [{"provider": p, "included": False, "why": "--no-sections"}
                      for p in SECTION_PROVIDERS]
    for name in SECTION_PROVIDERS:
        try:
            mod = importlib.import_module(name)
        except ImportError as exc:
            notes.append({"provider": name, "included": False, "why": f"not installed: {exc}"})
            continue
        fn = getattr(mod, "audit_section", None)
        if not callable(fn):
            notes.append({"provider": name, "included": False,
                          "why": "the module has no audit_section(network, params)"})
            continue
        t0 = time.perf_counter()
        doc = fn(net, dict(params))
        secs = round(time.perf_counter() - t0, 3)
        if doc is None:
            notes.append({"provider": name, "included": False, "seconds": secs,
                          "why": "nothing to report for this model"})
            continue
        docs.append(doc)
        notes.append({"provider": name, "included": True, "seconds": secs})
    return docs, notes


def cmd_audit(a: argparse.Namespace) -> int:
    from verification.audit.build import build_audit
    from verification.audit.sections import SectionError

    from ..loader import load_model

    if a.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {a.workers}")
    params = parse_params(a.param)
    net = load_model(a.model)
    docs, notes = _sections(a, net, params)
    say = (lambda s: None) if a.quiet else (lambda s: print(f"-- {s}", flush=True))
    t0 = time.perf_counter()
    try:
        ev = build_audit(a.model, a.out, params=params, workers=a.workers,
                         robustness=not a.no_robustness, synthesis=not a.no_synthesis,
                         sections=docs, section_notes=notes, time_limit=a.time_limit,
                         progress=say)
    except SectionError as exc:
        raise UsageError(f"extension section: {exc}") from None
    s = ev["summary"]
    print(f"== audit {ev['model']} (sha256 {ev['model_sha256'][:16]}): {s['results']} "
          f"result(s) {s['statuses']}, {len(ev['synthesis'])} synthesis run(s), "
          f"{len(ev['sections'])} section(s), lint {s['lint_open']} open; "
          f"{time.perf_counter() - t0:.1f} s")
    for u in s["unexpected"]:
        print(f"   UNEXPECTED {u}")
    print(f"== wrote {a.out}/evidence.json, report.html, MANIFEST, run.json")
    return EXIT_OK if s["all_as_expected"] else EXIT_FAIL


def cmd_audit_check(a: argparse.Namespace) -> int:
    from verification.audit.check import NotAnAudit, check_audit

    solvers = [x.strip() for x in a.solvers.split(",")] if a.solvers else None
    for x in solvers or ():
        if x not in ("z3", "cvc5"):
            raise UsageError(f"--solvers: unknown solver {x!r} (z3, cvc5)")
    t0 = time.perf_counter()
    try:
        rep = check_audit(a.dir, model=a.model, solvers=solvers)
    except NotAnAudit as exc:
        raise UsageError(str(exc)) from None
    if a.json:
        print_json(rep.to_json())
    else:
        for p in rep.problems:
            print(f"FAIL {p}")
        for n in rep.notes:
            print(f"note {n}")
        for t in rep.trusted:
            print(f"trusted {t}")
        done = ", ".join(f"{k} {v}" for k, v in sorted(rep.checked.items()))
        print(f"== audit check {a.dir}: {'OK' if rep.ok else f'{len(rep.problems)} problem(s)'}"
              f" ({done}; solvers {', '.join(rep.solvers)}; {time.perf_counter() - t0:.1f} s)")
    return EXIT_OK if rep.ok else EXIT_FAIL


def cmd_audit_diff(a: argparse.Namespace) -> int:
    from verification.audit.diff import DiffError, diff_audits, format_diff

    try:
        d = diff_audits(a.old, a.new)
    except DiffError as exc:
        raise UsageError(str(exc)) from None
    if a.json:
        print_json(d)
    else:
        sys.stdout.write(format_diff(d))
    return EXIT_OK if d["identical_verdicts"] else EXIT_FAIL


_RUN_ONLY = ("out", "param", "time_limit", "no_robustness", "no_synthesis", "no_sections",
             "quiet")
_CHECK_ONLY = ("model", "solvers")


def cmd_dispatch(a: argparse.Namespace) -> int:
    """``audit MODEL`` / ``audit check DIR`` / ``audit diff OLD NEW`` (one parser, so that a
    model may be called anything, even ``run``)."""
    target = a.target
    rest = list(a.rest)
    defaults = {"out": None, "param": None, "time_limit": None, "no_robustness": False,
                "no_synthesis": False, "no_sections": False, "quiet": False, "model": None,
                "solvers": None, "workers": None}

    def refuse(names: tuple[str, ...], mode: str) -> None:
        for n in names:
            if getattr(a, n) != defaults[n]:
                raise UsageError(f"--{n.replace('_', '-')} does not apply to {mode}")

    if target == "check":
        if len(rest) != 1:
            raise UsageError("usage: tafsm audit check DIR [--model SPEC] [--solvers z3,cvc5] "
                             "[--json]")
        refuse(_RUN_ONLY + ("workers",), "audit check")
        a.dir = rest[0]
        return cmd_audit_check(a)
    if target == "diff":
        if len(rest) != 2:
            raise UsageError("usage: tafsm audit diff OLD NEW [--json]")
        refuse(_RUN_ONLY + _CHECK_ONLY + ("workers",), "audit diff")
        a.old, a.new = rest
        return cmd_audit_diff(a)
    if rest:
        raise UsageError(f"unexpected argument(s) after the model: {' '.join(rest)}")
    refuse(_CHECK_ONLY, "tafsm audit MODEL")
    if a.json:
        raise UsageError("--json applies to audit check / audit diff (the audit writes "
                         "evidence.json)")
    a.model = target or "vtxo"
    a.out = a.out or "tafsm-audit"
    a.workers = 1 if a.workers is None else a.workers
    return cmd_audit(a)


def register(sub: Any) -> None:
    """Add ``audit`` (``audit MODEL``, ``audit check DIR``, ``audit diff OLD NEW``)."""
    s = sub.add_parser(
        "audit", help="certification folder of a model; audit check DIR; audit diff OLD NEW",
        description="tafsm audit [MODEL] --out DIR: lint, every engine on the catalogue, the "
        "robustness pass and synthesis, written as evidence.json (byte-reproducible), run.json, "
        "report.html, exports, SMT-LIB proofs and a MANIFEST.  tafsm audit check DIR: re-check "
        "a folder without the engines (exit 0 all good, 1 a problem, 2 usage).  tafsm audit "
        "diff OLD NEW: verdicts, evidence and model elements that changed.")
    s.add_argument("target", nargs="?", default=None, metavar="MODEL | check | diff",
                   help="a model (default vtxo), or the word check or diff")
    s.add_argument("rest", nargs="*", metavar="DIR", help="check: DIR; diff: OLD NEW")
    g = s.add_argument_group("audit MODEL")
    g.add_argument("--out", default=None, help="folder to write (default tafsm-audit)")
    g.add_argument("--param", action="append", metavar="NAME=VALUE")
    g.add_argument("--workers", type=int, default=None,
                   help="engine processes (default 1; the evidence is the same for every count)")
    g.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                   help="per-query engine budget (default: the engines' own)")
    g.add_argument("--no-robustness", action="store_true")
    g.add_argument("--no-synthesis", action="store_true")
    g.add_argument("--no-sections", action="store_true",
                   help="do not ask the f_theta / closed-loop providers for sections")
    g.add_argument("--quiet", action="store_true")
    c = s.add_argument_group("audit check DIR")
    c.add_argument("--model", default=None, help="current model source to compare with "
                   "(default: the one recorded in the evidence, when found)")
    c.add_argument("--solvers", default=None, metavar="z3,cvc5",
                   help="solvers for the SMT-LIB obligations (default: every installed one)")
    s.add_argument("--json", action="store_true", help="check / diff: print JSON")
    s.set_defaults(fn=cmd_dispatch)
