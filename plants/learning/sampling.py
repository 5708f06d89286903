r"""Transient-phase scenario sampling ``(x0, w, x_f)`` with per-trial uncertainty (C_dom-aware).

Scenario ``i`` of seed ``s`` is drawn from its own generator ``default_rng([s, i, 1])`` and its
noise stream is ``seed_streams(s, 1, offset=i)``, so a scenario does not depend on the batch
size, the worker count or the order in which scenarios are made.

Distributions (paper Table ``tab:params``; the numbers are in the configuration):

* ``q0_j, q_f,j ~ U(r_lo_j, r_hi_j)`` then normalised (``q0ᵀq0 = 1``, scalar first);
* ``ω0 ~ N(μ1, σ1)``, ``ω_f ~ N(μ2, σ2)`` per axis [deg/s in the file, rad/s here];
* ``w = [N(μ3, σ3), U(c1_lo, c1_hi), U(c2_lo, c2_hi)]`` — weights of ``E``, ``e`` and ``T``;
* Gaussians are truncated (clipped) at ``truncate_sigmas`` σ so that the declared domain
  box (:func:`input_domain`) holds every sample;
* inertia ``J = J̄ + ΔJ`` (:func:`plants.spacecraft.sample_inertia`), torque bias
  ``b ~ U(±bias_max)`` per axis.

Examples
--------
>>> from plants.learning.config import load_config
>>> from plants.learning.sampling import sample_scenarios, input_domain
>>> cfg = load_config()
>>> sc = sample_scenarios(cfg, range(3), seed=5)
>>> sc.features().shape
(3, 17)
>>> import numpy as np
>>> bool(np.allclose(np.linalg.norm(sc.q0, axis=1), 1.0))
True
>>> lo, hi = input_domain(cfg)
>>> bool(np.all((sc.features() >= lo) & (sc.features() <= hi)))
True
>>> bool(np.array_equal(sample_scenarios(cfg, [2], seed=5).q0[0], sc.q0[2]))
True
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._rng import seed_streams
from ..spacecraft import J_NOMINAL, sample_inertia

__all__ = ["INPUT_NAMES", "Scenarios", "input_domain", "sample_scenarios"]

FloatArray = NDArray[np.float64]

#: Names of the 17 inputs of the transient predictor, in order.
INPUT_NAMES: tuple[str, ...] = (
    "q0_0", "q0_1", "q0_2", "q0_3", "w0_1", "w0_2", "w0_3", "w_E", "w_e", "w_T",
    "qf_0", "qf_1", "qf_2", "qf_3", "wf_1", "wf_2", "wf_3")


@dataclass
class Scenarios:
    """A batch of ``n`` scenarios (arrays indexed by scenario first; SI units).

    Attributes
    ----------
    index : (n,) int64 scenario indices.
    q0, w0 : (n, 4), (n, 3) initial attitude (unit, scalar first) and rate [rad/s].
    w : (n, 3) cost weights of ``E``, ``e`` and ``T``.
    qf, wf : (n, 4), (n, 3) target attitude at ``t = 0`` and target rate [rad/s].
    J : (n, 3, 3) true inertia [kg m²].
    bias : (n, 3) disturbance torque bias [N m].
    streams : (n,) uint64 noise stream states.
    """

    index: NDArray[np.int64]
    q0: FloatArray
    w0: FloatArray
    w: FloatArray
    qf: FloatArray
    wf: FloatArray
    J: FloatArray
    bias: FloatArray
    streams: NDArray[np.uint64]

    def __len__(self) -> int:
        return int(self.index.shape[0])

    def features(self) -> FloatArray:
        """The predictor's inputs ``[q0, ω0, w, q_f, ω_f]`` (n, 17) in SI units."""
        return np.concatenate([self.q0, self.w0, self.w, self.qf, self.wf], axis=1)

    def take(self, sel: Any) -> Scenarios:
        """The sub-batch ``sel`` (index array, mask or slice)."""
        return Scenarios(**{k: getattr(self, k)[sel] for k in self.__dataclass_fields__})


def _trunc_normal(rng: np.random.Generator, mean: Sequence[float], std: Sequence[float],
                  k: float) -> FloatArray:
    m = np.asarray(mean, dtype=float)
    s = np.asarray(std, dtype=float)
    z = np.clip(rng.normal(size=m.shape), -k, k)
    return m + s * z


