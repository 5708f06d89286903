"""What a closed-loop run samples: the vehicle, its disturbances, its initial state, faults.

A :class:`Scenario` is drawn from one integer seed by :func:`sample_scenario` (numpy
``SeedSequence`` -> ``Generator``), so a run is replayed exactly from its seed.  The draws
follow the science-phase Monte Carlo of ``docs/plants.md`` (true inertia ``J̄ + ΔJ`` with a
±5 % spread and up to 2° axis tilt, disturbance bias ``U(±2.5e-4)`` N·m plus white
``U(±1e-5)`` N·m, star tracker ``U(±2.4e-5)`` rad, gyro ``U(±1e-5)`` rad/s); the attitude at
the end of commissioning is uniformly random (any slew to the first target), its rate
``N(0, 0.05°/s)`` per axis.

Faults are torque steps (a reaction-wheel anomaly) injected into a *visit* of a location:
``Fault(location="Science", visit=1, offset_s=120, duration_s=60, torque=[...])`` acts from
120 s after the first entry into Science for 60 s (if the visit lasts that long).

The science targets are the eight X-ray sources of the VTXO duration table, pointed with
the body +x axis (approximate J2000 coordinates, :data:`TARGETS`).

Examples
--------
>>> s = sample_scenario(7)
>>> s.J.shape, s.q0.shape
((3, 3), (4,))
>>> sample_scenario(7).to_json() == s.to_json()
True
>>> import numpy as np
>>> q = target_attitude(1)
>>> from plants import quaternion as Q
>>> np.round(Q.rotate(q, [1.0, 0.0, 0.0]), 3).tolist()   # +x at Sco X-1
[-0.407, -0.873, -0.27]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as Q
from ..spacecraft import sample_inertia

__all__ = [
    "TARGETS",
    "Fault",
    "Scenario",
    "ScenarioConfig",
    "run_seed",
    "sample_scenario",
    "target_attitude",
]

FloatArray = NDArray[np.float64]

#: (Id, name, right ascension [deg], declination [deg]) — approximate J2000.
TARGETS: tuple[tuple[int, str, float, float], ...] = (
    (1, "Sco X-1", 244.979, -15.640),
    (2, "GX 5-1", 270.284, -25.079),
    (3, "GRS 1915+105", 288.798, 10.946),
    (4, "Cyg X-3", 308.107, 40.958),
    (5, "Crab Pulsar", 83.633, 22.014),
    (6, "Cen X-3", 170.313, -60.624),
    (7, "gamma Cas", 14.177, 60.717),
    (8, "Eta Carinae", 161.265, -59.685),
)


def target_attitude(obj: int) -> FloatArray:
    """Attitude (body -> ECI, scalar first) pointing body +x at target ``obj`` (1..8):
    a rotation by ``-dec`` about y, then by ``ra`` about z (no roll about the line of sight).
    """
    for i, _name, ra, dec in TARGETS:
        if i == obj:
            qz = Q.from_axis_angle([0.0, 0.0, 1.0], math.radians(ra))
            qy = Q.from_axis_angle([0.0, 1.0, 0.0], -math.radians(dec))
            return np.asarray(Q.qmul(qz, qy), dtype=float)
    raise KeyError(f"no science target {obj} (targets 1..{len(TARGETS)})")


@dataclass(frozen=True)
class Fault:
    """A torque step ``torque`` [N·m] (body) during ``[offset_s, offset_s + duration_s)``
    after the ``visit``-th entry (1-based) into ``location``."""

    location: str
    visit: int
    offset_s: float
    duration_s: float
    torque: tuple[float, float, float]

    def to_json(self) -> dict[str, Any]:
        return {"location": self.location, "visit": self.visit, "offset_s": self.offset_s,
                "duration_s": self.duration_s, "torque": list(self.torque)}


@dataclass(frozen=True)
class ScenarioConfig:
    """Distributions of a scenario (defaults: ``docs/plants.md``'s science Monte Carlo).

    ``fault_prob``: probability that each of the first ``fault_visits`` Science visits gets
    a fault; its offset is ``U(fault_offset_s)``, duration ``fault_duration_s`` and torque
    magnitude ``fault_torque`` N·m about a random axis.
    """

    inertia_spread: float = 0.05
    misalignment_deg: float = 2.0
    bias_max: float = 2.5e-4
    torque_noise_max: float = 1e-5
    star_tracker_max: float = 2.4e-5
    gyro_max: float = 1e-5
    initial_rate_std_deg: float = 0.05
    fault_prob: float = 0.0
    fault_visits: int = 1
    fault_offset_s: tuple[float, float] = (60.0, 600.0)
    fault_duration_s: float = 60.0
    fault_torque: float = 2e-3
    relpos_pos_std_m: float = 0.2
    relpos_vel_std_m_s: float = 1e-3

    def to_json(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass
class Scenario:
    """One sampled vehicle and environment (everything a run needs besides the bindings)."""

    seed: int
    J: FloatArray
    bias: FloatArray
    torque_noise_max: float
    star_tracker_max: float
    gyro_max: float
    q0: FloatArray
    w0: FloatArray
    faults: list[Fault] = field(default_factory=list)
    relpos_dr: FloatArray = field(default_factory=lambda: np.zeros(3))
    relpos_dv: FloatArray = field(default_factory=lambda: np.zeros(3))

    def to_json(self) -> dict[str, Any]:
        """JSON-able description (floats as repr-exact Python floats)."""
        return {"seed": self.seed, "J": self.J.tolist(), "bias": self.bias.tolist(),
                "torque_noise_max": self.torque_noise_max,
                "star_tracker_max": self.star_tracker_max, "gyro_max": self.gyro_max,
                "q0": self.q0.tolist(), "w0": self.w0.tolist(),
                "faults": [f.to_json() for f in self.faults],
                "relpos_dr": self.relpos_dr.tolist(), "relpos_dv": self.relpos_dv.tolist()}


def run_seed(campaign_seed: int, index: int) -> int:
    """The seed of run ``index`` of a campaign: ``SeedSequence(campaign_seed, spawn_key=(index,))``.

    It depends only on ``(campaign_seed, index)``, never on the backend or worker count.

    >>> run_seed(0, 3) == run_seed(0, 3), run_seed(0, 3) != run_seed(0, 4)
    (True, True)
    """
    ss = np.random.SeedSequence(int(campaign_seed), spawn_key=(int(index),))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def sample_scenario(seed: int, config: ScenarioConfig | None = None,
                    faults: list[Fault] | None = None) -> Scenario:
    """Draw a :class:`Scenario` from ``seed``; ``faults`` (if given) are added to the sampled.

    Raises
    ------
    ValueError
        If ``seed`` is negative or a probability is outside [0, 1].
    """
    c = config or ScenarioConfig()
    if int(seed) < 0:
        raise ValueError(f"seed must be non-negative; got {seed}")
    if not 0.0 <= c.fault_prob <= 1.0:
        raise ValueError(f"fault_prob must be in [0, 1]; got {c.fault_prob}")
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    J = sample_inertia(rng, 1, rel_spread=c.inertia_spread,
                       max_misalignment_deg=c.misalignment_deg)[0]
    bias = rng.uniform(-1.0, 1.0, 3) * c.bias_max
    qr = rng.normal(size=4)
    q0 = qr / np.linalg.norm(qr)
    if q0[0] < 0:
        q0 = -q0
    w0 = np.radians(rng.normal(0.0, c.initial_rate_std_deg, 3))
    out: list[Fault] = []
    for v in range(1, c.fault_visits + 1):
        hit = rng.uniform() < c.fault_prob
        off = rng.uniform(*c.fault_offset_s)
        ax = rng.normal(size=3)
        ax /= np.linalg.norm(ax)
        if hit:
            out.append(Fault("Science", v, float(off), float(c.fault_duration_s),
                             tuple(float(a) for a in ax * c.fault_torque)))  # type: ignore[arg-type]
    dr = rng.normal(0.0, c.relpos_pos_std_m, 3)
    dv = rng.normal(0.0, c.relpos_vel_std_m_s, 3)
    return Scenario(seed=int(seed), J=J, bias=bias, torque_noise_max=c.torque_noise_max,
                    star_tracker_max=c.star_tracker_max, gyro_max=c.gyro_max, q0=q0, w0=w0,
                    faults=out + list(faults or []), relpos_dr=dr, relpos_dv=dv)
