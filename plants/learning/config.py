"""The learning pipeline's configuration: one versioned TOML file, defaults shipped.

The defaults live in ``plants/learning/defaults.toml`` (read with :mod:`importlib.resources`).
A user file overrides any subset of the fields; every field is checked (type, length, range)
and an unknown or bad field is a :class:`~plants.learning.errors.ConfigError` naming it, e.g.
``scenario.w0_std_dps[1]``.

Examples
--------
>>> from plants.learning.config import load_config
>>> cfg = load_config()
>>> cfg["transient"]["T_hi"], cfg["version"]
(72.0, 1)
>>> load_config(overrides={"transient": {"k_lo": -1.0}})
Traceback (most recent call last):
...
plants.learning.errors.ConfigError: transient.k_lo = -1.0: must be > 0
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = ["CONFIG_VERSION", "config_sha256", "default_config", "load_config"]

CONFIG_VERSION = 1

# field -> (kind, length or None, lower bound, strict?)  kind: "f" float, "i" int, "s" str,
# "fl" float list, "il" int list.  Bounds: None = unbounded.
_POS, _NN = (0.0, True), (0.0, False)
_SCHEMA: dict[str, dict[str, tuple[str, int | None, tuple[float, bool] | None]]] = {
    "scenario": {
        "q0_lo": ("fl", 4, None), "q0_hi": ("fl", 4, None),
        "qf_lo": ("fl", 4, None), "qf_hi": ("fl", 4, None),
        "w0_mean_dps": ("fl", 3, None), "w0_std_dps": ("fl", 3, _NN),
        "wf_mean_dps": ("fl", 3, None), "wf_std_dps": ("fl", 3, _NN),
        "w_energy_mean": ("f", None, _POS), "w_energy_std": ("f", None, _NN),
        "w_error_lo": ("f", None, _NN), "w_error_hi": ("f", None, _NN),
        "w_time_lo": ("f", None, _NN), "w_time_hi": ("f", None, _NN),
        "truncate_sigmas": ("f", None, _POS),
        "inertia_rel_spread": ("f", None, _NN), "inertia_misalignment_deg": ("f", None, _NN),
        "bias_max": ("f", None, _NN), "torque_noise_max": ("f", None, _NN),
        "q_noise_max": ("f", None, _NN), "w_noise_max": ("f", None, _NN),
    },
    "transient": {
        "dt": ("f", None, _POS), "k_lo": ("f", None, _POS), "k_hi": ("f", None, _POS),
        "T_lo": ("f", None, _POS), "T_hi": ("f", None, _POS),
        "e_max_deg": ("f", None, _POS), "penalty": ("f", None, _NN),
        "E_ref": ("f", None, _POS), "e_ref_deg": ("f", None, _POS), "T_ref": ("f", None, _POS),
    },
    "science": {
        "dt": ("f", None, _POS), "duration": ("f", None, _POS), "tail": ("f", None, _POS),
        "bias_max": ("f", None, _NN), "torque_noise_max": ("f", None, _NN),
        "smc_lo": ("fl", 3, _POS), "smc_hi": ("fl", 3, _POS),
        "pd_lo": ("fl", 2, _POS), "pd_hi": ("fl", 2, _POS),
        "E_ref": ("f", None, _POS), "e_ref_deg": ("f", None, _POS),
        "pop_size": ("i", None, (4.0, False)), "n_gen": ("i", None, (1.0, False)),
    },
    "sa": {
        "chains": ("i", None, (1.0, False)), "iterations": ("i", None, (1.0, False)),
        "step_start": ("f", None, _POS), "step_end": ("f", None, _POS),
        "temp_end_ratio": ("f", None, _POS),
    },
    "train": {
        "hidden": ("il", None, (1.0, False)), "epochs": ("i", None, (1.0, False)),
        "batch_size": ("i", None, (1.0, False)), "lr": ("f", None, _POS),
        "weight_decay": ("f", None, _NN), "val_fraction": ("f", None, _POS),
        "test_fraction": ("f", None, _NN), "patience": ("i", None, (1.0, False)),
        "optimizer": ("s", None, None),
    },
}


def default_config() -> dict[str, Any]:
    """The shipped defaults (a fresh, validated copy)."""
    text = resources.files(__package__).joinpath("defaults.toml").read_text(encoding="utf-8")
    return _validate(tomllib.loads(text), "defaults.toml")


def _merge(base: dict[str, Any], over: Mapping[str, Any], where: str) -> None:
    for key, val in over.items():
        if key == "version":
            base[key] = val
            continue
        if key not in _SCHEMA:
            raise ConfigError(f"{where}: unknown section [{key}] (known: {sorted(_SCHEMA)})")
        if not isinstance(val, Mapping):
            raise ConfigError(f"{where}: [{key}] must be a table")
        for f, v in val.items():
            if f not in _SCHEMA[key]:
                raise ConfigError(f"{where}: unknown field {key}.{f}")
            base[key][f] = v


def load_config(path: str | Path | None = None,
                overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Defaults, then the TOML file ``path`` (if any), then ``overrides``; validated.

    Parameters
    ----------
    path : str or Path, optional
        A TOML file with any subset of the sections/fields of ``defaults.toml``.
    overrides : mapping, optional
        ``{section: {field: value}}`` applied last (used by tests and the CLI).

    Returns
    -------
    dict
        ``{"version": 1, "scenario": {...}, "transient": {...}, ...}``.

    Raises
    ------
    ConfigError
        Unreadable file, TOML syntax error (with its line), unknown or bad field.
    """
    cfg = default_config()
    if path is not None:
        p = Path(path)
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise ConfigError(f"{p}: cannot read ({exc.strerror})") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{p}: {exc}") from None
        _merge(cfg, data, str(p))
    if overrides:
        _merge(cfg, overrides, "overrides")
    return _validate(cfg, str(path) if path is not None else "configuration")


