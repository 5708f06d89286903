"""The attitude plant segment driver: the physics' own step kernel, run for one vehicle.

:func:`run_segment` advances one spacecraft attitude loop by up to ``nsteps`` control steps
with :func:`plants.attitude_loop.attitude_loop_step` (sensors, control law, disturbance, RK4 --
the one step definition of the physics) and :func:`plants.attitude_loop.attitude_loop_metrics`
(energy ``∫|τᵀω|dt``, chattering), and watches, at every step:

* an *event rule* ``error > threshold`` held for more than ``hold_steps`` consecutive steps
  (the plant condition that raises a supervisor input event, e.g. ``accuracy_lost``);
* health: a non-finite state (status 2) or a body rate above ``w_max`` (status 3, diverged).

It stops at the first step where the rule fires or the plant fails, so the caller can hand
the event to the supervisor at that exact instant.  The driver is compiled by numba when it is
available (one trial, scalar arithmetic, strict IEEE) and otherwise runs the same source on
Python floats; the random stream state is carried across calls, so splitting a phase into
segments does not change the noise sequence.

Examples
--------
>>> import numpy as np
>>> st = SegmentState.initial([1.0, 0, 0, 0], [0.0, 0, 0], seed=3)
>>> p = SegmentParams(law=0, gains=np.array([0.5, 1.0, 0, 0, 0, 0, 0]))
>>> res = run_segment(st, p, nsteps=20, backend="python")
>>> res.status, res.steps
(0, 20)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import HAVE_NUMBA, compiled, numba_or_none
from .._rng import seed_streams
from ..attitude_loop import attitude_loop_metrics, attitude_loop_step
from ..spacecraft import J_NOMINAL, inertia_components

__all__ = [
    "REC_FIELDS",
    "STATUS",
    "SegmentParams",
    "SegmentResult",
    "SegmentState",
    "run_segment",
]

FloatArray = NDArray[np.float64]

#: Columns of a recorded sample: step index (within the segment), q (4), ω (3), τ (3),
#: true error angle [rad].
REC_FIELDS = ("k", "q0", "q1", "q2", "q3", "w1", "w2", "w3", "tau1", "tau2", "tau3", "err_rad")
#: Segment status codes.
STATUS = {0: "completed", 1: "event", 2: "non-finite", 3: "diverged"}


@dataclass
class SegmentState:
    """Mutable plant state carried from segment to segment.

    ``x`` = ``[q0..q3, ω1..ω3]`` (true state, body -> ECI, rad/s); ``rs`` the xorshift stream
    state (1 element, uint64); ``acc`` = ``[energy J, chattering, settle, norm drift]``;
    ``tp`` the previous torque; ``count`` the consecutive steps the event rule has been true.
    """

    x: FloatArray
    rs: NDArray[np.uint64]
    acc: FloatArray = field(default_factory=lambda: np.zeros(4))
    tp: FloatArray = field(default_factory=lambda: np.zeros(3))
    count: NDArray[np.int64] = field(default_factory=lambda: np.zeros(1, dtype=np.int64))

    @classmethod
    def initial(cls, q0: ArrayLike, w0: ArrayLike, seed: int) -> SegmentState:
        """A fresh state from ``q0``, ``w0`` with the noise stream of ``seed``."""
        x = np.concatenate([np.asarray(q0, float), np.asarray(w0, float)])
        return cls(x=x, rs=seed_streams(seed, 1).copy())


@dataclass
class SegmentParams:
    """What is constant over one segment (one phase, or the part of it between faults).

    ``law``: 0 PD, 1 SMC, 2 Lyapunov (:mod:`plants.controllers.attitude` ids); ``gains``: the
    kernel's 7-entry gain row; ``jn``: the controller's nominal inertia (6 entries); ``J``:
    the true inertia (3×3); ``bias``: the disturbance torque held over the segment [N·m]
    (bias plus any fault torque); ``dn``: white torque noise bounds; ``qn``, ``wn``: star
    tracker [rad] and gyro [rad/s] noise bounds; ``qf``, ``wf``: target.  The event rule
    fires when the true pointing error exceeds ``thr_rad`` for more than ``hold_steps``
    consecutive steps (``thr_rad < 0``: no rule); ``k_env`` of the result is the first step
    whose error exceeds the envelope bound ``env_rad`` (``-1``: none or no bound); a body
    rate above ``w_max`` [rad/s] is a divergence.
    """

    law: int
    gains: FloatArray
    jn: FloatArray = field(default_factory=lambda: np.array([1.2, 1.3, 0.9, 0.0, 0.0, 0.0]))
    J: FloatArray = field(default_factory=lambda: J_NOMINAL.copy())
    bias: FloatArray = field(default_factory=lambda: np.zeros(3))
    dn: FloatArray = field(default_factory=lambda: np.zeros(3))
    qn: float = 0.0
    wn: float = 0.0
    qf: FloatArray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    wf: FloatArray = field(default_factory=lambda: np.zeros(3))
    dt: float = 0.1
    rk4: bool = True
    thr_rad: float = -1.0
    hold_steps: int = 0
    w_max: float = 5.0
    env_rad: float = -1.0
    jc: FloatArray | None = None  # inertia_components(J), if already computed


@dataclass
class SegmentResult:
    """``status`` (see :data:`STATUS`), ``steps`` taken, max true error [rad] over the
    segment and the step at which it occurred, recorded samples (``rec``, columns
    :data:`REC_FIELDS`), first step above the envelope bound (``k_env``, -1: none)."""

    status: int
    steps: int
    max_err_rad: float
    k_max: int
    rec: FloatArray
    k_env: int = -1


def _segment_py(x: Any, rs: Any, law: int, gains: Any, jn: Any, jc: Any, bias: Any, dn: Any,
                qn: float, wn: float, qf: Any, wf: Any, dt: float, rk4: bool, nsteps: int,
                acc: Any, tp: Any, count: Any, s2thr: float, hold_steps: int, w_max: float,
                s2env: float,
                rec_every: int, rec: Any, out: Any, fout: Any) -> int:
    """The segment loop (plain Python source; numba compiles the same text)."""
    q = (x[0], x[1], x[2], x[3])
    w = (x[4], x[5], x[6])
    r = rs[0]
    g = (gains[0], gains[1], gains[2], gains[3], gains[4], gains[5], gains[6])
    n6 = (jn[0], jn[1], jn[2], jn[3], jn[4], jn[5])
    j12 = (jc[0], jc[1], jc[2], jc[3], jc[4], jc[5], jc[6], jc[7], jc[8], jc[9], jc[10],
           jc[11])
    b = (bias[0], bias[1], bias[2])
    d3 = (dn[0], dn[1], dn[2])
    f = (qf[0], qf[1], qf[2], qf[3])
    v = (wf[0], wf[1], wf[2])
    a = (acc[0], acc[1], acc[2], acc[3])
    t_prev = (tp[0], tp[1], tp[2])
    cnt = count[0]
    best = -1.0
    kbest = 0
    kenv = -1
    status = 0
    nrec = 0
    k = 0
    while k < nsteps:
        wo = w
        q, w, r, t = attitude_loop_step(q, w, r, law, g, n6, j12, b, d3, qn, wn, f, v, dt, rk4)
        a, v2, a0 = attitude_loop_metrics(q, w, wo, t, t_prev, a, 1, dt, 0.0, f)
        t_prev = t
        k += 1
        # sin^2(err/2) of the true error, |δq| = |q| (no renormalisation)
        ratio = v2 / (v2 + a0 * a0)
        if math.isnan(ratio) or math.isnan(w[0]) or math.isnan(w[1]) or math.isnan(w[2]):
            status = 2
            break
        if ratio > best:
            best = ratio
            kbest = k
        if kenv < 0 and s2env >= 0.0 and ratio > s2env:
            kenv = k
        if s2thr >= 0.0 and ratio > s2thr:
            cnt += 1
        else:
            cnt = 0
        if rec_every > 0 and (k % rec_every == 0) and nrec < rec.shape[0]:
            rec[nrec, 0] = k
            rec[nrec, 1] = q[0]
            rec[nrec, 2] = q[1]
            rec[nrec, 3] = q[2]
            rec[nrec, 4] = q[3]
            rec[nrec, 5] = w[0]
            rec[nrec, 6] = w[1]
            rec[nrec, 7] = w[2]
            rec[nrec, 8] = t[0]
            rec[nrec, 9] = t[1]
            rec[nrec, 10] = t[2]
            rec[nrec, 11] = 2.0 * math.atan2(math.sqrt(v2), a0)
            nrec += 1
        if w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > w_max * w_max:
            status = 3
            break
        if s2thr >= 0.0 and cnt > hold_steps:
            status = 1
            break
    x[0], x[1], x[2], x[3] = q
    x[4], x[5], x[6] = w
    rs[0] = r
    acc[0], acc[1], acc[2], acc[3] = a
    tp[0], tp[1], tp[2] = t_prev
    count[0] = cnt
    out[0] = k
    out[1] = status
    out[2] = kbest
    out[3] = nrec
    fout[0] = best
    out[4] = kenv
    return status


_DRIVER: dict[str, Any] = {}


def _driver(backend: str) -> Any:
    if backend == "python":
        return _segment_py
    drv = _DRIVER.get("numba")
    if drv is None:
        nb = numba_or_none()
        opts: dict[str, Any] = {"error_model": "numpy", "fastmath": False}
        glb = dict(_segment_py.__globals__)
        glb["attitude_loop_step"] = compiled(attitude_loop_step, forceinline=True, **opts)
        glb["attitude_loop_metrics"] = compiled(attitude_loop_metrics, forceinline=True, **opts)
        import types

        clone = types.FunctionType(_segment_py.__code__, glb, "_segment_nb")
        drv = nb.njit(**opts)(clone)
        _DRIVER["numba"] = drv
    return drv


def resolve_backend(backend: str) -> str:
    """``"auto"`` -> ``"numba"`` when available else ``"python"``; validates the name."""
    if backend not in ("auto", "numba", "python"):
        raise ValueError(f"plant backend must be 'auto', 'numba' or 'python'; got {backend!r}")
    if backend == "auto":
        return "numba" if HAVE_NUMBA else "python"
    if backend == "numba" and not HAVE_NUMBA:
        raise ValueError("plant backend 'numba' requested but numba is not available")
    return backend


def run_segment(state: SegmentState, p: SegmentParams, nsteps: int, *, rec_every: int = 0,
                backend: str = "auto") -> SegmentResult:
    """Advance ``state`` in place by up to ``nsteps`` steps of ``p.dt``; see the module doc.

    Parameters
    ----------
    state : SegmentState
        Updated in place (state, stream, accumulators, rule counter).
    p : SegmentParams
    nsteps : int
        Steps to take unless the event rule fires or the plant fails first.
    rec_every : int
        Record every n-th step (0: none).
    backend : ``"auto"``, ``"numba"`` or ``"python"``.

    Returns
    -------
    SegmentResult
    """
    be = resolve_backend(backend)
    nrec = nsteps // rec_every if rec_every > 0 else 0
    rec = np.zeros((max(nrec, 1), len(REC_FIELDS)))
    out = np.zeros(5, dtype=np.int64)
    fout = np.zeros(1)
    s2thr = math.sin(0.5 * p.thr_rad) ** 2 if p.thr_rad >= 0 else -1.0
    s2env = math.sin(0.5 * p.env_rad) ** 2 if p.env_rad >= 0 else -1.0
    jc = inertia_components(p.J) if p.jc is None else p.jc
    args = (state.x, state.rs, int(p.law), np.asarray(p.gains, float), np.asarray(p.jn, float),
            jc, np.asarray(p.bias, float), np.asarray(p.dn, float), float(p.qn), float(p.wn),
            np.asarray(p.qf, float), np.asarray(p.wf, float), float(p.dt), bool(p.rk4),
            int(nsteps), state.acc, state.tp, state.count, float(s2thr), int(p.hold_steps),
            float(p.w_max), float(s2env), int(rec_every), rec, out, fout)
    if be == "python":
        with np.errstate(all="ignore"):
            _driver(be)(*args)
    else:
        _driver(be)(*args)
    steps, status, kbest, nr, kenv = (int(v) for v in out)
    best = float(fout[0])
    max_err = 2.0 * math.asin(math.sqrt(min(best, 1.0))) if best >= 0.0 else float("nan")
    if math.isnan(best):
        max_err = float("nan")
    return SegmentResult(status=status, steps=steps, max_err_rad=max_err, k_max=kbest,
                         rec=rec[:nr].copy(), k_env=kenv)