def sample_scenarios(cfg: dict[str, Any], indices: Iterable[int], seed: int) -> Scenarios:
    """Draw the scenarios ``indices`` of ``seed`` (see the module docstring).

    Parameters
    ----------
    cfg : dict
        A validated configuration (:func:`plants.learning.config.load_config`).
    indices : iterable of int
        Non-negative scenario indices.
    seed : int
        Non-negative campaign seed.

    Returns
    -------
    Scenarios
    """
    s = cfg["scenario"]
    idx = np.array([int(i) for i in indices], dtype=np.int64)
    if int(seed) < 0 or (idx.size and idx.min() < 0):
        raise ValueError("seed and scenario indices must be non-negative")
    d = math.pi / 180.0
    k = s["truncate_sigmas"]
    n = idx.size
    out = {name: np.zeros(shape) for name, shape in (
        ("q0", (n, 4)), ("w0", (n, 3)), ("w", (n, 3)), ("qf", (n, 4)), ("wf", (n, 3)),
        ("J", (n, 3, 3)), ("bias", (n, 3)))}
    streams = np.zeros(n, dtype=np.uint64)
    for r, i in enumerate(idx):
        rng = np.random.default_rng([int(seed), int(i), 1])
        q0 = rng.uniform(s["q0_lo"], s["q0_hi"])
        qf = rng.uniform(s["qf_lo"], s["qf_hi"])
        out["q0"][r] = q0 / np.linalg.norm(q0)
        out["qf"][r] = qf / np.linalg.norm(qf)
        out["w0"][r] = d * _trunc_normal(rng, s["w0_mean_dps"], s["w0_std_dps"], k)
        out["wf"][r] = d * _trunc_normal(rng, s["wf_mean_dps"], s["wf_std_dps"], k)
        out["w"][r] = (
            float(_trunc_normal(rng, [s["w_energy_mean"]], [s["w_energy_std"]], k)[0]),
            rng.uniform(s["w_error_lo"], s["w_error_hi"]),
            rng.uniform(s["w_time_lo"], s["w_time_hi"]))
        out["J"][r] = sample_inertia(rng, 1, J_NOMINAL, s["inertia_rel_spread"],
                                     s["inertia_misalignment_deg"])[0]
        out["bias"][r] = rng.uniform(-1.0, 1.0, size=3) * s["bias_max"]
        streams[r] = seed_streams(int(seed), 1, offset=int(i))[0]
    return Scenarios(index=idx, streams=streams, **out)


def _normalised_box(lo: Sequence[float], hi: Sequence[float]) -> tuple[FloatArray, FloatArray]:
    """Exact per-component bounds of ``x/|x|`` for ``x`` in the box ``[lo, hi]``."""
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    min_abs = np.where((lo_a <= 0) & (hi_a >= 0), 0.0, np.minimum(abs(lo_a), abs(hi_a)))
    max_abs = np.maximum(abs(lo_a), abs(hi_a))
    out_lo, out_hi = np.zeros(4), np.zeros(4)
    for j in range(4):
        m2 = float(np.sum(np.delete(min_abs, j) ** 2))
        M2 = float(np.sum(np.delete(max_abs, j) ** 2))

        def f(x: float, o2: float) -> float:
            return x / math.sqrt(x * x + o2) if (x * x + o2) > 0 else math.copysign(1.0, x)

        out_hi[j] = f(hi_a[j], m2) if hi_a[j] >= 0 else f(hi_a[j], M2)
        out_lo[j] = f(lo_a[j], M2) if lo_a[j] >= 0 else f(lo_a[j], m2)
    return out_lo, out_hi


def input_domain(cfg: dict[str, Any]) -> tuple[FloatArray, FloatArray]:
    """The declared operating box ``(lo, hi)`` of the 17 predictor inputs (SI units).

    Quaternion components get the exact bounds of the normalised sampling box, rates
    ``μ ± truncate_sigmas·σ``, weights their sampling ranges.  Every sample of
    :func:`sample_scenarios` lies inside it.
    """
    s = cfg["scenario"]
    d = math.pi / 180.0
    k = s["truncate_sigmas"]
    q0lo, q0hi = _normalised_box(s["q0_lo"], s["q0_hi"])
    qflo, qfhi = _normalised_box(s["qf_lo"], s["qf_hi"])
    w0m, w0s = np.asarray(s["w0_mean_dps"]) * d, np.asarray(s["w0_std_dps"]) * d
    wfm, wfs = np.asarray(s["wf_mean_dps"]) * d, np.asarray(s["wf_std_dps"]) * d
    wlo = [s["w_energy_mean"] - k * s["w_energy_std"], s["w_error_lo"], s["w_time_lo"]]
    whi = [s["w_energy_mean"] + k * s["w_energy_std"], s["w_error_hi"], s["w_time_hi"]]
    lo = np.concatenate([q0lo, w0m - k * w0s, wlo, qflo, wfm - k * wfs])
    hi = np.concatenate([q0hi, w0m + k * w0s, whi, qfhi, wfm + k * wfs])
    # rounding margin so that clipped samples computed in floating point stay inside
    span = np.maximum(hi - lo, 1e-12)
    return lo - 1e-9 * span, hi + 1e-9 * span