def _check_number(v: Any, kind: str, name: str, bound: tuple[float, bool] | None) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{name} = {v!r}: must be a number")
    if kind == "i" and not isinstance(v, int):
        raise ConfigError(f"{name} = {v!r}: must be an integer")
    if not math.isfinite(v):
        raise ConfigError(f"{name} = {v!r}: must be finite")
    if bound is not None:
        lo, strict = bound
        if (strict and not v > lo) or (not strict and not v >= lo):
            raise ConfigError(f"{name} = {v!r}: must be {'>' if strict else '>='} {lo:g}")
    return float(v) if kind == "f" else v


def _validate(cfg: dict[str, Any], where: str) -> dict[str, Any]:
    cfg = copy.deepcopy(cfg)
    if cfg.get("version") != CONFIG_VERSION:
        raise ConfigError(f"{where}: version = {cfg.get('version')!r}; this code reads "
                          f"version {CONFIG_VERSION}")
    for sec, fields in _SCHEMA.items():
        if sec not in cfg:
            raise ConfigError(f"{where}: missing section [{sec}]")
        for f, (kind, n, bound) in fields.items():
            name = f"{sec}.{f}"
            if f not in cfg[sec]:
                raise ConfigError(f"{where}: missing field {name}")
            v = cfg[sec][f]
            if kind in ("fl", "il"):
                if not isinstance(v, list) or (n is not None and len(v) != n) or not v:
                    want = f"a list of {n}" if n else "a non-empty list"
                    raise ConfigError(f"{name} = {v!r}: must be {want} numbers")
                cfg[sec][f] = [_check_number(x, kind[0], f"{name}[{i}]", bound)
                               for i, x in enumerate(v)]
            elif kind == "s":
                if not isinstance(v, str):
                    raise ConfigError(f"{name} = {v!r}: must be a string")
            else:
                cfg[sec][f] = _check_number(v, kind, name, bound)
    s, t, sc = cfg["scenario"], cfg["transient"], cfg["science"]
    for a in ("q0", "qf"):
        for j, (lo, hi) in enumerate(zip(s[f"{a}_lo"], s[f"{a}_hi"], strict=True)):
            if not -1.0 <= lo <= hi <= 1.0:
                raise ConfigError(f"scenario.{a}_lo[{j}], {a}_hi[{j}] = {lo}, {hi}: need "
                                  f"-1 <= lo <= hi <= 1")
        if all(lo <= 0.0 <= hi for lo, hi in zip(s[f"{a}_lo"], s[f"{a}_hi"], strict=True)):
            raise ConfigError(f"scenario.{a}_lo/{a}_hi: the box contains q = 0, which cannot "
                              f"be normalised; keep one component's range away from 0")
    for a, b in (("w_error_lo", "w_error_hi"), ("w_time_lo", "w_time_hi")):
        if s[a] > s[b]:
            raise ConfigError(f"scenario.{a} = {s[a]} > scenario.{b} = {s[b]}")
    if s["w_energy_mean"] - s["truncate_sigmas"] * s["w_energy_std"] <= 0:
        raise ConfigError("scenario.w_energy_mean - truncate_sigmas * w_energy_std must be > 0 "
                          "(the energy weight must stay positive)")
    if s["inertia_rel_spread"] >= 1:
        raise ConfigError("scenario.inertia_rel_spread must be < 1")
    for a, b in (("k_lo", "k_hi"), ("T_lo", "T_hi")):
        if not t[a] < t[b]:
            raise ConfigError(f"transient.{a} = {t[a]} must be < transient.{b} = {t[b]}")
    if t["T_hi"] / t["dt"] > 1e6:
        raise ConfigError("transient.T_hi / transient.dt exceeds 1e6 steps")
    for a in ("smc", "pd"):
        for j, (lo, hi) in enumerate(zip(sc[f"{a}_lo"], sc[f"{a}_hi"], strict=True)):
            if not lo < hi:
                raise ConfigError(f"science.{a}_lo[{j}] = {lo} must be < science.{a}_hi[{j}]")
    if not sc["tail"] <= 1:
        raise ConfigError("science.tail must be in (0, 1]")
    tr = cfg["train"]
    if tr["optimizer"] not in ("adam", "nadam"):
        raise ConfigError(f"train.optimizer = {tr['optimizer']!r}: must be 'adam' or 'nadam'")
    if tr["val_fraction"] + tr["test_fraction"] >= 0.9:
        raise ConfigError("train.val_fraction + train.test_fraction must be < 0.9")
    if cfg["sa"]["step_end"] > cfg["sa"]["step_start"]:
        raise ConfigError("sa.step_end must be <= sa.step_start")
    return cfg


def config_sha256(cfg: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a configuration (provenance)."""
    return hashlib.sha256(json.dumps(cfg, sort_keys=True).encode()).hexdigest()
