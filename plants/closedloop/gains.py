"""Where a phase's controller gains come from: fixed values or the learned predictor f_θ.

A gain source is anything with ``gains(key, context) -> PhaseGains`` (:class:`GainSource`).
The runner asks it on every phase entry with the binding's ``gains`` key and the plant's
state (``q0, ω0`` now, ``q_f, ω_f`` the target).

* :class:`FixedGains` -- a table ``key -> (law gains...)``; :data:`DEFAULT_GAINS` holds the
  paper's science gains (SMC ``[2.9947, 0.0193, 0.2601]``, PD ``[0.1208, 0.3786]``).
* :class:`PredictorGains` -- the transient predictor f_θ read from its ``.npz`` weights
  (the shared f_θ file contract: a ReLU MLP with affine normalisation, evaluated in float64
  from the float32 weights); inputs ``q0 (4), ω0 (3), w (3), q_f (4), ω_f (3)``, outputs
  ``E, e, k1, k2, T``.  Gains are used only when the state is in the network's declared
  domain box and the adapter's constraints ``C_dom`` hold (gains in (0.01, 3), T in
  [7.2, 72] s) -- and, when given, an envelope monitor (``monitor(x) -> (ok, reason)``;
  :func:`certified_monitor` wraps ``verification.nn.monitor`` for a certificate of
  ``tafsm nn certify``) certifies the input; otherwise the certified fallback (a
  :class:`FixedGains`) is used and the reason logged in the trace.

The supervisor's transient lasts ``u2`` (a model parameter, fixed for a run); a predicted
``T`` is recorded with the gains, and whether the slew converged within ``u2`` is judged by
the alignment envelope.

Examples
--------
>>> g = FixedGains()
>>> g.gains("science", GainContext()).values
(2.9947, 0.0193, 0.0193, 0.0193, 0.2601, 0.2601, 0.2601)
>>> g.gains("nope", GainContext())
Traceback (most recent call last):
...
plants.closedloop.errors.BindingError: gain source has no gains for key 'nope' (known: hold, science, science_pd, slew, transient)
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ..adapter import SpacecraftAttitudeAdapter
from .errors import BindingError

__all__ = [
    "DEFAULT_GAINS",
    "MLP",
    "FixedGains",
    "GainContext",
    "GainSource",
    "PhaseGains",
    "PredictorGains",
    "gain_row",
]

FloatArray = NDArray[np.float64]

#: Default gains per key: (law, parameters).  Lyapunov (k1, k2); PD (kp, kd); SMC (k, Z, ε).
DEFAULT_GAINS: dict[str, tuple[str, tuple[float, ...]]] = {
    "slew": ("lyapunov", (0.4, 1.2)),
    "transient": ("lyapunov", (1.0, 2.0)),
    "science": ("smc", (2.9947, 0.0193, 0.2601)),
    "science_pd": ("pd", (0.1208, 0.3786)),
    "hold": ("pd", (0.1208, 0.3786)),
}


def gain_row(law: str, values: tuple[float, ...]) -> tuple[float, ...]:
    """The kernel's 7-entry gain row for ``law`` (SMC ``Z`` and ``ε`` repeated per axis).

    >>> gain_row("pd", (0.1, 0.2))
    (0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0)
    """
    v = tuple(float(x) for x in values)
    if law == "smc":
        if len(v) != 3:
            raise BindingError(f"SMC gains are (k, Z, eps); got {len(v)} values")
        return (v[0], v[1], v[1], v[1], v[2], v[2], v[2])
    if law in ("pd", "lyapunov"):
        if len(v) != 2:
            raise BindingError(f"{law} gains are 2 values; got {len(v)}")
        return v + (0.0,) * 5
    raise BindingError(f"no gain row for law {law!r}")


@dataclass(frozen=True)
class GainContext:
    """The plant's state at phase entry: ``q0`` (4), ``w0`` (3, rad/s), target ``q_f``,
    ``w_f``; ``w`` the predictor's weight vector (3)."""

    q0: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
    w0: tuple[float, ...] = (0.0, 0.0, 0.0)
    q_f: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
    w_f: tuple[float, ...] = (0.0, 0.0, 0.0)
    w: tuple[float, ...] = (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class PhaseGains:
    """Gains for one phase: ``law``, the 7-entry kernel row ``values``, the source
    (``"fixed"``, ``"f_theta"`` or ``"fallback"``), an optional predicted duration ``T`` [s]
    and predicted performance, and why a fallback was used."""

    law: str
    values: tuple[float, ...]
    source: str = "fixed"
    T: float | None = None
    predicted: dict[str, float] = field(default_factory=dict)
    reason: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"law": self.law, "values": list(self.values), "source": self.source,
                "T": self.T, "predicted": dict(self.predicted), "reason": self.reason}


