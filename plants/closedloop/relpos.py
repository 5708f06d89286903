"""The formation's relative-position channel of the co-simulation (leader-follower range).

The follower runs the paper's relative-position SMC (:class:`plants.controllers.relpos.SMCRelPos`,
boundary layer) on the two-body relative dynamics (:func:`plants.orbit.relpos_rhs`), RK4,
zero-order hold at its own step ``dt`` (default 1 s: the translational loop is slow, see
``docs/closed-loop.md`` for the gain choice), under a constant differential disturbance.
The watched signal is the range error ``| |r_rel| - |r_f| |`` [m].

Examples
--------
>>> import numpy as np
>>> ch = RelPosChannel(dr=np.array([0.3, 0.0, 0.0]))
>>> fired, n, mx = ch.advance(60, thr=-1.0, hold_steps=0)
>>> fired, n, bool(ch.range_error() < 0.3)
(False, 60, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..controllers.relpos import SMCRelPos
from ..integrate import propagate
from ..orbit import circular_orbit, relpos_rhs

__all__ = ["RelPosChannel"]

FloatArray = NDArray[np.float64]


@dataclass
class RelPosChannel:
    """Leader on a circular 500 km, 45° orbit; follower at ``r_f + dr`` with velocity ``dv``.

    ``gains`` = SMC ``(k, Z, ε)``; ``dist`` a constant differential acceleration [m/s²].
    """

    dr: FloatArray = field(default_factory=lambda: np.zeros(3))
    dv: FloatArray = field(default_factory=lambda: np.zeros(3))
    r_f: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1000.0]))
    gains: tuple[float, float, float] = (0.05, 0.01, 0.05)
    dt: float = 1.0
    dist: FloatArray = field(default_factory=lambda: np.array([1e-7, -1e-7, 1e-7]))
    x: FloatArray = field(init=False)
    count: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        r, v = circular_orbit(500e3, inclination=np.radians(45.0))
        self.r_f = np.asarray(self.r_f, dtype=float)
        self.x = np.concatenate([r, v, self.r_f + np.asarray(self.dr, float),
                                 np.asarray(self.dv, float)])[None, :]
        self.ctrl = SMCRelPos(*self.gains)
        self._nf = float(np.linalg.norm(self.r_f))

    def range_error(self) -> float:
        """``| |r_rel| - |r_f| |`` [m] now."""
        return abs(float(np.linalg.norm(self.x[0, 6:9])) - self._nf)

    def snapshot(self) -> tuple[FloatArray, int]:
        return self.x.copy(), self.count

    def restore(self, s: tuple[FloatArray, int]) -> None:
        self.x, self.count = s[0].copy(), s[1]

    def reset_rule(self) -> None:
        self.count = 0

    def advance(self, nsteps: int, thr: float, hold_steps: int) -> tuple[bool, int, float]:
        """Up to ``nsteps`` steps; stop when the range error exceeds ``thr`` (``< 0``: no
        rule) for more than ``hold_steps`` steps.  Returns ``(fired, steps, max error)``;
        a non-finite state raises :class:`FloatingPointError`."""
        mx = 0.0
        for k in range(1, nsteps + 1):
            x = self.x
            u = self.ctrl.command(x[:, 0:3], x[:, 6:9], x[:, 9:12], self.r_f)
            self.x = propagate(relpos_rhs, 0.0, x, self.dt, u, 0.0, self.dist[None, :])
            if not np.all(np.isfinite(self.x)):
                raise FloatingPointError(f"relative state non-finite after step {k}")
            e = self.range_error()
            mx = max(mx, e)
            self.count = self.count + 1 if (thr >= 0 and e > thr) else 0
            if thr >= 0 and self.count > hold_steps:
                return True, k, mx
        return False, nsteps, mx

    def to_json(self) -> dict[str, Any]:
        return {"x": self.x[0].tolist(), "gains": list(self.gains), "dt": self.dt}
