r"""Spacecraft attitude control laws: Lyapunov (transient), SMC (science), PD (baseline).

All laws act on the *measured* attitude ``q̃`` and rate ``ω̃`` and a target
``(q_f, ω_f, ω̇_f)``; the error quaternion is ``δq = q_f* ⊗ q̃`` (scalar first,
see :mod:`plants.quaternion`) and ``σ = sign(δq0)`` (``+1`` at ``δq0 = +0``)
selects the shortest rotation.  Torques are in the body frame [N·m].

Lyapunov, transient phase (paper eq. ``tau_in``, generalised to a rotating target)::

    τ = −k1 σ δq_v − k2 (1 − δq_vᵀδq_v) (ω − ω_f)

``ω_f = 0`` gives the paper's law.  For it, the paper's ``V`` is *not* a Lyapunov
function; ``V₂ = ½ ωᵀJω + 2 k1 (1 − |δq0|)`` is, with ``V̇₂ = −k2 δq0² |ω|²`` (use
``1 − |δq_v|² = δq0²``) for the torque-free, disturbance-free plant.

Sliding-mode, science phase (paper eqs. ``sliding vectorACS`` and ``slidingModeU``)::

    s = (ω − ω_f) + k σ δq_v
    τ = J { k/2 [ |δq0| (ω_f − ω) − σ δq_v × (ω_f + ω) ] + ω̇_f − Z sat(s, ε) } + ω × J ω

With ``q̇ = ½ q ⊗ ω`` and ``δq = q_f* ⊗ q`` one finds
``d(δq_v)/dt = ½ δq0 (ω − ω_f) + ½ δq_v × (ω + ω_f)``, so the law above gives
exactly ``ṡ = −Z sat(s, ε)`` for the nominal model (the paper's equation, no sign
change needed in our convention).  ``J`` is the controller's *nominal* inertia.

PD baseline::

    τ = −k_p σ δq_v − k_d (ω − ω_f)

``sat(s, ε) = s / max(|s|, ε)`` componentwise: linear inside the boundary layer
``|s| ≤ ε``, ``sign(s)`` outside; ``ε = 0`` gives the discontinuous ``sign``.

Examples
--------
>>> import numpy as np
>>> from plants import quaternion as Q
>>> q = Q.from_axis_angle([1.0, 0.0, 0.0], np.radians(10.0))
>>> pd = PDAttitude(kp=0.1208, kd=0.3786)
>>> np.round(pd.torque(q, np.zeros(3), Q.identity()), 5) + 0.0   # restoring about -x
array([-0.01053,  0.     ,  0.     ])
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as Q
from .._jit import kernel
from .._validate import as_batch, check_unit_quaternion, positive, positive_vector
from ..spacecraft import J_NOMINAL, check_inertia

__all__ = [
    "LAW_LYAPUNOV",
    "LAW_PD",
    "LAW_SMC",
    "N_GAINS",
    "LyapunovAttitude",
    "PDAttitude",
    "SMCAttitude",
    "att_error_c",
    "lyapunov_attitude_c",
    "pd_attitude_c",
    "sat",
    "sat_c",
    "smc_attitude_c",
]

FloatArray = NDArray[np.float64]

#: Integer law identifiers used by the compiled closed-loop kernel.
LAW_PD, LAW_SMC, LAW_LYAPUNOV = 0, 1, 2
#: Length of the gain row handed to the kernel.
N_GAINS = 7


@kernel
def sat_c(s: Any, eps: Any) -> Any:
    """Boundary-layer saturation ``s / max(|s|, ε)`` (``ε = 0`` -> ``sign``, 0 at 0)."""
    return s / np.maximum(np.maximum(np.abs(s), eps), 1e-300)


def sat(s: ArrayLike, eps: ArrayLike) -> FloatArray:
    """Componentwise ``sat(s, ε)``: ``s/ε`` for ``|s| ≤ ε``, else ``sign(s)``.

    Examples
    --------
    >>> sat([-2.0, 0.05, 0.3], 0.1).tolist()
    [-1.0, 0.5, 1.0]
    >>> sat([-2.0, 0.0, 0.3], 0.0).tolist()    # eps = 0: sign
    [-1.0, 0.0, 1.0]
    """
    return np.asarray(sat_c(np.asarray(s, dtype=np.float64), np.asarray(eps, dtype=np.float64)))


@kernel
def att_error_c(q0: Any, q1: Any, q2: Any, q3: Any, f0: Any, f1: Any, f2: Any, f3: Any) -> Any:
    """Error quaternion ``δq = q_f* ⊗ q`` on components."""
    return qmul_c(f0, -f1, -f2, -f3, q0, q1, q2, q3)


@kernel
def pd_attitude_c(
    d0: Any, d1: Any, d2: Any, d3: Any, w1: Any, w2: Any, w3: Any,
    wf1: Any, wf2: Any, wf3: Any, kp: Any, kd: Any,
) -> Any:
    """PD torque ``−k_p σ δq_v − k_d (ω − ω_f)`` on components."""
    sg = np.copysign(1.0, d0)
    return (
        -kp * sg * d1 - kd * (w1 - wf1),
        -kp * sg * d2 - kd * (w2 - wf2),
        -kp * sg * d3 - kd * (w3 - wf3),
    )


@kernel
def lyapunov_attitude_c(
    d0: Any, d1: Any, d2: Any, d3: Any, w1: Any, w2: Any, w3: Any,
    wf1: Any, wf2: Any, wf3: Any, k1: Any, k2: Any,
) -> Any:
    """Lyapunov torque ``−k1 σ δq_v − k2 (1 − |δq_v|²)(ω − ω_f)`` on components.

    With ``ω_f = 0`` this is exactly the paper's law (eq. ``tau_in``).
    """
    sg = np.copysign(1.0, d0)
    damp = k2 * (1.0 - (d1 * d1 + d2 * d2 + d3 * d3))
    return (-k1 * sg * d1 - damp * (w1 - wf1), -k1 * sg * d2 - damp * (w2 - wf2),
            -k1 * sg * d3 - damp * (w3 - wf3))


@kernel
def smc_attitude_c(
    d0: Any, d1: Any, d2: Any, d3: Any, w1: Any, w2: Any, w3: Any,
    wf1: Any, wf2: Any, wf3: Any, af1: Any, af2: Any, af3: Any,
    k: Any, z1: Any, z2: Any, z3: Any, e1: Any, e2: Any, e3: Any,
    jxx: Any, jyy: Any, jzz: Any, jxy: Any, jxz: Any, jyz: Any,
) -> Any:
    """Paper's SMC torque (eq. ``slidingModeU``) on components.

    ``af`` is ``ω̇_f``; ``z``/``e`` are the per-axis ``Z`` and ``ε``; ``j..`` the
    six entries of the controller's (nominal) inertia.
    """
    sg = np.copysign(1.0, d0)
    ad0 = np.abs(d0)
    s1 = (w1 - wf1) + k * sg * d1
    s2 = (w2 - wf2) + k * sg * d2
    s3 = (w3 - wf3) + k * sg * d3
    p1 = wf1 + w1
    p2 = wf2 + w2
    p3 = wf3 + w3
    c1 = d2 * p3 - d3 * p2
    c2 = d3 * p1 - d1 * p3
    c3 = d1 * p2 - d2 * p1
    a1 = 0.5 * k * (ad0 * (wf1 - w1) - sg * c1) + af1 - z1 * sat_c(s1, e1)
    a2 = 0.5 * k * (ad0 * (wf2 - w2) - sg * c2) + af2 - z2 * sat_c(s2, e2)
    a3 = 0.5 * k * (ad0 * (wf3 - w3) - sg * c3) + af3 - z3 * sat_c(s3, e3)
    h1 = jxx * w1 + jxy * w2 + jxz * w3
    h2 = jxy * w1 + jyy * w2 + jyz * w3
    h3 = jxz * w1 + jyz * w2 + jzz * w3
    return (
        jxx * a1 + jxy * a2 + jxz * a3 + (w2 * h3 - w3 * h2),
        jxy * a1 + jyy * a2 + jyz * a3 + (w3 * h1 - w1 * h3),
        jxz * a1 + jyz * a2 + jzz * a3 + (w1 * h2 - w2 * h1),
    )


# the kernels above call qmul_c by name; bind it for the pure-Python path
from ..quaternion import qmul_c  # noqa: E402


def _prepare(
    q: ArrayLike, w: ArrayLike, q_f: ArrayLike, w_f: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, bool]:
    qb, single = as_batch(q, 4, "q")
    check_unit_quaternion(qb, "measured q", tol=1e-6)
    wb, _ = as_batch(w, 3, "omega")
    qf, _ = as_batch(q_f, 4, "q_f")
    check_unit_quaternion(qf, "q_f", tol=1e-6)
    wf, _ = as_batch(w_f, 3, "omega_f")
    B = max(qb.shape[0], wb.shape[0], qf.shape[0], wf.shape[0])
    return (
        np.broadcast_to(qb, (B, 4)),
        np.broadcast_to(wb, (B, 3)),
        np.broadcast_to(qf, (B, 4)),
        np.broadcast_to(wf, (B, 3)),
        single and B == 1,
    )


def _finish(t: tuple[Any, Any, Any], single: bool) -> FloatArray:
    out = np.stack(t, axis=1)
    return out[0] if single else out


@dataclass(frozen=True)
class PDAttitude:
    """PD attitude baseline ``τ = −k_p σ δq_v − k_d (ω − ω_f)``.

    Parameters
    ----------
    kp : float
        Proportional gain [N·m] (per unit quaternion vector part).
    kd : float
        Derivative gain [N·m·s/rad].
    """

    kp: float
    kd: float
    law_id: int = field(default=LAW_PD, init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", positive(self.kp, "kp"))
        object.__setattr__(self, "kd", positive(self.kd, "kd"))

    def gains_row(self) -> FloatArray:
        """Gains as the kernel's row ``[kp, kd, 0, 0, 0, 0, 0]``."""
        g = np.zeros(N_GAINS)
        g[:2] = (self.kp, self.kd)
        return g

    def torque(
        self, q: ArrayLike, w: ArrayLike, q_f: ArrayLike,
        w_f: ArrayLike = (0.0, 0.0, 0.0), wdot_f: ArrayLike = (0.0, 0.0, 0.0),
    ) -> FloatArray:
        """Torque [N·m] for measured ``q`` (…,4), ``w`` (…,3) [rad/s], target ``q_f``, ``w_f``."""
        qb, wb, qf, wf, single = _prepare(q, w, q_f, w_f)
        d = att_error_c(*qb.T, *qf.T)
        return _finish(pd_attitude_c(*d, *wb.T, *wf.T, self.kp, self.kd), single)