@runtime_checkable
class GainSource(Protocol):
    """Anything that gives a phase's gains for a key and the plant's state."""

    def gains(self, key: str, ctx: GainContext) -> PhaseGains:
        """Gains for binding key ``key`` at the state ``ctx``."""
        ...


class FixedGains:
    """Gains from a table ``key -> (law, values)`` (default :data:`DEFAULT_GAINS`)."""

    def __init__(self, table: Mapping[str, tuple[str, tuple[float, ...]]] | None = None):
        self.table = dict(DEFAULT_GAINS if table is None else table)
        for k, (law, vals) in self.table.items():
            gain_row(law, tuple(vals))  # validate now
            if any(not (np.isfinite(v) and v >= 0) for v in vals):
                raise BindingError(f"gains[{k}]: gains must be finite and non-negative")

    def gains(self, key: str, ctx: GainContext) -> PhaseGains:
        """The table's gains for ``key``."""
        if key not in self.table:
            raise BindingError(f"gain source has no gains for key {key!r} (known: "
                               f"{', '.join(sorted(self.table))})")
        law, vals = self.table[key]
        return PhaseGains(law, gain_row(law, tuple(vals)), "fixed")


class MLP:
    """A ReLU network read from a ``tafsm-mlp/1`` ``.npz`` file, evaluated in float64.

    Raises :class:`BindingError` naming the file and field when the file breaks the contract.
    """

    def __init__(self, path: str):
        self.path = path
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (OSError, ValueError) as exc:
            raise BindingError(f"{path}: cannot read f_θ weights ({exc})") from None

        def need(k: str) -> Any:
            if k not in d:
                raise BindingError(f"{path}: missing field {k!r}")
            return d[k]

        if str(need("format")) != "tafsm-mlp/1":
            raise BindingError(f"{path}: format {str(d['format'])!r} is not 'tafsm-mlp/1'")
        n = int(need("n_layers"))
        self.W = [np.asarray(need(f"W{i}"), dtype=np.float64) for i in range(n)]
        self.b = [np.asarray(need(f"b{i}"), dtype=np.float64) for i in range(n)]
        self.mean = np.asarray(need("input_mean"), dtype=np.float64)
        self.std = np.asarray(need("input_std"), dtype=np.float64)
        self.scale = np.asarray(need("output_scale"), dtype=np.float64)
        self.offset = np.asarray(need("output_offset"), dtype=np.float64)
        self.lo = np.asarray(need("domain_lo"), dtype=np.float64)
        self.hi = np.asarray(need("domain_hi"), dtype=np.float64)
        self.input_names = [str(s) for s in need("input_names")]
        self.output_names = [str(s) for s in need("output_names")]
        meta = str(d.get("meta_json", "{}"))
        try:
            self.meta = json.loads(meta)
        except json.JSONDecodeError:
            raise BindingError(f"{path}: meta_json is not JSON") from None
        if np.any(self.std <= 0):
            raise BindingError(f"{path}: input_std must be > 0")
        for i, (W, b) in enumerate(zip(self.W, self.b)):
            if W.ndim != 2 or b.shape != (W.shape[0],):
                raise BindingError(f"{path}: W{i}/b{i} shapes {W.shape}/{b.shape} disagree")
        if self.W[0].shape[1] != self.mean.size:
            raise BindingError(f"{path}: W0 has {self.W[0].shape[1]} inputs, input_mean "
                               f"{self.mean.size}")

    def __call__(self, x: FloatArray) -> FloatArray:
        """``y = f_θ(x)`` for one input vector (float64)."""
        z = (np.asarray(x, dtype=np.float64) - self.mean) / self.std
        for W, b in zip(self.W[:-1], self.b[:-1]):
            z = np.maximum(W @ z + b, 0.0)
        return np.asarray(self.offset + self.scale * np.maximum(self.W[-1] @ z + self.b[-1], 0.0))


