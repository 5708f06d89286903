"""The co-simulation: the verified supervisor schedules phases, each phase runs its controller.

:func:`simulate` runs one closed loop.  The :class:`tafsm.runtime.Supervisor` of the mission
takes its own edges at the exact (rational) instants the model prescribes; between two of its
moves the plant advances under the controller that :class:`~plants.closedloop.bindings.Bindings`
binds to the current location, and the plant's event rules (e.g. "pointing error above 0.18°
for more than 5 s in Science") deliver supervisor input events at the control step where they
fire.

Time.  The plant runs on a grid of control steps ``h = N·dt`` (``N = 1`` at full rate,
``coarse:N``) counted from the phase entry, exactly as rationals; a step that begins before
a phase ends completes under that phase's law (the controller switch happens at the next
sample, at most one step late, like a sampled flight computer).  A plant event found at the
end of step ``i`` is delivered at ``t_entry + i·h``, exactly.  Held (``skip``) phases and the
held parts of ``window:S`` phases do not integrate the plant: its state is frozen, no event
can fire there and no energy is spent.  The supervisor's clocks never see the plant's float
time: every delay handed to it is an exact rational.

Bad input.  A location with no binding, an event the model does not declare, a plant state
that becomes NaN/inf or diverges (body rate above ``w_max``), an event that no edge can take
or an invariant that would be violated (the runtime's safe mode), a deadlock or an ambiguous
choice: the run stops with a :class:`RunFailure` (kind, step, time, location, value), keeps
the partial trace and marks it incomplete.

Examples
--------
>>> from tafsm.missions import get_model
>>> run = simulate(get_model("vtxo"), seed=1, horizon=5184200, backend="python")
>>> run.complete, run.ended, run.failure is None
(True, False, True)
>>> [p["location"] for p in run.phases]
['Commissioning', 'NextObject', 'Transient', 'Science']
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tafsm.errors import AmbiguousChoice, SupervisorError
from tafsm.exact import frac_str
from tafsm.ir import Network
from tafsm.runtime import Supervisor, to_time

from ..errors import PlantsError
from ..spacecraft import inertia_components
from ._kernel import SegmentParams, SegmentState, resolve_backend, run_segment
from .auv import AUVPair
from .bindings import LAWS, VTXO_BINDINGS, Bindings, PhaseBinding
from .errors import BindingError
from .gains import FixedGains, GainContext, GainSource, PhaseGains
from .relpos import RelPosChannel
from .scenario import Fault, Scenario, ScenarioConfig, sample_scenario, target_attitude

__all__ = ["ClosedLoopRun", "RunFailure", "simulate", "write_json_atomic", "write_lines_atomic"]

FloatArray = NDArray[np.float64]
#: Rate above which the attitude plant counts as diverged [rad/s].
W_MAX = 2.0
#: Recorded samples per phase, at most (the figures need no more).
MAX_SAMPLES_PER_PHASE = 2000


@dataclass
class RunFailure:
    """Why a run stopped early: ``kind`` (``no-binding``, ``undeclared-event``, ``non-finite``,
    ``diverged``, ``safe-mode``, ``deadlock``, ``ambiguous``, ``zeno``, ``gains``), the trace
    record number ``step``, supervisor ``time``, ``location``, the offending ``value``, and a
    sentence."""

    kind: str
    step: int
    time: str
    location: str
    value: Any
    message: str

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "step": self.step, "time": self.time,
                "location": self.location, "value": self.value, "message": self.message}


@dataclass
class ClosedLoopRun:
    """One closed-loop run: its merged timed trace, phases, plant events and samples.

    ``complete``: no failure (the mission ended, or the time bound was reached);
    ``ended``: the supervisor reached a terminal location.  ``trace`` holds the supervisor's
    own records (``src = "supervisor"``, exactly what :class:`~tafsm.runtime.Supervisor`
    logs) interleaved with the plant's (``src = "plant"``: phase summaries, events, gains).
    """

    model: str
    model_sha256: str
    params: dict[str, int]
    seed: int
    scenario: dict[str, Any]
    bindings: dict[str, Any]
    complete: bool
    ended: bool
    failure: RunFailure | None
    end_time: str
    trace: list[dict[str, Any]]
    phases: list[dict[str, Any]]
    events: list[dict[str, Any]]
    samples: dict[str, FloatArray]
    sim_seconds: float
    plant_steps: int

    def supervisor_records(self) -> list[dict[str, Any]]:
        """The supervisor's records, in order (what conformance replays)."""
        return [r for r in self.trace if r.get("src") == "supervisor"]

    def summary(self) -> dict[str, Any]:
        """A JSON-able summary (no samples)."""
        return {
            "model": self.model, "model_sha256": self.model_sha256, "params": self.params,
            "seed": self.seed, "complete": self.complete, "ended": self.ended,
            "failure": None if self.failure is None else self.failure.to_json(),
            "end_time": self.end_time, "phases": len(self.phases),
            "events": [{"time": e["time"], "event": e["event"], "signal": e["signal"],
                        "value": e["value"]} for e in self.events],
            "plant_steps": self.plant_steps,
            "max_science_pointing_deg": max(
                (p["max_pointing_deg"] for p in self.phases
                 if p["location"] == "Science" and p["max_pointing_deg"] is not None),
                default=None),
            "energy_J": float(sum(p["energy_J"] for p in self.phases)),
        }

    def write_trace(self, path: str) -> None:
        """Write the merged trace as JSON lines, atomically; the last line says whether the
        trace is complete (``{"kind": "end", "complete": ...}``)."""
        write_lines_atomic(path, [json.dumps(r, sort_keys=True) for r in self.trace])