@dataclass(frozen=True)
class LyapunovAttitude:
    """Transient-phase Lyapunov law ``τ = −k1 σ δq_v − k2 (1 − δq_vᵀδq_v)(ω − ω_f)``.

    The paper's eq. ``tau_in`` has no target rate; it is the case ``ω_f = 0`` (the
    default), whose equilibrium is ``q = ±q_f``, ``ω = 0`` and for which
    ``V₂ = ½ ωᵀJω + 2 k1 (1 − |δq0|)`` decreases (``V̇₂ = −k2 δq0² |ω|²``).  A non-zero
    ``ω_f`` damps the rate *relative* to the target rate, so the loop follows a slowly
    rotating reference (``ω̇_f = 0``) with a small lag; there is no feed-forward.
    """

    k1: float
    k2: float
    law_id: int = field(default=LAW_LYAPUNOV, init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "k1", positive(self.k1, "k1"))
        object.__setattr__(self, "k2", positive(self.k2, "k2"))

    def gains_row(self) -> FloatArray:
        """Gains as the kernel's row ``[k1, k2, 0, 0, 0, 0, 0]``."""
        g = np.zeros(N_GAINS)
        g[:2] = (self.k1, self.k2)
        return g

    def torque(
        self, q: ArrayLike, w: ArrayLike, q_f: ArrayLike,
        w_f: ArrayLike = (0.0, 0.0, 0.0), wdot_f: ArrayLike = (0.0, 0.0, 0.0),
    ) -> FloatArray:
        """Torque [N·m]; ``wdot_f`` is accepted for a uniform interface and ignored."""
        qb, wb, qf, wf, single = _prepare(q, w, q_f, w_f)
        d = att_error_c(*qb.T, *qf.T)
        return _finish(lyapunov_attitude_c(*d, *wb.T, *wf.T, self.k1, self.k2), single)


