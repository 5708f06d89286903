r"""Phase-wise tuning problems evaluated by the batch attitude kernel (one call per population).

**Transient** (Lyapunov law, decision ``(k1, k2, T)``): a candidate is simulated from the
scenario's ``x0`` with its own gains against the propagated reference ``(q_f(t), ω_f)``; all
candidates of all scenarios in one :func:`plants.attitude_loop.simulate_attitude` call, each
candidate of a scenario with the scenario's inertia, bias and noise stream (common random
numbers).  Every run lasts ``T_hi`` and is recorded, so ``E(T)`` and ``e(T)`` are read at the
candidate's own ``T`` (rounded to the ``dt`` grid).  The cost is the paper's ``χ = [E, e]``
scalarised with the weights ``w`` plus a duration term::

    J = w_E E/E_ref + w_e e/e_ref + w_T T/T_ref + penalty · max(0, e/e_max − 1)

``e`` is the geodesic error angle θ at ``T`` in degrees (not the paper's ``‖q − q_f‖ ≈ θ/2``);
the accuracy constraint ``e ≤ e_max`` is a penalty (the optimiser may cross it, the dataset
records ``feasible``); the gain and duration boxes are hard (the decision space is the box).

**Science** (SMC ``(k, Z, ε)`` or PD ``(k_p, k_d)``): two objectives ``(E, e)`` with ``e`` the
mean error over the final ``tail`` of the run, from the transient's final state (phase
coupling ``x0⁽ⁱ⁺¹⁾ ← x_f⁽ⁱ⁾``).

Examples
--------
>>> import numpy as np
>>> from plants.learning.config import load_config
>>> from plants.learning.sampling import sample_scenarios
>>> cfg = load_config(overrides={"transient": {"T_hi": 20.0}})
>>> pb = TransientProblem(cfg, sample_scenarios(cfg, range(2), seed=0), backend="numpy")
>>> out = pb.evaluate(np.full((2, 3, 3), 0.5))
>>> out["cost"].shape, bool(np.all(out["E"] > 0))
((2, 3), True)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as Q
from ..attitude_loop import simulate_attitude
from ..controllers.attitude import LyapunovAttitude, PDAttitude, SMCAttitude
from ..spacecraft import AttitudeDisturbance, AttitudeSensors
from .sampling import Scenarios

__all__ = ["ScienceProblem", "TransientProblem", "reference_at"]

FloatArray = NDArray[np.float64]


def reference_at(qf: FloatArray, wf: FloatArray, t: FloatArray) -> FloatArray:
    """``q_f ⊗ exp(½ ω_f t)`` for rows of ``qf`` (n, 4), ``wf`` (n, 3), times ``t`` (n,)."""
    return Q.qmul(qf, Q.from_rotvec(wf * np.asarray(t, dtype=float)[:, None]))


def along_run(run: Any, dt: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Cumulative energy, error angle [rad], attitude and rate at every step of a recorded run.

    Each has ``nsteps + 1`` columns (time ``n·dt`` for ``n = 0 .. nsteps``); the energy is
    the kernel's trapezoid rule ``½dt(|τ_kᵀω_k| + |τ_kᵀω_{k+1}|)`` summed up to step ``n``.
    """
    rec = run.rec  # (B, nsteps, 11): state before step r, torque held over it, angle
    B = rec.shape[0]
    w_all = np.concatenate([rec[:, :, 4:7], run.x_final[:, None, 4:7]], axis=1)
    tau = rec[:, :, 7:10]
    p = 0.5 * dt * (np.abs(np.sum(tau * w_all[:, :-1], axis=2))
                    + np.abs(np.sum(tau * w_all[:, 1:], axis=2)))
    Ecum = np.concatenate([np.zeros((B, 1)), np.cumsum(p, axis=1)], axis=1)
    ang = np.concatenate([rec[:, :, 10], np.radians(run.err_final_deg)[:, None]], axis=1)
    q_all = np.concatenate([rec[:, :, 0:4], run.x_final[:, None, 0:4]], axis=1)
    return Ecum, ang, q_all, w_all


