r"""The paper's domain adapter ``D = (f_dom, G_dom, C_dom)`` as a Protocol, and three instances.

``f_dom(t, x, u)`` is the batch dynamics ``ẋ`` (states ``(B, n)``), ``G_dom(k, x)`` the
control map from a gain vector and a (measured) state, and ``C_dom(...)`` the
constraint check returning the list of violated constraints (empty when feasible).
The supervisor / optimisation stack talks to vehicles only through this protocol.

Examples
--------
>>> import numpy as np
>>> from plants.adapter import SpacecraftAttitudeAdapter, DomainAdapter
>>> ad = SpacecraftAttitudeAdapter()
>>> isinstance(ad, DomainAdapter)
True
>>> x = np.array([[1.0, 0, 0, 0, 0, 0, 0]])
>>> ad.G_dom(np.array([0.1, 0.2]), x).shape
(1, 3)
>>> ad.C_dom(x[0], x[0], np.array([0.1, 5.0]), T=30.0)
['gain k[1] = 5 outside (0.01, 3)']

The spacecraft adapter is also a :class:`TunableAdapter`: a batch rollout with per-trial
gains and per-trial targets ``x_f = [q_f, ω_f]``, the cost vector ``χ = [E, e]``, its
scalarisation with a weight vector ``w`` and the accuracy constraint:

>>> isinstance(ad, TunableAdapter)
True
>>> x0 = np.array([[0.9950042, 0.0998334, 0, 0, 0, 0, 0]] * 2)       # 11.5 deg about x
>>> xf = np.array([[1.0, 0, 0, 0, 0, 0, 0]] * 2)
>>> chi = ad.chi(x0, xf, np.array([[0.2, 0.5], [0.01, 0.02]]), T=60.0, backend="numpy")
>>> chi.shape, bool(chi[0, 1] < chi[1, 1])                  # stiffer gains: smaller error
((2, 2), True)
>>> ad.accuracy(chi[:, 1])
['trial 1: e = 5.93 deg > e_max = 0.1 deg']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from .auv import AUVParams, auv_rhs
from .constants import MU_EARTH
from .controllers.attitude import LyapunovAttitude, PDAttitude, SMCAttitude
from .controllers.auv import AUVSMC, AUVGains
from .controllers.relpos import PDRelPos, SMCRelPos
from .orbit import relpos_rhs
from .spacecraft import J_NOMINAL, attitude_rhs

__all__ = [
    "AUVAdapter",
    "DomainAdapter",
    "RelativePositionAdapter",
    "SpacecraftAttitudeAdapter",
    "TunableAdapter",
]

FloatArray = NDArray[np.float64]


@runtime_checkable
class DomainAdapter(Protocol):
    """Protocol of a domain adapter (paper §``ai_framework``)."""

    state_dim: int
    input_dim: int

    def f_dom(self, t: float, x: FloatArray, u: FloatArray) -> FloatArray:
        """Dynamics ``ẋ = f_dom(x, u)`` for a batch ``x`` (B, state_dim), ``u`` (B, input_dim)."""
        ...

    def G_dom(self, k: FloatArray, x: FloatArray) -> FloatArray:
        """Control ``u = G_dom(k, x)`` for gains ``k`` and measured states ``x``."""
        ...

    def C_dom(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float) -> list[str]:
        """Violated constraints of ``(x0, x_f, k, T)`` (empty list: admissible)."""
        ...


@runtime_checkable
class TunableAdapter(DomainAdapter, Protocol):
    """A domain adapter the tuning problem can optimise over (paper §``ai_framework``).

    ``chi(x0, x_f, k, T)`` rolls out ``B`` trials (rows of ``x0``, ``x_f``, ``k``) in one batch
    and returns ``χ = [E, e]`` (B, 2); ``scalarise(chi, w)`` is the weighted cost;
    ``accuracy(e)`` lists the trials that violate the accuracy constraint.
    """

    def chi(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float,
            **options: Any) -> FloatArray:
        """Cost vector ``[E, e]`` per trial."""
        ...

    def scalarise(self, chi: FloatArray, w: FloatArray) -> FloatArray:
        """Weighted cost ``Σ_j w_j χ_j / χ_ref,j`` per trial."""
        ...

    def accuracy(self, e: FloatArray) -> list[str]:
        """Violations of the accuracy constraint ``e ≤ e_max``."""
        ...


def _unit_q(name: str, q: FloatArray, tol: float = 1e-6) -> list[str]:
    n = float(np.linalg.norm(q))
    return [] if abs(n - 1.0) <= tol else [f"{name} not unit (|q| = {n:.6g})"]


def _gain_box(k: FloatArray, lo: float, hi: float) -> list[str]:
    out = []
    for i, ki in enumerate(np.atleast_1d(k)):
        if not (np.isfinite(ki) and lo < ki < hi):
            out.append(f"gain k[{i}] = {ki:g} outside ({lo:g}, {hi:g})")
    return out


@dataclass
class SpacecraftAttitudeAdapter:
    """Spacecraft attitude: ``x = [q, ω]`` (7), ``u = τ`` (3) [N·m].

    ``law`` selects ``G_dom``: ``"lyapunov"`` (k = [k1, k2]), ``"pd"`` (k = [kp, kd]) or
    ``"smc"`` (k = [k_SMC, Z, ε]).  ``C_dom`` enforces Table ``tab:params``: unit
    quaternions, gains in ``gain_range``, phase duration ``T`` in ``T_range`` [s].
    ``q_f`` is the default target; :meth:`G_dom` and :meth:`chi` take a per-sample target
    ``x_f = [q_f, ω_f]`` (the reference then rotates at ``ω_f``).  ``e_max_deg`` is the
    accuracy constraint on ``e`` (the geodesic error angle θ, degrees) and ``chi_ref`` the
    scales of ``E`` [J] and ``e`` [deg] in :meth:`scalarise`.
    """

    J: FloatArray = field(default_factory=lambda: J_NOMINAL.copy())
    law: str = "lyapunov"
    q_f: FloatArray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    gain_range: tuple[float, float] = (0.01, 3.0)
    T_range: tuple[float, float] = (7.2, 72.0)
    e_max_deg: float = 0.1
    chi_ref: tuple[float, float] = (0.1, 0.1)
    dt: float = 0.1
    state_dim: int = 7
    input_dim: int = 3

    def f_dom(self, t: float, x: FloatArray, u: FloatArray) -> FloatArray:
        """Rigid-body quaternion dynamics (:func:`plants.spacecraft.attitude_rhs`)."""
        return attitude_rhs(x, u, self.J)

    def _controller(self) -> Any:
        if self.law == "lyapunov":
            return LyapunovAttitude(1.0, 1.0)
        if self.law == "pd":
            return PDAttitude(1.0, 1.0)
        if self.law == "smc":
            return SMCAttitude(1.0, 1.0, 0.1, J=self.J)
        raise ValueError(f"unknown law {self.law!r}")

    def chi(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float,
            **options: Any) -> FloatArray:
        """``χ = [E (J), e (deg)]`` (B, 2) of ``B`` closed loops in one kernel call.

        Rows of ``x0`` (B, 7), ``xf`` (B, 7) (``[q_f, ω_f]``) and ``k`` (B, n) are the trials;
        ``T`` the phase duration [s].  ``e`` is the final geodesic error angle to the
        propagated reference.  ``options`` go to :func:`plants.attitude_loop.simulate_attitude`
        (``J``, ``disturbance``, ``sensors``, ``bias``, ``streams``, ``backend``, ...).
        """
        from .attitude_loop import simulate_attitude

        x0a, xfa = np.atleast_2d(x0), np.atleast_2d(xf)
        run = simulate_attitude(self._controller(), x0a[:, :4], x0a[:, 4:7], duration=T,
                                dt=options.pop("dt", self.dt), q_f=xfa[:, :4],
                                w_f=xfa[:, 4:7], gains=np.atleast_2d(k), **options)
        return np.stack([run.energy, run.err_final_deg], axis=1)

    def scalarise(self, chi: FloatArray, w: FloatArray) -> FloatArray:
        """``w_E E/E_ref + w_e e/e_ref`` per trial (``w`` (2,) or (B, 2+); extra weights of
        terms the adapter does not know, such as the duration's, are ignored)."""
        c = np.atleast_2d(chi)
        ww = np.atleast_2d(w)
        return ww[:, 0] * c[:, 0] / self.chi_ref[0] + ww[:, 1] * c[:, 1] / self.chi_ref[1]

    def accuracy(self, e: FloatArray) -> list[str]:
        """One message per trial with ``e > e_max_deg``."""
        return [f"trial {i}: e = {v:.3g} deg > e_max = {self.e_max_deg:g} deg"
                for i, v in enumerate(np.atleast_1d(e)) if not v <= self.e_max_deg]

    def G_dom(self, k: FloatArray, x: FloatArray, xf: FloatArray | None = None) -> FloatArray:
        """Torque of the selected law for gains ``k`` and measured ``x``; target ``xf``
        (``[q_f]`` or ``[q_f, ω_f]``, default the adapter's ``q_f`` at rest)."""
        ctrl: Any
        if self.law == "lyapunov":
            ctrl = LyapunovAttitude(k[0], k[1])
        elif self.law == "pd":
            ctrl = PDAttitude(k[0], k[1])
        elif self.law == "smc":
            ctrl = SMCAttitude(k[0], k[1], k[2], J=self.J)
        else:
            raise ValueError(f"unknown law {self.law!r}")
        x = np.atleast_2d(x)
        if xf is None:
            return np.atleast_2d(ctrl.torque(x[:, :4], x[:, 4:7], self.q_f))
        t = np.atleast_2d(xf)
        wf = t[:, 4:7] if t.shape[1] >= 7 else np.zeros((t.shape[0], 3))
        return np.atleast_2d(ctrl.torque(x[:, :4], x[:, 4:7], t[:, :4], wf))

    def C_dom(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float) -> list[str]:
        """Quaternion normalisation, gain positivity/range and phase-duration bounds."""
        out = _unit_q("q0", np.asarray(x0)[:4]) + _unit_q("q_f", np.asarray(xf)[:4])
        gains = np.asarray(k, dtype=float)
        if self.law == "smc":
            gains = gains[:2]  # ε (boundary layer) has its own positivity constraint
            if not (np.isfinite(k[2]) and k[2] >= 0):
                out.append(f"boundary layer eps = {k[2]:g} must be >= 0")
        out += _gain_box(gains, *self.gain_range)
        if not (self.T_range[0] <= T <= self.T_range[1]):
            out.append(f"phase duration T = {T:g} s outside [{self.T_range[0]:g}, "
                       f"{self.T_range[1]:g}]")
        return out


@dataclass
class RelativePositionAdapter:
    """Leader–follower translation: ``x`` per :mod:`plants.orbit` (12), ``u = u_F`` (3) [m/s²].

    ``law`` is ``"smc"`` (k = [k, Z, ε]) or ``"pd"`` (k = [P, D]); target ``r_f`` [m].
    ``C_dom`` bounds the range error (``range_tol`` [m], the paper's 1 km ± 1 m).
    """

    law: str = "smc"
    r_f: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1000.0]))
    mu: float = MU_EARTH
    range_tol: float = 1.0
    state_dim: int = 12
    input_dim: int = 3

    def f_dom(self, t: float, x: FloatArray, u: FloatArray) -> FloatArray:
        """Two-body relative dynamics (:func:`plants.orbit.relpos_rhs`), leader drifting."""
        return relpos_rhs(t, x, u, mu=self.mu)

    def G_dom(self, k: FloatArray, x: FloatArray) -> FloatArray:
        """Follower command of the selected law."""
        x = np.atleast_2d(x)
        ctrl: Any = (SMCRelPos(k[0], k[1], k[2], mu=self.mu) if self.law == "smc"
                     else PDRelPos(k[0], k[1]))
        return np.atleast_2d(ctrl.command(x[:, 0:3], x[:, 6:9], x[:, 9:12], self.r_f))

    def C_dom(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float) -> list[str]:
        """Positive finite gains; final range within ``range_tol`` of ``|r_f|``; ``T > 0``."""
        out = [f"gain k[{i}] = {ki:g} must be positive" for i, ki in enumerate(k[:2])
               if not (np.isfinite(ki) and ki > 0)]
        rng_err = abs(float(np.linalg.norm(np.asarray(xf)[6:9]) - np.linalg.norm(self.r_f)))
        if rng_err > self.range_tol:
            out.append(f"final range error {rng_err:.3g} m > {self.range_tol:g} m")
        if not T > 0:
            out.append("duration T must be positive")
        return out