@dataclass(frozen=True)
class SMCAttitude:
    """Science-phase sliding-mode law of the paper with boundary layer ``sat(s, ε)``.

    Parameters
    ----------
    k : float
        Surface gain ``k_SMC`` [rad/s per unit δq_v].
    Z : float or (3,)
        Switching gain (diagonal ``Z``) [rad/s²].
    eps : float or (3,)
        Boundary-layer thickness ``ε`` [rad/s]; ``0`` means the discontinuous ``sign``.
    J : (3, 3)
        Controller's nominal inertia [kg·m²] (default ``J̄``).

    Notes
    -----
    The paper's predicted gain vector ``[2.9947, 0.0193, 0.2601]`` is read as
    ``(k, Z, ε)`` — the order in which the three parameters appear in the torque
    law; see ``docs/plants.md``.
    """

    k: float
    Z: Any = 1.0
    eps: Any = 0.0
    J: Any = field(default_factory=lambda: J_NOMINAL.copy())
    law_id: int = field(default=LAW_SMC, init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", positive(self.k, "k"))
        object.__setattr__(self, "Z", positive_vector(self.Z, "Z"))
        object.__setattr__(self, "eps", positive_vector(self.eps, "eps", allow_zero=True))
        object.__setattr__(self, "J", check_inertia(self.J, "controller J").copy())

    def j6(self) -> FloatArray:
        """The six independent entries ``[Jxx, Jyy, Jzz, Jxy, Jxz, Jyz]``."""
        J = self.J
        return np.array([J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]])

    def gains_row(self) -> FloatArray:
        """Gains as the kernel's row ``[k, Z1, Z2, Z3, ε1, ε2, ε3]``."""
        return np.concatenate([[self.k], self.Z, self.eps])

    def surface(self, q: ArrayLike, w: ArrayLike, q_f: ArrayLike,
                w_f: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Sliding variable ``s = (ω − ω_f) + k σ δq_v`` [rad/s]."""
        qb, wb, qf, wf, single = _prepare(q, w, q_f, w_f)
        dq = Q.error(qb, qf)
        sg = np.copysign(1.0, dq[:, :1])
        s = (wb - wf) + self.k * sg * dq[:, 1:]
        return s[0] if single else s

    def torque(
        self, q: ArrayLike, w: ArrayLike, q_f: ArrayLike,
        w_f: ArrayLike = (0.0, 0.0, 0.0), wdot_f: ArrayLike = (0.0, 0.0, 0.0),
    ) -> FloatArray:
        """Torque [N·m] of eq. ``slidingModeU`` (``wdot_f`` = ``ω̇_f`` [rad/s²])."""
        qb, wb, qf, wf, single = _prepare(q, w, q_f, w_f)
        af, _ = as_batch(wdot_f, 3, "omega_dot_f")
        af = np.broadcast_to(af, wb.shape)
        d = att_error_c(*qb.T, *qf.T)
        return _finish(
            smc_attitude_c(*d, *wb.T, *wf.T, *af.T, self.k, *self.Z, *self.eps, *self.j6()),
            single,
        )