class TransientProblem:
    """The transient tuning problem of a batch of scenarios (see the module docstring).

    Parameters
    ----------
    cfg : dict
        Validated configuration.
    scenarios : Scenarios
        The ``S`` scenarios.
    backend : str
        Kernel back end (``"auto"``, ``"numba"``, ``"numpy"``).
    profile_T : bool
        ``True`` (default): a candidate's ``T`` is not searched but chosen exactly — the run
        is recorded anyway, so the cost is evaluated at every ``T`` of the grid and the best
        one is taken (the decision's third coordinate is ignored).  ``False``: ``T`` is the
        decision's third coordinate, as in the paper's SA over ``(k1, k2, T)``.
    """

    dim = 3

    def __init__(self, cfg: dict[str, Any], scenarios: Scenarios, backend: str = "auto",
                 profile_T: bool = True):
        self.profile_T = bool(profile_T)
        self.cfg = cfg
        self.t = cfg["transient"]
        self.sc = scenarios
        self.backend = backend
        s = cfg["scenario"]
        self.dist = AttitudeDisturbance(0.0, s["torque_noise_max"])
        self.sens = AttitudeSensors(s["q_noise_max"], s["w_noise_max"])
        self.nsteps = round(self.t["T_hi"] / self.t["dt"])
        self.n_evals = 0
        self.trial_steps = 0

    def decode(self, U: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Unit-box decision ``U`` (..., 3) -> ``(k1, k2, T)``: log-scale gains, T on the grid."""
        t = self.t
        U = np.clip(U, 0.0, 1.0)
        r = math.log(t["k_hi"] / t["k_lo"])
        k1 = t["k_lo"] * np.exp(r * U[..., 0])
        k2 = t["k_lo"] * np.exp(r * U[..., 1])
        T = t["T_lo"] + U[..., 2] * (t["T_hi"] - t["T_lo"])
        n = np.clip(np.round(T / t["dt"]), math.ceil(t["T_lo"] / t["dt"] - 1e-9), self.nsteps)
        return k1, k2, n * t["dt"]

    def encode(self, k1: FloatArray, k2: FloatArray, T: FloatArray) -> FloatArray:
        """Inverse of :meth:`decode` (up to the T grid)."""
        t = self.t
        r = math.log(t["k_hi"] / t["k_lo"])
        return np.stack([np.log(np.asarray(k1) / t["k_lo"]) / r,
                         np.log(np.asarray(k2) / t["k_lo"]) / r,
                         (np.asarray(T) - t["T_lo"]) / (t["T_hi"] - t["T_lo"])], axis=-1)

    def evaluate(self, U: FloatArray, sel: NDArray[np.int64] | None = None) -> dict[str, FloatArray]:
        """Evaluate candidates ``U`` (S, P, 3) (unit box) of scenarios ``sel`` (default all).

        Returns a dict of (S, P) arrays: ``cost``, ``E`` [J], ``e`` [deg], ``k1``, ``k2``,
        ``T`` [s], ``feasible``; and ``q_T`` (S, P, 4), ``w_T`` (S, P, 3) the true state at
        ``T`` and ``qf_T`` (S, P, 4) the reference there.
        """
        sc = self.sc if sel is None else self.sc.take(sel)
        U = np.asarray(U, dtype=float)
        S, P = U.shape[:2]
        if S != len(sc) or U.shape[2] != 3:
            raise ValueError(f"U must have shape ({len(sc)}, P, 3); got {U.shape}")
        k1, k2, T = self.decode(U)
        rep = np.repeat(np.arange(S), P)
        t = self.t
        run = simulate_attitude(
            LyapunovAttitude(1.0, 1.0), sc.q0[rep], sc.w0[rep], duration=t["T_hi"],
            dt=t["dt"], q_f=sc.qf[rep], w_f=sc.wf[rep], J=sc.J[rep], disturbance=self.dist,
            sensors=self.sens, record_every=1, backend=self.backend,
            gains=np.stack([k1.ravel(), k2.ravel()], axis=1), bias=sc.bias[rep],
            streams=sc.streams[rep])
        self.n_evals += S * P
        self.trial_steps += S * P * self.nsteps
        Ecum, ang, q_all, w_all = along_run(run, t["dt"])
        B = Ecum.shape[0]
        ar = np.arange(B)
        w = sc.w[rep]
        n_lo = int(math.ceil(t["T_lo"] / t["dt"] - 1e-9))
        if self.profile_T:
            grid = np.arange(n_lo, self.nsteps + 1)
            eg = np.degrees(ang[:, grid])
            Jg = (w[:, :1] * Ecum[:, grid] / t["E_ref"] + w[:, 1:2] * eg / t["e_ref_deg"]
                  + w[:, 2:3] * (grid * t["dt"])[None, :] / t["T_ref"]
                  + t["penalty"] * np.maximum(0.0, eg / t["e_max_deg"] - 1.0))
            n = grid[np.argmin(Jg, axis=1)]
            T = (n * t["dt"]).reshape(S, P)
        else:
            n = np.round(T.ravel() / t["dt"]).astype(np.int64)
        E = Ecum[ar, n]
        e = np.degrees(ang[ar, n])
        qT = q_all[ar, n]
        wT = w_all[ar, n]
        qfT = reference_at(sc.qf[rep], sc.wf[rep], n * t["dt"])
        cost = (w[:, 0] * E / t["E_ref"] + w[:, 1] * e / t["e_ref_deg"]
                + w[:, 2] * T.ravel() / t["T_ref"]
                + t["penalty"] * np.maximum(0.0, e / t["e_max_deg"] - 1.0))
        shp = (S, P)
        return {"cost": cost.reshape(shp), "E": E.reshape(shp), "e": e.reshape(shp),
                "k1": k1.reshape(shp), "k2": k2.reshape(shp), "T": T.reshape(shp),
                "feasible": (e <= t["e_max_deg"]).reshape(shp),
                "q_T": qT.reshape(S, P, 4), "w_T": wT.reshape(S, P, 3),
                "qf_T": qfT.reshape(S, P, 4)}


class ScienceProblem:
    """Two-objective science tuning ``min (E, e)`` of one law for a batch of entry states.

    Parameters
    ----------
    cfg : dict
        Validated configuration (section ``science``).
    law : ``"smc"`` or ``"pd"``
        Decision ``(k, Z, ε)`` or ``(k_p, k_d)`` in the boxes ``smc_lo/hi``, ``pd_lo/hi``.
    q0, w0 : (S, 4), (S, 3)
        Entry state (the transient's final state).
    qf, wf : (S, 4), (S, 3)
        Reference at entry and its rate.
    J, bias, streams : per-scenario true inertia, bias, noise stream (as for the transient).
    backend : str
        Kernel back end.
    """

    def __init__(self, cfg: dict[str, Any], law: str, q0: FloatArray, w0: FloatArray,
                 qf: FloatArray, wf: FloatArray, J: FloatArray, bias: FloatArray,
                 streams: NDArray[np.uint64], backend: str = "auto"):
        if law not in ("smc", "pd"):
            raise ValueError(f"law must be 'smc' or 'pd'; got {law!r}")
        self.cfg = cfg
        self.c = cfg["science"]
        self.law = law
        self.lo = np.asarray(self.c[f"{law}_lo"], float)
        self.hi = np.asarray(self.c[f"{law}_hi"], float)
        self.dim = self.lo.size
        self.q0, self.w0, self.qf, self.wf = q0, w0, qf, wf
        self.J, self.bias, self.streams = J, bias, streams
        s = cfg["scenario"]
        self.dist = AttitudeDisturbance(0.0, self.c["torque_noise_max"])
        self.sens = AttitudeSensors(s["q_noise_max"], s["w_noise_max"])
        self.backend = backend
        self.n_evals = 0

    def evaluate(self, X: FloatArray, sel: NDArray[np.int64]) -> tuple[FloatArray, FloatArray]:
        """``(E [J], e [deg])`` of gains ``X`` (S', P, dim) for scenarios ``sel`` (S',)."""
        X = np.asarray(X, dtype=float)
        S, P = X.shape[:2]
        rep = np.repeat(np.asarray(sel), P)
        c = self.c
        ctrl: Any = (SMCAttitude(1.0, 1.0, 0.1) if self.law == "smc" else PDAttitude(1.0, 1.0))
        run = simulate_attitude(
            ctrl, self.q0[rep], self.w0[rep], duration=c["duration"], dt=c["dt"],
            q_f=self.qf[rep], w_f=self.wf[rep], J=self.J[rep], disturbance=self.dist,
            sensors=self.sens, tail=c["tail"], backend=self.backend,
            gains=np.clip(X.reshape(S * P, -1), self.lo, self.hi), bias=self.bias[rep],
            streams=self.streams[rep])
        self.n_evals += S * P
        return run.energy.reshape(S, P), run.err_tail_mean_deg.reshape(S, P)
