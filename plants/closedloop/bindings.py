"""Declared bindings: which controller runs in which supervisor location, and which plant
condition raises which supervisor input event.  Data, not code in the runner.

A :class:`Bindings` is built from a plain mapping (JSON-able, see :data:`VTXO_BINDINGS`)::

    {"process": "Mission", "dt": 0.1, "target_var": "obj",
     "phases": {"Science": {"law": "smc", "gains": "science", "rate": "full"}, ...},
     "events": [{"event": "accuracy_lost", "in": ["Science"], "signal": "pointing_deg",
                 "above": 0.18, "for_s": 5.0}],
     "envelopes": {...}}

Phase fields
------------
``law``
    ``"lyapunov"``, ``"smc"``, ``"pd"`` (attitude laws of :mod:`plants.controllers.attitude`),
    ``"auv_smc"`` (the AUV pair's SMC, ``"vehicle": "auv-pair"``) or ``"none"`` (the plant is not integrated; requires ``rate = "skip"``).
``gains``
    A key asked of the gain source (:mod:`plants.closedloop.gains`).
``target``
    ``"current"`` (keep the pointing target) or ``"next"`` (on entry, point at the target
    numbered by the supervisor variable ``target_var``); for the AUV pair
    ``"waypoint:N,E,D"`` (the leader's waypoint, NED, m).
``rate``
    How plant time advances in the phase: ``"full"`` (every control step ``dt``),
    ``"coarse:N"`` (steps of ``N dt`` under the same law), ``"window:S"`` (full rate for the
    first ``S`` seconds of the phase and for ``S`` seconds after each injected fault ends;
    the state is held in between) or ``"skip"`` (held for the whole phase: the phase is
    quiescent).  Whatever the rate, the supervisor's own time is exact.
``terminal``
    ``true``: the mission ends here (no plant; the run is complete).

Examples
--------
>>> from tafsm.missions import get_model
>>> b = Bindings.from_dict(VTXO_BINDINGS)
>>> b.phase("Science").law, b.phase("Science").rate
('smc', 'full')
>>> b.check_events(get_model("vtxo"))
[]
>>> bad = dict(VTXO_BINDINGS, events=[{"event": "boom", "in": ["Science"],
...            "signal": "pointing_deg", "above": 1.0, "for_s": 1.0}])
>>> Bindings.from_dict(bad).check_events(get_model("vtxo"))
["events[0]: event 'boom' is not a channel of model vtxo"]
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from tafsm.ir import Network

from .errors import BindingError

__all__ = ["LAWS", "SIGNALS", "VTXO_BINDINGS", "Bindings", "EventRule", "PhaseBinding"]

#: Attitude law names -> kernel law ids (:mod:`plants.controllers.attitude`).
LAWS = {"pd": 0, "smc": 1, "lyapunov": 2, "none": -1, "auv_smc": -2}
#: Plant signals an event rule or an envelope may watch.
SIGNALS = ("pointing_deg", "range_error_m", "formation_error_m")
#: Vehicles the runner can drive.
VEHICLES = ("spacecraft", "auv-pair")


@dataclass(frozen=True)
class PhaseBinding:
    """The controller bound to one location (see the module docstring for the fields)."""

    location: str
    law: str = "none"
    gains: str | None = None
    target: str = "current"
    rate: str = "full"
    terminal: bool = False
    relpos: bool = False

    def rate_kind(self) -> tuple[str, float]:
        """``("full", 1)``, ``("coarse", N)``, ``("window", S)`` or ``("skip", 0)``."""
        kind, _, arg = self.rate.partition(":")
        if kind in ("full", "skip") and not arg:
            return kind, 1.0 if kind == "full" else 0.0
        if kind in ("coarse", "window") and arg:
            try:
                v = float(arg)
            except ValueError:
                v = float("nan")
            if kind == "coarse" and v.is_integer() and v >= 1:
                return kind, v
            if kind == "window" and math.isfinite(v) and v > 0:
                return kind, v
        raise BindingError(f"phases.{self.location}.rate: {self.rate!r} is not 'full', "
                           "'skip', 'coarse:N' (integer N >= 1) or 'window:S' (S > 0 s)")


@dataclass(frozen=True)
class EventRule:
    """``signal`` above ``above`` for more than ``for_s`` seconds, in one of the locations
    ``within``, raises the supervisor input event ``event``."""

    event: str
    within: tuple[str, ...]
    signal: str
    above: float
    for_s: float


@dataclass
class Bindings:
    """Location -> controller and plant condition -> event bindings of one mission."""

    process: str
    dt: float
    target_var: str | None
    phases: dict[str, PhaseBinding]
    events: list[EventRule]
    envelopes: dict[str, Any] = field(default_factory=dict)
    relpos: dict[str, Any] = field(default_factory=dict)
    raw: dict[str, Any] = field(default_factory=dict)
    vehicle: str = "spacecraft"

    def phase(self, location: str) -> PhaseBinding:
        """The binding of ``location``; :class:`BindingError` if there is none."""
        try:
            return self.phases[location]
        except KeyError:
            raise BindingError(f"location {self.process}.{location} has no controller "
                               "binding") from None

    def rules_in(self, location: str, signal: str) -> list[EventRule]:
        """Event rules on ``signal`` that are active in ``location``."""
        return [r for r in self.events if r.signal == signal and location in r.within]

    def check_events(self, net: Network) -> list[str]:
        """Problems with the declared events against the model (empty: all declared inputs)."""
        out = []
        for i, r in enumerate(self.events):
            try:
                ch = net.channel(r.event)
            except KeyError:
                out.append(f"events[{i}]: event {r.event!r} is not a channel of model "
                           f"{net.name}")
                continue
            if not ch.input:
                out.append(f"events[{i}]: channel {r.event!r} of model {net.name} is not an "
                           "input channel")
        return out

    def to_dict(self) -> dict[str, Any]:
        """The declaration this object was built from (JSON-able)."""
        return copy.deepcopy(self.raw)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Bindings:
        """Build and validate bindings from a mapping (see the module docstring).

        Raises
        ------
        BindingError
            Naming the field: unknown law, malformed rate, ``law = "none"`` with a rate
            other than ``skip``, a rule with a non-positive duration, an unknown signal...
        """
        if not isinstance(d, Mapping):
            raise BindingError("bindings must be a mapping")
        known = {"process", "dt", "target_var", "phases", "events", "envelopes", "relpos",
                 "vehicle"}
        extra = sorted(set(d) - known)
        if extra:
            raise BindingError(f"bindings: unknown field(s) {', '.join(extra)}")
        try:
            dt = float(d.get("dt", 0.1))
        except (TypeError, ValueError):
            raise BindingError(f"bindings.dt: {d.get('dt')!r} is not a number") from None
        if not (math.isfinite(dt) and dt > 0):
            raise BindingError(f"bindings.dt must be a positive number of seconds; got {dt}")
        phases: dict[str, PhaseBinding] = {}
        for loc, spec in dict(d.get("phases", {})).items():
            if not isinstance(spec, Mapping):
                raise BindingError(f"phases.{loc} must be a mapping")
            bad = sorted(set(spec) - {"law", "gains", "target", "rate", "terminal", "relpos"})
            if bad:
                raise BindingError(f"phases.{loc}: unknown field(s) {', '.join(bad)}")
            pb = PhaseBinding(location=str(loc), law=str(spec.get("law", "none")),
                              gains=spec.get("gains"), target=str(spec.get("target", "current")),
                              rate=str(spec.get("rate", "full")),
                              terminal=bool(spec.get("terminal", False)),
                              relpos=bool(spec.get("relpos", False)))
            if pb.law not in LAWS:
                raise BindingError(f"phases.{loc}.law: {pb.law!r} is not one of "
                                   f"{', '.join(sorted(LAWS))}")
            if pb.target not in ("current", "next") and not _is_waypoint(pb.target):
                raise BindingError(f"phases.{loc}.target: {pb.target!r} is not 'current', "
                                   "'next' or 'waypoint:N,E,D' (metres)")
            kind, _ = pb.rate_kind()
            if pb.law == "none" and kind != "skip" and not pb.terminal:
                raise BindingError(f"phases.{loc}: law 'none' needs rate 'skip'")
            if pb.law != "none" and pb.gains is None:
                raise BindingError(f"phases.{loc}: law {pb.law!r} needs a 'gains' key")
            phases[str(loc)] = pb
        events = []
        for i, e in enumerate(d.get("events", [])):
            try:
                rule = EventRule(event=str(e["event"]), within=tuple(str(x) for x in e["in"]),
                                 signal=str(e["signal"]), above=float(e["above"]),
                                 for_s=float(e["for_s"]))
            except (KeyError, TypeError, ValueError) as exc:
                raise BindingError(f"events[{i}]: needs event, in (list), signal, above, "
                                   f"for_s ({exc})") from None
            if rule.signal not in SIGNALS:
                raise BindingError(f"events[{i}].signal: {rule.signal!r} is not one of "
                                   f"{', '.join(SIGNALS)}")
            if not (math.isfinite(rule.above) and math.isfinite(rule.for_s)
                    and rule.for_s >= 0):
                raise BindingError(f"events[{i}]: above and for_s must be finite, for_s >= 0")
            events.append(rule)
        vehicle = str(d.get("vehicle", "spacecraft"))
        if vehicle not in VEHICLES:
            raise BindingError(f"bindings.vehicle: {vehicle!r} is not one of "
                               f"{', '.join(VEHICLES)}")
        for loc, pb in phases.items():
            auv_law = pb.law == "auv_smc"
            if pb.law != "none" and auv_law != (vehicle == "auv-pair"):
                raise BindingError(f"phases.{loc}.law: {pb.law!r} does not drive a {vehicle}")
        return cls(process=str(d.get("process", "")), dt=dt, vehicle=vehicle,
                   target_var=d.get("target_var"), phases=phases, events=events,
                   envelopes=dict(d.get("envelopes", {})), relpos=dict(d.get("relpos", {})),
                   raw=copy.deepcopy(dict(d)))


def _is_waypoint(target: str) -> bool:
    kind, _, arg = target.partition(":")
    if kind != "waypoint":
        return False
    try:
        v = [float(x) for x in arg.split(",")]
    except ValueError:
        return False
    return len(v) == 3 and all(math.isfinite(x) for x in v)


#: The VTXO mission's bindings (docs/closed-loop.md explains every entry).
VTXO_BINDINGS: dict[str, Any] = {
    "process": "Mission",
    "dt": 0.1,
    "target_var": "obj",
    "phases": {
        "Commissioning": {"law": "none", "rate": "skip"},
        "NextObject": {"law": "lyapunov", "gains": "slew", "target": "next", "rate": "full",
                       "relpos": True},
        "Transient": {"law": "lyapunov", "gains": "transient", "rate": "full", "relpos": True},
        "Science": {"law": "smc", "gains": "science", "rate": "full", "relpos": True},
        "Stabilization": {"law": "pd", "gains": "hold", "rate": "full", "relpos": True},
        "Decommissioning": {"law": "none", "rate": "skip"},
        "End": {"law": "none", "rate": "skip", "terminal": True},
    },
    "events": [
        {"event": "accuracy_lost", "in": ["Science"], "signal": "pointing_deg",
         "above": 0.18, "for_s": 5.0},
        {"event": "accuracy_lost", "in": ["Science"], "signal": "range_error_m",
         "above": 1.0, "for_s": 5.0},
    ],
    "envelopes": {
        "pointing_deg": {"in": ["Science"], "max": 1.0},
        "alignment_deg": {"at_exit": ["Transient"], "max": 0.18},
        "range_error_m": {"in": ["Science"], "max": 2.0},
        "energy_J": {"per_phase": {"NextObject": 2.0, "Transient": 0.5, "Science": 0.5,
                                   "Stabilization": 0.5}},
        "phase_s": {"Transient": "u2", "Stabilization": "u1", "NextObject": "u4"},
    },
    "relpos": {"enabled": False, "dt": 1.0, "window_s": 600.0,
               "smc": [0.05, 0.01, 0.05], "r_f": [0.0, 0.0, 1000.0]},
}