class PredictorGains:
    """Transient gains ``(k1, k2)`` and duration ``T`` from f_θ, certified or falling back.

    Parameters
    ----------
    path : str
        The ``.npz`` weights (f_θ contract).
    keys : iterable of str
        Binding keys answered by the predictor (default ``("transient",)``); other keys go to
        ``fallback``.
    fallback : GainSource
        Used for other keys and whenever the prediction is not certified.
    monitor : callable, optional
        ``monitor(x) -> (ok, reason)``: a runtime envelope monitor (e.g. the certified box of
        ``verification.nn``); not ok -> fallback, with the reason logged.
    """

    def __init__(self, path: str, keys: tuple[str, ...] = ("transient",),
                 fallback: GainSource | None = None,
                 monitor: Callable[[FloatArray], tuple[bool, str | None]] | None = None,
                 certificate: str | None = None):
        if not os.path.exists(path):
            raise BindingError(f"{path}: no such f_θ weights file")
        self.net = MLP(path)
        self.keys = tuple(keys)
        self.fallback = fallback or FixedGains()
        self.monitor = monitor
        self.certificate = certificate
        if certificate is not None:
            if monitor is not None:
                raise BindingError("give a monitor or a certificate, not both")
            self.monitor = certified_monitor(path, certificate, self.fallback)
        self.adapter = SpacecraftAttitudeAdapter(law="lyapunov")

    def gains(self, key: str, ctx: GainContext) -> PhaseGains:
        """f_θ's ``(k1, k2, T)`` for ``key`` in :attr:`keys` when certified, else fallback."""
        fb = self.fallback.gains(key, ctx)
        if key not in self.keys:
            return fb
        x = np.concatenate([ctx.q0, ctx.w0, ctx.w, ctx.q_f, ctx.w_f]).astype(np.float64)
        if x.size != self.net.mean.size:
            return _fallback(fb, f"f_θ expects {self.net.mean.size} inputs, context has "
                                 f"{x.size}")
        out = [i for i in range(x.size) if not self.net.lo[i] <= x[i] <= self.net.hi[i]]
        if out:
            i = out[0]
            return _fallback(fb, f"input {self.net.input_names[i]} = {x[i]:.6g} outside the "
                                 f"declared domain [{self.net.lo[i]:.6g}, {self.net.hi[i]:.6g}]")
        why_ok = None
        if self.monitor is not None:
            ok, why = self.monitor(x)
            if not ok:
                return _fallback(fb, f"monitor: {why}")
            why_ok = why
        y = self.net(x)
        pred = {_base_name(n): float(v) for n, v in zip(self.net.output_names, y)}
        try:
            k1, k2, T = pred["k1"], pred["k2"], pred["T"]
        except KeyError as exc:
            return _fallback(fb, f"f_θ has no output {exc}")
        viol = self.adapter.C_dom(np.concatenate([ctx.q0, ctx.w0]),
                                  np.concatenate([ctx.q_f, ctx.w_f]), np.array([k1, k2]), T)
        if viol:
            return _fallback(fb, "C_dom: " + "; ".join(viol))
        return PhaseGains("lyapunov", gain_row("lyapunov", (k1, k2)), "f_theta", T=T,
                          predicted=pred, reason=why_ok)


def certified_monitor(npz_path: str, certificate_path: str, fallback: GainSource,
                      T_fallback: float = 48.0) -> Callable[[FloatArray], tuple[bool, str | None]]:
    """The runtime envelope monitor of ``verification.nn`` as a :class:`PredictorGains` hook.

    The certificate (``tafsm nn certify``) must be for exactly this network; the monitor's
    certified fallback is the ``transient`` entry of ``fallback`` with ``T = T_fallback``.
    Its decision (``use the prediction`` or why not) is what the hook returns.
    """
    try:
        from verification.nn.monitor import load_monitor
        from verification.nn.network import NNError, load_npz
    except ImportError as exc:  # pragma: no cover - verification ships with tafsm
        raise BindingError(f"the envelope monitor needs verification.nn ({exc})") from None
    fb = fallback.gains("transient", GainContext())
    try:
        mon = load_monitor(load_npz(npz_path), certificate_path,
                           {"k1": fb.values[0], "k2": fb.values[1], "T": T_fallback})
    except NNError as exc:
        raise BindingError(f"f_θ monitor: {exc}") from None

    def hook(x: FloatArray) -> tuple[bool, str | None]:
        d = mon.decide(np.asarray(x, dtype=np.float64))
        return bool(d.use_prediction), str(d.reason)

    return hook


def _base_name(name: str) -> str:
    """An output's contract name without a unit suffix: ``T_s`` -> ``T``, ``E_J`` -> ``E``,
    ``e_deg`` -> ``e`` (``k1``, ``k2`` unchanged).

    >>> [_base_name(n) for n in ("E_J", "e_deg", "k1", "k2", "T_s", "T")]
    ['E', 'e', 'k1', 'k2', 'T', 'T']
    """
    head, _, unit = name.partition("_")
    return head if head in ("E", "e", "T") and unit else name


def _fallback(fb: PhaseGains, reason: str) -> PhaseGains:
    return PhaseGains(fb.law, fb.values, "fallback", fb.T, dict(fb.predicted), reason)