def write_lines_atomic(path: str, lines: list[str]) -> None:
    """Write ``lines`` to ``path`` via a temporary file and :func:`os.replace`."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=d)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            for ln in lines:
                fh.write(ln + "\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json_atomic(path: str, obj: Any) -> None:
    """Write ``obj`` as indented, key-sorted JSON to ``path`` atomically."""
    write_lines_atomic(path, [json.dumps(obj, indent=2, sort_keys=True)])


class _Stop(Exception):
    def __init__(self, failure: RunFailure):
        self.failure = failure


def _err_deg(x: FloatArray, qf: FloatArray) -> float | None:
    """True pointing error [deg] of state ``x`` against ``qf``: the angle of ``qf* ⊗ q``,
    ``2 atan2(|δq_v|, |δq0|)`` (:mod:`plants.quaternion`'s convention); None if not finite."""
    q0, q1, q2, q3 = (float(v) for v in x[:4])
    f0, f1, f2, f3 = (float(v) for v in qf)
    d0 = f0 * q0 + f1 * q1 + f2 * q2 + f3 * q3
    d1 = f0 * q1 - f1 * q0 - (f2 * q3 - f3 * q2)
    d2 = f0 * q2 - f2 * q0 - (f3 * q1 - f1 * q3)
    d3 = f0 * q3 - f3 * q0 - (f1 * q2 - f2 * q1)
    v = math.sqrt(d1 * d1 + d2 * d2 + d3 * d3)
    if not (math.isfinite(v) and math.isfinite(d0)) or (v == 0.0 and d0 == 0.0):
        return None
    return math.degrees(2.0 * math.atan2(v, abs(d0)))


def _gain_context(x: FloatArray, qf: FloatArray) -> GainContext:
    """The gain source's view of the state, in the target frame: ``q0 = q_f* ⊗ q`` (scalar
    part made >= 0), ``q_f = 1``, ``ω_f = 0``; body rates as they are.  The attitude
    dynamics, the sensors and the laws are invariant under a constant rotation of the
    reference frame, so a predictor trained on slews to targets near the identity (as
    f_θ's declared domain is) answers for any target.  Weights ``w`` = (1, 1, 0.5): mid-range
    of the learning set-up's ``w_E``, ``w_e``, ``w_T``."""
    f0, f1, f2, f3 = (float(v) for v in qf)
    q0, q1, q2, q3 = (float(v) for v in x[:4])
    d = np.array([f0 * q0 + f1 * q1 + f2 * q2 + f3 * q3,
                  f0 * q1 - f1 * q0 - (f2 * q3 - f3 * q2),
                  f0 * q2 - f2 * q0 - (f3 * q1 - f1 * q3),
                  f0 * q3 - f3 * q0 - (f1 * q2 - f2 * q1)])
    if d[0] < 0:
        d = -d
    return GainContext(tuple(float(v) for v in d), tuple(float(v) for v in x[4:7]),
                       (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 0.5))


def _finite_list(v: FloatArray) -> list[float | None]:
    """A JSON-safe list: non-finite entries as None."""
    return [float(a) if math.isfinite(a) else None for a in np.asarray(v, float).ravel()]


class _Loop:
    """State of one co-simulation (see :func:`simulate`)."""

    def __init__(self, net: Network, bindings: Bindings, scenario: Scenario,
                 params: Mapping[str, int] | None, gains: GainSource, backend: str,
                 record_dt: float):
        self.net = net
        self.b = bindings
        self.sc = scenario
        self.jc = inertia_components(scenario.J)
        self.gains = gains
        self.backend = resolve_backend(backend)
        self.sup = Supervisor(net, params)
        self.trace: list[dict[str, Any]] = []
        self._seen = 0
        self.phases: list[dict[str, Any]] = []
        self.events: list[dict[str, Any]] = []
        self.samples: list[FloatArray] = []
        self.dt = Fraction(str(bindings.dt))
        self.record_dt = record_dt
        self.plant = SegmentState.initial(scenario.q0, scenario.w0, seed=scenario.seed)
        self.qf = np.asarray(scenario.q0, dtype=float).copy()  # hold the initial attitude
        self.tp = Fraction(0)  # plant time (exact)
        self.plant_steps = 0
        self.visits: dict[str, int] = {}
        self.cur: dict[str, Any] | None = None
        self.auv: AUVPair | None = None
        if bindings.vehicle == "auv-pair":
            self.auv = AUVPair(seed=scenario.seed, dt=float(bindings.dt))
        rp = dict(bindings.relpos)
        self.relpos: RelPosChannel | None = None
        if rp.get("enabled"):
            self.relpos = RelPosChannel(dr=scenario.relpos_dr, dv=scenario.relpos_dv,
                                        r_f=np.asarray(rp.get("r_f", [0, 0, 1000.0]), float),
                                        gains=tuple(rp.get("smc", (0.05, 0.01, 0.05))),
                                        dt=float(rp.get("dt", 1.0)))
            self.rp_dt = Fraction(str(float(rp.get("dt", 1.0))))
            self.rp_window = float(rp.get("window_s", 600.0))
            self.rp_t = Fraction(0)
        pname = bindings.process or net.processes[0].name
        names = [p.name for p in self.sup.system.processes]
        if pname not in names:
            raise BindingError(f"bindings.process: {pname!r} is not a process of model "
                               f"{net.name} (processes: {', '.join(names)})")
        self.proc = pname

    # ---- trace ------------------------------------------------------------------------
    def flush(self) -> None:
        recs = self.sup.records
        for r in recs[self._seen:]:
            rr = dict(r)
            rr["src"] = "supervisor"
            rr["n"] = len(self.trace)
            self.trace.append(rr)
        self._seen = len(recs)

    def log(self, kind: str, **extra: Any) -> dict[str, Any]:
        self.flush()
        rec = {"n": len(self.trace), "src": "plant", "kind": kind,
               "time": frac_str(self.sup.time)}
        rec.update(extra)
        self.trace.append(rec)
        return rec

    def fail(self, kind: str, value: Any, message: str) -> _Stop:
        self.flush()
        f = RunFailure(kind, len(self.trace), frac_str(self.sup.time), self.loc(), value,
                       message)
        return _Stop(f)

    def loc(self) -> str:
        return self.sup.locations.get(self.proc, "?")

    # ---- phases -----------------------------------------------------------------------
    def enter(self) -> None:
        loc = self.loc()
        self.close_phase()
        try:
            pb = self.b.phase(loc)
        except BindingError as exc:
            raise self.fail("no-binding", loc, str(exc)) from None
        self.visits[loc] = self.visits.get(loc, 0) + 1
        visit = self.visits[loc]
        if pb.target == "next" and self.b.target_var:
            obj = self.sup.vars.get(f"{self.proc}.{self.b.target_var}")
            try:
                self.qf = target_attitude(int(obj))  # type: ignore[arg-type]
            except (KeyError, TypeError):
                raise self.fail("no-binding", obj, f"{self.proc}.{self.b.target_var} = {obj} "
                                f"names no science target") from None
        if self.auv is not None and pb.target.startswith("waypoint:"):
            self.auv.waypoint = np.array([float(v) for v in pb.target[9:].split(",")])
        g: PhaseGains | None = None
        if pb.law not in ("none", "auv_smc"):
            ctx = _gain_context(self.plant.x, self.qf)
            try:
                g = self.gains.gains(str(pb.gains), ctx)
            except BindingError as exc:
                raise self.fail("gains", pb.gains, str(exc)) from None
            if g.law != pb.law:
                raise self.fail("gains", g.law, f"gain source gave {g.law!r} gains for "
                                f"{loc}, which binds {pb.law!r}")
            self.log("gains", location=loc, key=pb.gains, **g.to_json())
        t0 = self.sup.time
        faults = []
        for f in self.sc.faults:
            if f.location == loc and f.visit == visit:
                fa = t0 + to_time(f.offset_s)
                faults.append((fa, fa + to_time(f.duration_s), np.asarray(f.torque, float), f))
        kind, arg = pb.rate_kind()
        h = self.dt * int(arg) if kind == "coarse" else self.dt
        active: list[tuple[Fraction, Fraction | None]]
        if kind == "skip" or pb.law == "none":
            active = []
        elif kind == "window":
            w = to_time(arg)
            active = [(t0, t0 + w)]
            active += [(fa, fb + w) for fa, fb, _, _ in faults]
        else:
            active = [(t0, None)]
        if self.relpos is not None:
            self.relpos.reset_rule()
        self.tp = max(self.tp, t0)
        self.cur = {"pb": pb, "g": g, "h": h, "faults": faults, "active": active, "t0": t0,
                    "visit": visit, "energy0": float(self.plant.acc[0]), "steps": 0,
                    "max_err": None, "k_env": None, "rp_max": None, "rp_t0": t0}
        self.plant.count[0] = 0
        self.cur["rec"] = {"location": loc, "visit": visit, "t_enter": frac_str(t0),
                           "obj": self.sup.vars.get(f"{self.proc}.{self.b.target_var}")
                           if self.b.target_var else None,
                           "law": pb.law, "rate": pb.rate,
                           "gains_source": None if g is None else g.source,
                           "entry_pointing_deg": _err_deg(self.plant.x, self.qf),
                           "truncated": False}
        if self.auv is not None:
            self.cur["rec"]["entry_formation_error_m"] = self.auv.formation_error()
            self.cur["energy0"] = self.auv.energy
            self.cur["fe_max"] = None
            self.auv.count = 0

    def close_phase(self) -> None:
        c = self.cur
        if c is None:
            return
        rec = c["rec"]
        rec["t_exit"] = frac_str(self.sup.time)
        rec["duration_s"] = frac_str(self.sup.time - c["t0"])
        rec["steps"] = c["steps"]
        rec["energy_J"] = float(self.plant.acc[0]) - c["energy0"]
        rec["max_pointing_deg"] = c["max_err"]
        rec["exit_pointing_deg"] = _err_deg(self.plant.x, self.qf)
        rec["first_envelope_exceed"] = c["k_env"]
        rec["max_range_error_m"] = c["rp_max"]
        if self.auv is not None:
            rec["energy_J"] = self.auv.energy - c["energy0"]
            rec["max_formation_error_m"] = c["fe_max"]
            rec["exit_formation_error_m"] = self.auv.formation_error()
            rec["max_pointing_deg"] = rec["exit_pointing_deg"] = None
        self.phases.append(rec)
        self.log("phase", **rec)
        self.cur = None

    # ---- plant ------------------------------------------------------------------------
    def _is_active(self, t: Fraction) -> tuple[bool, Fraction | None]:
        """Whether the plant integrates at ``t`` and the next instant that changes."""
        c = self.cur
        assert c is not None
        nxt: Fraction | None = None
        on = False
        for a, b in c["active"]:
            if a <= t and (b is None or t < b):
                on = True
                if b is not None:
                    nxt = b if nxt is None else min(nxt, b)
            elif a > t:
                nxt = a if nxt is None else min(nxt, a)
        for fa, fb, _, _ in c["faults"]:
            for e in (fa, fb):
                if e > t:
                    nxt = e if nxt is None else min(nxt, e)
        return on, nxt

    def _segment(self, t_stop: Fraction, h: Fraction) -> tuple[int, FloatArray] | None:
        """Skip held time; then the steps of the next integrated segment (up to ``t_stop`` or
        the next hold / fault boundary) and the fault torque (force) acting in it.  None when
        ``t_stop`` is reached without integrating."""
        c = self.cur
        assert c is not None
        while self.tp < t_stop:
            on, nxt = self._is_active(self.tp)
            seg_end = t_stop if nxt is None else min(t_stop, nxt)
            if not on:
                self.tp = seg_end
                continue
            extra = np.zeros(3)
            for fa, fb, tq, _ in c["faults"]:
                if fa <= self.tp < fb:
                    extra = extra + tq
            return math.ceil((seg_end - self.tp) / h), extra
        return None

    def advance(self, t_stop: Fraction) -> tuple[Fraction, str, str, float] | None:
        """Advance the plant to ``t_stop``; an event fired before it -> (time, event,
        signal, value)."""
        if self.auv is not None:
            return self._advance_auv(t_stop)
        c = self.cur
        assert c is not None
        pb: PhaseBinding = c["pb"]
        loc = pb.location
        h: Fraction = c["h"]
        hf = float(h)
        env = dict(self.b.envelopes.get("pointing_deg", {}))
        env_rad = math.radians(float(env["max"])) if loc in env.get("in", []) else -1.0
        rules = self.b.rules_in(loc, "pointing_deg")
        rule = min(rules, key=lambda r: r.above) if rules else None
        rp_rules = self.b.rules_in(loc, "range_error_m")
        rp_rule = min(rp_rules, key=lambda r: r.above) if rp_rules else None
        while (seg := self._segment(t_stop, h)) is not None:
            n, extra = seg
            limit = self.tp + n * h
            # relative position first (uncoupled; cheap to roll back)
            rp_fire: tuple[Fraction, float] | None = None
            snap = None
            if self.relpos is not None and pb.relpos:
                snap = (self.relpos.snapshot(), self.rp_t, c["rp_max"])
                rp_fire = self._relpos_run(limit, rp_rule)
                if rp_fire is not None:
                    n = math.ceil((rp_fire[0] - self.tp) / h)
            bias = self.sc.bias + extra
            g = c["g"]
            p = SegmentParams(
                law=LAWS[pb.law], gains=np.asarray(g.values, float), J=self.sc.J, jc=self.jc,
                bias=bias,
                dn=np.full(3, self.sc.torque_noise_max), qn=self.sc.star_tracker_max,
                wn=self.sc.gyro_max, qf=self.qf, dt=hf,
                thr_rad=math.radians(rule.above) if rule else -1.0,
                hold_steps=math.ceil(rule.for_s / hf - 1e-9) if rule else 0,
                w_max=W_MAX, env_rad=env_rad)
            rec_every = max(1, round(self.record_dt / hf),
                            math.ceil(n / MAX_SAMPLES_PER_PHASE))
            try:
                r = run_segment(self.plant, p, n, rec_every=rec_every, backend=self.backend)
            except PlantsError as exc:
                raise self.fail("non-finite", None, f"plant rejected its input: {exc}") from None
            t_begin = self.tp
            self.tp = self.tp + r.steps * h
            self.plant_steps += r.steps
            c["steps"] += r.steps
            if r.rec.size:
                t = float(t_begin) + r.rec[:, 0] * hf
                self.samples.append(np.column_stack([
                    t, np.degrees(r.rec[:, 11]), r.rec[:, 8:11], r.rec[:, 5:8],
                    np.full(t.size, float(self._loc_index(loc))), np.full(t.size, np.nan)]))
            if r.max_err_rad == r.max_err_rad:
                m = math.degrees(r.max_err_rad)
                c["max_err"] = m if c["max_err"] is None else max(c["max_err"], m)
            if r.k_env >= 0 and c["k_env"] is None:
                c["k_env"] = frac_str(t_begin + r.k_env * h)
            if r.status in (2, 3):
                if snap is not None and self.relpos is not None:
                    self.relpos.restore(snap[0])
                    self.rp_t, c["rp_max"] = snap[1], snap[2]
                self.sup_time_to(self.tp)
                kind = "non-finite" if r.status == 2 else "diverged"
                val = _finite_list(self.plant.x)
                raise self.fail(kind, val, f"attitude plant {kind} at plant step "
                                f"{self.plant_steps} (t = {frac_str(self.tp)} s) in {loc}: "
                                f"state {[f'{v:.6g}' for v in self.plant.x]}")
            if r.status == 1 and rule is not None:
                te = self.tp
                if snap is not None and self.relpos is not None and (
                        rp_fire is None or rp_fire[0] > te):
                    self.relpos.restore(snap[0])
                    self.rp_t, c["rp_max"] = snap[1], snap[2]
                    self._relpos_run(te, None)
                err = _err_deg(self.plant.x, self.qf)
                return te, rule.event, "pointing_deg", float("nan") if err is None else err
            if rp_fire is not None and rp_rule is not None:
                return rp_fire[0], rp_rule.event, "range_error_m", rp_fire[1]
        return None

    def _advance_auv(self, t_stop: Fraction) -> tuple[Fraction, str, str, float] | None:
        """The AUV pair's plant advance (same grid, holds and faults as the spacecraft's)."""
        c = self.cur
        auv = self.auv
        assert c is not None and auv is not None
        pb: PhaseBinding = c["pb"]
        loc = pb.location
        h: Fraction = c["h"]
        rules = self.b.rules_in(loc, "formation_error_m")
        rule = min(rules, key=lambda r: r.above) if rules else None
        thr = rule.above if rule else -1.0
        hold = math.ceil(rule.for_s / float(h) - 1e-9) if rule else 0
        rec_every = max(1, round(self.record_dt / float(h)))
        while (seg := self._segment(t_stop, h)) is not None:
            n, auv.force = seg
            k = 0
            status = 0
            while k < n and status == 0:
                m = min(rec_every - (self.plant_steps % rec_every), n - k)
                status, done, mx = auv.advance(m, thr, hold)
                k += done
                self.plant_steps += done
                c["steps"] += done
                c["fe_max"] = mx if c["fe_max"] is None else max(c["fe_max"], mx)
                tt = float(self.tp + k * h)
                self.samples.append(np.array([[
                    tt, auv.attitude_error_deg(), *auv.tau[1, 0:3], *auv.x[1, 10:13],
                    float(self._loc_index(loc)), auv.formation_error()]]))
            self.tp = self.tp + k * h
            if status in (2, 3):
                self.sup_time_to(self.tp)
                kind = "non-finite" if status == 2 else "diverged"
                raise self.fail(kind, _finite_list(auv.x), f"AUV pair {kind} at plant step "
                                f"{self.plant_steps} (t = {frac_str(self.tp)} s) in {loc}")
            if status == 1 and rule is not None:
                return self.tp, rule.event, "formation_error_m", auv.formation_error()
        return None

    def _relpos_run(self, t_until: Fraction, rule: Any) -> tuple[Fraction, float] | None:
        """Advance the relative channel to ``t_until`` within its window of the phase."""
        c = self.cur
        ch = self.relpos
        assert c is not None and ch is not None
        t0 = c["t0"]
        self.rp_t = max(self.rp_t, t0)
        w_end = t0 + to_time(self.rp_window)
        end = min(t_until, w_end)
        if self.rp_t >= end:
            self.rp_t = max(self.rp_t, t_until) if t_until > w_end else self.rp_t
            return None
        n = math.ceil((end - self.rp_t) / self.rp_dt)
        thr = rule.above if rule else -1.0
        hold = math.ceil(rule.for_s / float(self.rp_dt) - 1e-9) if rule else 0
        try:
            fired, k, mx = ch.advance(n, thr, hold)
        except FloatingPointError as exc:
            raise self.fail("non-finite", None, f"relative-position plant: {exc}") from None
        c["rp_max"] = mx if c["rp_max"] is None else max(c["rp_max"], mx)
        self.rp_t = self.rp_t + k * self.rp_dt
        if fired:
            return self.rp_t, ch.range_error()
        return None

    def _loc_index(self, loc: str) -> int:
        names = list(self.b.phases)
        return names.index(loc) if loc in names else -1

    def sup_time_to(self, t: Fraction) -> None:
        """Bring the supervisor to ``t`` (<= its next move) without letting it act."""
        if t > self.sup.time:
            hi, strict = self.sup.max_delay()
            d = t - self.sup.time
            if hi is not None and (d > hi or (strict and d == hi)):
                d = hi
            if d > 0:
                self.sup.delay(d)

    # ---- the loop ---------------------------------------------------------------------
    def run(self, horizon: Fraction | None, max_steps: int) -> tuple[bool, bool, RunFailure | None]:
        problems = self.b.check_events(self.net)
        if problems:
            raise self.fail("undeclared-event", problems[0].split("'")[1], "; ".join(problems))
        steps = 0
        self.enter()
        while True:
            zero = 0
            while True:
                try:
                    j = self.sup.step()
                except AmbiguousChoice as exc:
                    raise self.fail("ambiguous", None, str(exc)) from None
                except SupervisorError as exc:
                    raise self.fail("supervisor", None, str(exc)) from None
                if j is None:
                    break
                zero += 1
                steps += 1
                if zero > 10_000 or steps > max_steps:
                    raise self.fail("zeno", zero, f"more than {zero - 1} supervisor steps at "
                                    f"t = {frac_str(self.sup.time)}")
                self.enter()
            if self.sup.in_safe_mode:
                why = self.sup.records[-1].get("reason")
                raise self.fail("safe-mode", why, f"supervisor entered safe mode: {why}")
            pb = self.b.phase(self.loc())
            if pb.terminal:
                self.close_phase()
                return True, True, None
            d = self.sup.next_delay()
            if d is None:
                hi, _ = self.sup.max_delay()
                what = ("time is bounded and no edge can be taken" if hi is not None
                        else "no edge can ever be taken and the location is not terminal")
                raise self.fail("deadlock", self.loc(), f"supervisor deadlock in "
                                f"{self.proc}.{self.loc()} at t = {frac_str(self.sup.time)}: "
                                f"{what}")
            t_next = self.sup.time + d
            t_stop = t_next if horizon is None else min(t_next, horizon)
            ev = self.advance(t_stop) if t_stop > self.sup.time else None
            if ev is not None and ev[0] < t_next and (horizon is None or ev[0] <= horizon):
                te, event, signal, value = ev
                self.sup.delay(te - self.sup.time)
                self.log("plant-event", event=event, signal=signal, value=value,
                         location=self.loc())
                self.events.append({"time": frac_str(te), "event": event, "signal": signal,
                                    "value": value, "location": self.loc()})
                try:
                    self.sup.event(event)
                except SupervisorError as exc:
                    raise self.fail("undeclared-event", event, str(exc)) from None
                if self.sup.in_safe_mode:
                    why = self.sup.records[-1].get("reason")
                    raise self.fail("safe-mode", event, f"event {event} in "
                                    f"{self.proc}.{self.loc()}: {why}")
                steps += 1
                self.enter()
                continue
            if ev is not None:
                self.log("event-suppressed", event=ev[1], signal=ev[2], value=ev[3],
                         at=frac_str(ev[0]), why="the phase ended at the same instant")
            if t_stop > self.sup.time:
                self.sup.delay(t_stop - self.sup.time)
            if horizon is not None and t_stop >= horizon and t_stop < t_next:
                if self.cur is not None:
                    self.cur["rec"]["truncated"] = True
                self.close_phase()
                return True, False, None


def simulate(
    network: Network,
    *,
    bindings: Bindings | Mapping[str, Any] | None = None,
    params: Mapping[str, int] | None = None,
    seed: int = 0,
    scenario: Scenario | None = None,
    config: ScenarioConfig | None = None,
    faults: list[Fault] | None = None,
    gains: GainSource | None = None,
    horizon: object | None = None,
    backend: str = "auto",
    record_dt: float = 1.0,
    max_steps: int = 100_000,
) -> ClosedLoopRun:
    """Run one closed loop of ``network`` (see the module docstring).

    Parameters
    ----------
    network : Network
        The mission model (e.g. ``get_model("vtxo")``).
    bindings : Bindings or mapping, optional
        Location/event bindings (default :data:`~plants.closedloop.bindings.VTXO_BINDINGS`).
    params : mapping, optional
        Model parameter values (u1, u2, u4 for vtxo).
    seed : int
        Run seed: the scenario is ``sample_scenario(seed, config, faults)`` unless given.
    scenario, config, faults : optional
        A fixed scenario, or the distributions and extra faults to sample one.
    gains : GainSource, optional
        Default :class:`~plants.closedloop.gains.FixedGains`.
    horizon : time, optional
        Stop at this supervisor time (exact); default: run to the end of the mission.
    backend : ``"auto"``, ``"numba"``, ``"python"``
        Plant kernel back end (same results up to the last bit of libm functions).
    record_dt : float
        Sampling of the recorded trajectories [s] (at most 2000 samples per phase).
    max_steps : int
        Bound on supervisor steps (a Zeno guard).

    Returns
    -------
    ClosedLoopRun

    Raises
    ------
    BindingError
        Malformed bindings (before the run starts).
    """
    b = bindings if isinstance(bindings, Bindings) else Bindings.from_dict(
        VTXO_BINDINGS if bindings is None else bindings)
    sc = scenario if scenario is not None else sample_scenario(seed, config, faults)
    loop = _Loop(network, b, sc, params, gains or FixedGains(), backend, record_dt)
    hz = None if horizon is None else to_time(horizon)
    failure: RunFailure | None = None
    ended = False
    try:
        _ok, ended, failure = loop.run(hz, max_steps)
    except _Stop as st:
        failure = st.failure
        if loop.cur is not None:
            loop.cur["rec"]["truncated"] = True
            loop.close_phase()
    loop.flush()
    end = {"n": len(loop.trace), "src": "plant", "kind": "end", "time": frac_str(loop.sup.time),
           "complete": failure is None, "ended": ended,
           "failure": None if failure is None else failure.to_json()}
    loop.trace.append(end)
    smp = (np.concatenate(loop.samples) if loop.samples else np.zeros((0, 10)))
    samples = {"t": smp[:, 0], "pointing_deg": smp[:, 1], "tau": smp[:, 2:5],
               "w": smp[:, 5:8], "phase": smp[:, 8], "formation_error_m": smp[:, 9]}
    return ClosedLoopRun(
        model=network.name, model_sha256=str(loop.sup.records[0]["model_sha256"]),
        params=dict(sorted(loop.sup.system.params.items())), seed=sc.seed,
        scenario=sc.to_json(), bindings=b.to_dict(), complete=failure is None, ended=ended,
        failure=failure, end_time=frac_str(loop.sup.time), trace=loop.trace,
        phases=loop.phases, events=loop.events, samples=samples,
        sim_seconds=float(loop.sup.time), plant_steps=loop.plant_steps)
