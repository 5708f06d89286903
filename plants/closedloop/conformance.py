"""Evidence that a closed-loop run stayed inside what was verified.

* :func:`timed_steps` turns the supervisor's records of a run into a timed trace (delay, edges)
  and :func:`replay_run` replays it on the timed automaton with the project's own replay
  (:func:`tafsm.runtime.replay`, strict supervisor semantics, no safe mode): it reports the
  first step at which the trace leaves the model.
* :func:`check_envelopes` checks the plant against the mission-certified envelopes declared in
  the bindings (pointing, alignment, range, energy, phase duration) and reports each
  envelope's worst value and first violation.
* :func:`conformance` combines them: a run **conforms** only when it is complete, its trace
  replays and every envelope holds.

Examples
--------
>>> from tafsm.missions import get_model
>>> from plants.closedloop.runner import simulate
>>> net = get_model("vtxo")
>>> run = simulate(net, seed=2, horizon=5184300, backend="python")
>>> rep = conformance(net, run)
>>> rep["conforms"], rep["replay"]["ok"], rep["envelopes"]["ok"]
(True, True, True)
>>> recs = run.supervisor_records()
>>> bad = [dict(r) for r in recs]
>>> i = next(i for i, r in enumerate(bad) if r["kind"] == "edge" and r["edges"] == ["Mission.k42"])
>>> bad[i - 1]["delay"] = "100"        # NextObject left after 100 s instead of u4 = 120
>>> replay_records(net, run.params, bad)["failed_step"]
1
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from fractions import Fraction
from typing import Any

from tafsm.exact import frac_str, parse_frac
from tafsm.ir import Network
from tafsm.runtime import replay

from .errors import BindingError

__all__ = ["check_envelopes", "conformance", "replay_records", "replay_run", "timed_steps"]


def timed_steps(records: Iterable[Mapping[str, Any]]) -> tuple[list[dict[str, Any]], str | None]:
    """``(steps, stop)``: the timed trace of the supervisor's records and, if the runtime left
    the model's semantics (safe mode), why.  Each step is ``{"delay", "edges"}``; a final
    pure delay has no edges.
    """
    steps: list[dict[str, Any]] = []
    acc = Fraction(0)
    for r in records:
        kind = r.get("kind")
        if kind == "delay":
            acc += parse_frac(str(r["delay"]))
        elif kind in ("edge", "input"):
            steps.append({"delay": frac_str(acc), "edges": list(r["edges"])})
            acc = Fraction(0)
        elif kind == "safe-mode":
            if acc:
                steps.append({"delay": frac_str(acc), "edges": []})
            return steps, f"safe mode at t={r.get('time')}: {r.get('reason')}"
    if acc:
        steps.append({"delay": frac_str(acc), "edges": []})
    return steps, None


def replay_records(net: Network, params: Mapping[str, int] | None,
                   records: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """Replay supervisor records on ``net``; the first failing step, if any (JSON-able)."""
    recs = list(records)
    steps, stop = timed_steps(recs)
    res = replay(net, params, steps)
    out: dict[str, Any] = {"ok": res.ok and stop is None, "steps": res.steps,
                           "failed_step": res.failed_step, "reason": res.reason,
                           "final_locations": res.final_locations}
    if res.ok and stop is not None:
        out.update(failed_step=len(steps), reason=stop)
    if res.ok and stop is None:
        last = next((r for r in reversed(recs) if "locations" in r), None)
        if last is not None and last["locations"] != res.final_locations:
            out.update(ok=False, failed_step=len(steps),
                       reason=f"trace ends in {last['locations']}, replay in "
                              f"{res.final_locations}")
    return out


def replay_run(net: Network, run: Any) -> dict[str, Any]:
    """:func:`replay_records` on a :class:`~plants.closedloop.runner.ClosedLoopRun`."""
    return replay_records(net, run.params, run.supervisor_records())


def _bound(v: Any, params: Mapping[str, Any]) -> Fraction:
    if isinstance(v, str) and v in params:
        return Fraction(params[v])
    try:
        return Fraction(str(v))
    except ValueError:
        raise BindingError(f"envelopes.phase_s: bound {v!r} is neither a number nor a "
                           "parameter or constant of the model") from None


def check_envelopes(run: Any, envelopes: Mapping[str, Any] | None = None,
                    net: Network | None = None) -> dict[str, Any]:
    """Check the run's phases against the declared envelopes (default: the run's bindings').

    Envelope declarations: ``pointing_deg`` / ``range_error_m`` ``{"in": [...], "max": x}``
    (every control step of those phases), ``alignment_deg`` ``{"at_exit": [...], "max": x}``
    (error when those phases end; a phase cut short by the time bound or a failure is not
    judged), ``energy_J`` ``{"per_phase": {loc: J}}``, ``phase_s``
    ``{loc: seconds, or a parameter or (with ``net``) scalar constant of the model}``.
    """
    env = dict(run.bindings.get("envelopes", {}) if envelopes is None else envelopes)
    checks: list[dict[str, Any]] = []

    def add(name: str, bound: Any, rows: list[tuple[Any, dict[str, Any], Any]]) -> None:
        worst = None
        first = None
        for val, ph, at in rows:
            if val is None:
                continue
            if worst is None or val > worst:
                worst = val
            if first is None and val > bound:
                first = {"time": at, "location": ph["location"], "visit": ph["visit"],
                         "obj": ph.get("obj"), "value": val}
        checks.append({"envelope": name, "bound": bound if not isinstance(bound, Fraction)
                       else frac_str(bound), "worst": worst if not isinstance(worst, Fraction)
                       else frac_str(worst), "ok": first is None,
                       "first_violation": None if first is None else dict(
                           first, value=first["value"] if not isinstance(first["value"], Fraction)
                           else frac_str(first["value"]))})

    for name, field_ in (("pointing_deg", "max_pointing_deg"),
                         ("range_error_m", "max_range_error_m"),
                         ("formation_error_m", "max_formation_error_m")):
        if name in env:
            e = env[name]
            rows = [(p.get(field_), p, p.get("first_envelope_exceed") or p["t_enter"]
                     if name == "pointing_deg" else p["t_enter"])
                    for p in run.phases if p["location"] in e.get("in", [])]
            add(name, float(e["max"]), rows)
    if "alignment_deg" in env:
        e = env["alignment_deg"]
        rows = [(p["exit_pointing_deg"], p, p["t_exit"]) for p in run.phases
                if p["location"] in e.get("at_exit", []) and p["steps"] > 0
                and not p.get("truncated")]
        add("alignment_deg", float(e["max"]), rows)
    if "energy_J" in env:
        for loc, budget in sorted(dict(env["energy_J"].get("per_phase", {})).items()):
            rows = [(p["energy_J"], p, p["t_exit"]) for p in run.phases if p["location"] == loc]
            add(f"energy_J[{loc}]", float(budget), rows)
    if "phase_s" in env:
        names: dict[str, Any] = dict(run.params)
        if net is not None:
            names.update({c.name: c.value for c in net.consts if isinstance(c.value, int)})
        for loc, b in sorted(dict(env["phase_s"]).items()):
            bound = _bound(b, names)
            rows = [(parse_frac(p["duration_s"]), p, p["t_exit"]) for p in run.phases
                    if p["location"] == loc]
            add(f"phase_s[{loc}]", bound, rows)
    return {"ok": all(c["ok"] for c in checks), "checks": checks}


def conformance(net: Network, run: Any) -> dict[str, Any]:
    """Trace replay + envelopes + completeness; ``conforms`` only when all three pass."""
    rp = replay_run(net, run)
    ev = check_envelopes(run, net=net)
    return {"conforms": bool(run.complete and rp["ok"] and ev["ok"]), "complete": run.complete,
            "replay": rp, "envelopes": ev}