@dataclass
class AUVAdapter:
    """AUV 6-DOF: ``x`` per :mod:`plants.auv` (13), ``u = τ`` (6) [N, N·m].

    ``G_dom`` is the paper's SMC with gain vector
    ``k = [Λ_ω, K_ω, B_ω, ε_ω, Λ_v, K_v, B_v, ε_v]`` (scalars per axis) and waypoint ``r_d``.
    """

    params: AUVParams = field(default_factory=AUVParams)
    r_d: FloatArray = field(default_factory=lambda: np.array([1.0, 2.0, 3.0]))
    v_c: FloatArray = field(default_factory=lambda: np.zeros(3))
    state_dim: int = 13
    input_dim: int = 6

    def f_dom(self, t: float, x: FloatArray, u: FloatArray) -> FloatArray:
        """Fossen-style dynamics (:func:`plants.auv.auv_rhs`) with the adapter's current."""
        return auv_rhs(t, x, u, self.v_c, self.params)

    def G_dom(self, k: FloatArray, x: FloatArray) -> FloatArray:
        """SMC generalised input for gain vector ``k`` (8 entries)."""
        g = AUVGains(*np.asarray(k, dtype=float)[:8])
        return AUVSMC(gains=g, model=self.params).command(np.atleast_2d(x), r_d=self.r_d)

    def C_dom(self, x0: FloatArray, xf: FloatArray, k: FloatArray, T: float) -> list[str]:
        """Unit attitude quaternions, positive gains (ε ≥ 0), ``T > 0``."""
        out = _unit_q("q0", np.asarray(x0)[3:7], 1e-6) + _unit_q("q_f", np.asarray(xf)[3:7], 1e-6)
        kk = np.asarray(k, dtype=float)
        for i in (0, 1, 2, 4, 5, 6):
            if not (np.isfinite(kk[i]) and kk[i] > 0):
                out.append(f"gain k[{i}] = {kk[i]:g} must be positive")
        for i in (3, 7):
            if not (np.isfinite(kk[i]) and kk[i] >= 0):
                out.append(f"boundary layer k[{i}] = {kk[i]:g} must be >= 0")
        if not T > 0:
            out.append("duration T must be positive")
        return out
