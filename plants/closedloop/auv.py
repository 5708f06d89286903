"""The AUV pair in the closed loop: a formation mission supervisor and its two vehicles.

The paper runs the AUV leader–follower formation as a control-only baseline; here the same
SMC (:class:`plants.controllers.auv.AUVSMC`, Table ``tab:auv_all`` gains) is driven by a small
timed automaton, :func:`auv_mission`, written in the tafsm DSL and checked like the VTXO model::

    Transit (t <= TRANSIT) --t >= TRANSIT--> Formation (t <= HOLD) --t >= HOLD--> Surface
    Formation --formation_lost?, retries < 2--> Regroup (t <= REGROUP) --t >= REGROUP--> Formation
    Formation --formation_lost?, retries == 2--> Surface (t <= SURFACE) --t >= SURFACE--> End

:class:`AUVPair` is the plant: leader and follower (state ``(2, 13)`` of :mod:`plants.auv`),
the leader going to its waypoint, the follower holding the offset ``d`` from the leader's
*measured* state, a Gauss–Markov current the controllers know only by its mean, Gaussian
measurement noise -- the set-up of ``plants.scenarios.auv_formation`` -- at 500 Hz with RK4
substeps of at most 0.5 ms (the paper vehicle's stiff yaw damping).  The pair starts near the
formation's waypoint (the long transient of ``auv_formation`` is not repeated here).  A fault is a force step on the follower
(body frame, N).  The watched signal is the formation error ``|p_F − p_L − d|`` [m].

Examples
--------
>>> net = auv_mission()
>>> net.name, [p.name for p in net.processes]
('auv-formation', ['Formation'])
>>> pair = AUVPair(seed=1)
>>> st, k, mx = pair.advance(50, thr=-1.0, hold_steps=0)
>>> st, k, bool(mx > 0)
(0, 50, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tafsm.dsl import NetworkBuilder
from tafsm.expr import And
from tafsm.ir import Network

from .. import quaternion as Q
from ..auv import AUVParams, GaussMarkovCurrent, auv_propagate, rotmat_fast
from ..controllers.auv import AUVSMC
from ..quaternion import qmul_c

__all__ = ["AUV_BINDINGS", "AUVPair", "auv_mission"]

FloatArray = NDArray[np.float64]


def auv_mission(transit: int = 6, hold: int = 10, regroup: int = 3, surface: int = 4,
                max_retry: int = 2) -> Network:
    """The AUV formation mission supervisor (durations in seconds, see the module doc)."""
    net = NetworkBuilder("auv-formation", time_unit="s",
                         doc="AUV leader-follower formation mission (closed-loop example).")
    tr = net.const("TRANSIT", transit, doc="transit to the formation's waypoint")
    ho = net.const("HOLD", hold, doc="formation keeping")
    rg = net.const("REGROUP", regroup, doc="re-forming after a loss of formation")
    su = net.const("SURFACE", surface, doc="ascent to the surface")
    mr = net.const("MAX_RETRY", max_retry, doc="regroups allowed")
    lost = net.channel("formation_lost", input=True,
                       doc="from the formation monitor: |p_F - p_L - d| left its bound")
    ta = net.template("AUVPair", doc="Transit, formation keeping, regroup, surface.")
    t = ta.clock("t", doc="phase timer")
    retries = ta.int("retries", 0, max_retry, 0, doc="regroups so far")
    ta.location("Transit", invariant=t <= tr, initial=True)
    ta.location("Formation", invariant=t <= ho)
    ta.location("Regroup", invariant=t <= rg)
    ta.location("Surface", invariant=t <= su)
    ta.location("End")
    ta.location("SafeHold", safe=True, doc="safe mode entered by the runtime only")
    ta.edge("Transit", "Formation", guard=t >= tr, reset=[t], name="go")
    ta.edge("Formation", "Surface", guard=t >= ho, reset=[t], name="done")
    ta.edge("Formation", "Regroup", guard=retries < mr, sync=lost.recv(), reset=[t],
            assign=[(retries, retries + 1)], name="lost")
    ta.edge("Formation", "Surface", guard=And(retries == mr), sync=lost.recv(), reset=[t],
            name="abort")
    ta.edge("Regroup", "Formation", guard=t >= rg, reset=[t], name="reformed")
    ta.edge("Surface", "End", guard=t >= su, name="surfaced")
    net.process("Formation", ta)
    net.query("AUV-S1", "A[] (deadlock imply Formation.End)", "holds",
              "The mission never stops but in End.", "safety")
    net.query("AUV-L1", "Formation.Transit --> Formation.End", "holds",
              "Every time-divergent run ends the mission.", "liveness")
    return net.build()


@dataclass
class AUVPair:
    """Leader + follower under :class:`AUVSMC` (see the module docstring); ``seed`` draws the
    current and the measurement noise."""

    seed: int
    dt: float = 2e-3
    substeps: int = 0  # 0: RK4 substeps of at most 0.5 ms
    offset: FloatArray = field(default_factory=lambda: np.array([3.0, -1.0, 1.0]))
    leader_p0: FloatArray = field(default_factory=lambda: np.array([1.0, 2.0, 2.8]))
    follower_p0: FloatArray = field(default_factory=lambda: np.array([4.0, 1.0, 3.8]))
    current_mean: FloatArray = field(default_factory=lambda: np.array([0.10, -0.05, 0.0]))
    current_sigma: FloatArray = field(default_factory=lambda: np.array([0.05, 0.05, 0.01]))
    noise: tuple[float, float, float, float] = (0.002, 0.001, 0.002, 0.001)
    waypoint: FloatArray = field(default_factory=lambda: np.array([1.0, 2.0, 3.0]))
    force: FloatArray = field(default_factory=lambda: np.zeros(3))
    x: FloatArray = field(init=False)
    count: int = field(init=False, default=0)
    energy: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        if self.substeps <= 0:
            self.substeps = max(1, math.ceil(self.dt / 5e-4 - 1e-9))
        self.p = AUVParams.paper()
        self.ctrl = AUVSMC(model=self.p)
        # separate streams: sensor noise, ocean current (drawn per call / per step)
        self.rng = np.random.default_rng(np.random.SeedSequence(int(self.seed), spawn_key=(7,)))
        self.current = GaussMarkovCurrent(
            self.current_mean, self.current_sigma, 10.0,
            rng=np.random.default_rng(np.random.SeedSequence(int(self.seed), spawn_key=(8,))))
        self.x = np.zeros((2, 13))
        self.x[0, 0:3] = self.leader_p0
        self.x[1, 0:3] = self.follower_p0
        self.x[:, 3] = 1.0
        self.tau = np.zeros((2, 6))
        self._buf = np.zeros((0, 4, 2, 3))
        self._dq = np.zeros((0, 2, 4))
        self._bi = 0

    def formation_error(self) -> float:
        """``|p_F − p_L − d|`` [m] now."""
        return float(np.linalg.norm(self.x[1, 0:3] - self.x[0, 0:3] - self.offset))

    def attitude_error_deg(self) -> float:
        """The larger of the two vehicles' attitude errors against level flight [deg]."""
        return float(np.degrees(np.max(Q.angle(self.x[:, 3:7] / np.linalg.norm(
            self.x[:, 3:7], axis=1, keepdims=True)))))

    def _noise(self) -> tuple[FloatArray, FloatArray]:
        """This step's measurement noise (position, attitude, DVL, gyro draws) and the
        attitude noise quaternions, drawn in fixed blocks of 256 steps so that the sequence
        does not depend on how the runner splits the steps into calls."""
        if self._bi >= self._buf.shape[0]:
            self._buf = self.rng.standard_normal((256, 4, 2, 3))
            self._dq = Q.from_rotvec(self.noise[1] * self._buf[:, 1].reshape(-1, 3)).reshape(
                256, 2, 4)
            self._bi = 0
        i = self._bi
        self._bi += 1
        return self._buf[i], self._dq[i]

    def advance(self, nsteps: int, thr: float, hold_steps: int) -> tuple[int, int, float]:
        """Up to ``nsteps`` control steps; ``(status, steps, max formation error)`` with
        status 0 done, 1 the rule fired (error above ``thr`` for more than ``hold_steps``
        steps), 2 non-finite state, 3 diverged (speed above 20 m/s)."""
        sp, _, sv, sw = self.noise
        qd = np.tile([1.0, 0.0, 0.0, 0.0], (2, 1))
        wd = np.zeros((2, 3))
        vd0 = np.zeros(3)
        mx = 0.0
        for k in range(1, nsteps + 1):
            x = self.x
            vc = self.current.value
            nz, dqk = self._noise()
            xm = x.copy()
            xm[:, 0:3] += sp * nz[0]
            xm[:, 3:7] = np.stack(qmul_c(*x[:, 3:7].T, *dqk.T), axis=1)
            xm[:, 7:10] += sv * nz[2]
            xm[:, 10:13] += sw * nz[3]
            vL = rotmat_fast(xm[0:1, 3:7])[0] @ xm[0, 7:10]
            rd = np.stack([self.waypoint, xm[0, 0:3] + self.offset])
            tau = self.ctrl._command(xm, rd, np.stack([vd0, vL]), qd, wd,
                                     np.tile(self.current.mean, (2, 1)))
            tau[1, 0:3] += self.force
            self.tau = tau
            self.x = auv_propagate(x, tau, vc, self.p, self.dt, self.substeps)
            self.current.step(self.dt)
            nu = self.x[:, 7:13]
            self.energy += self.dt * float(np.sum(np.abs(tau * nu)))
            if not np.all(np.isfinite(self.x)):
                return 2, k, mx
            e = self.formation_error()
            mx = max(mx, e)
            if float(np.max(np.linalg.norm(self.x[:, 7:10], axis=1))) > 20.0:
                return 3, k, mx
            self.count = self.count + 1 if (thr >= 0 and e > thr) else 0
            if thr >= 0 and self.count > hold_steps:
                return 1, k, mx
        return 0, nsteps, mx

    def to_json(self) -> dict[str, Any]:
        return {"x": self.x.tolist(), "seed": self.seed, "dt": self.dt}


#: Bindings of :func:`auv_mission`: the same SMC in every phase, with the leader's waypoint
#: at depth during transit and formation keeping and at the surface at the end.
AUV_BINDINGS: dict[str, Any] = {
    "vehicle": "auv-pair",
    "process": "Formation",
    "dt": 0.002,
    "phases": {
        "Transit": {"law": "auv_smc", "gains": "auv", "target": "waypoint:1,2,3"},
        "Formation": {"law": "auv_smc", "gains": "auv", "target": "waypoint:1,2,3"},
        "Regroup": {"law": "auv_smc", "gains": "auv", "target": "waypoint:1,2,3"},
        "Surface": {"law": "auv_smc", "gains": "auv", "target": "waypoint:1,2,0"},
        "End": {"law": "none", "rate": "skip", "terminal": True},
    },
    "events": [
        {"event": "formation_lost", "in": ["Formation"], "signal": "formation_error_m",
         "above": 0.05, "for_s": 0.5},
    ],
    "envelopes": {
        "formation_error_m": {"in": ["Formation"], "max": 0.25},
        "phase_s": {"Transit": "TRANSIT", "Formation": "HOLD", "Regroup": "REGROUP"},
    },
}
