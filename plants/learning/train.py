r"""Train f_θ on a dataset and write it in the contract's two files (``.npz`` and ``.onnx``).

Examples
--------
>>> import tempfile, os
>>> from plants.learning.examples import train_example
>>> ex = train_example(tempfile.mkdtemp(), seed=0)
>>> w = load_npz(ex.npz)
>>> w.input_names[:2], w.output_names
(['q0_0', 'q0_1'], ['E_J', 'e_deg', 'k1', 'k2', 'T_s'])
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .config import config_sha256
from .dataset import OUTPUT_NAMES, code_version
from .errors import DatasetError
from .model import MLPWeights, TrainResult, load_npz, save_npz, save_onnx, train_mlp
from .sampling import INPUT_NAMES, input_domain

__all__ = ["load_npz", "science_floors", "train_any", "train_science_predictor",
           "train_transient_predictor", "transient_floors", "write_predictor"]


def transient_floors(cfg: dict[str, Any]) -> list[float]:
    """``output_offset`` of the transient predictor: ``[0, 0, k_lo, k_lo, T_lo]``.

    So ``k1, k2 > k_lo = 0.01`` and ``T > T_lo = 7.2 s`` for any input, by construction (the
    stored float32 floors are the next float32 above ``k_lo`` and ``T_lo``).
    """
    t = cfg["transient"]
    return [0.0, 0.0, t["k_lo"], t["k_lo"], t["T_lo"]]


def train_transient_predictor(ds: dict[str, Any], cfg: dict[str, Any], *, seed: int = 0,
                              feasible_only: bool = True,
                              ) -> tuple[MLPWeights, TrainResult]:
    """Fit the transient f_θ (17 → 5) on a loaded dataset (:func:`.dataset.load_dataset`).

    ``feasible_only`` drops scenarios whose optimum missed the accuracy constraint.
    Returns the exportable weights (with provenance in ``meta``) and the training result.
    """
    X, Y = ds["X"], ds["Y"]
    rows = np.arange(X.shape[0])
    if feasible_only:
        keep = ds["feasible"].astype(bool)
        X, Y, rows = X[keep], Y[keep], rows[keep]
    tr = cfg["train"]
    res = train_mlp(X, Y, floors=transient_floors(cfg), hidden=tr["hidden"],
                    epochs=tr["epochs"], batch_size=tr["batch_size"], lr=tr["lr"],
                    weight_decay=tr["weight_decay"], val_fraction=tr["val_fraction"],
                    test_fraction=tr["test_fraction"], patience=tr["patience"],
                    optimizer=tr["optimizer"], seed=seed)
    lo, hi = input_domain(cfg)
    meta = {"kind": "transient", "seed": int(seed), "train": tr,
            "config_sha256": config_sha256(cfg), "code": code_version(),
            "dataset_sha256": ds["meta"]["content_sha256"], "n_samples": int(X.shape[0]),
            "best_epoch": int(res.best_epoch),
            "test_index": rows[res.test_idx].tolist(),
            "test_mse_normalised": float(res.test_mse_scaled.mean()),
            "test_mse": dict(zip(OUTPUT_NAMES, map(float, res.test_mse), strict=True)),
            "e_measure": "geodesic angle theta at T [deg]",
            "units": {"inputs": "q unit scalar-first, omega rad/s, w dimensionless",
                      "outputs": "E J, e deg, k1 N m, k2 N m s, T s"}}
    w = MLPWeights.from_module(res.model, INPUT_NAMES, OUTPUT_NAMES, lo, hi, meta)
    return w, res


def write_predictor(w: MLPWeights, out_dir: str | Path, name: str) -> tuple[Path, Path]:
    """Write ``out_dir/name.npz`` and ``out_dir/name.onnx`` (atomically); return both paths."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    npz, onnx_path = d / f"{name}.npz", d / f"{name}.onnx"
    save_npz(w, npz)
    save_onnx(w, onnx_path)
    return npz, onnx_path



def science_floors(cfg: dict[str, Any], law: str) -> list[float]:
    """``output_offset`` of a science predictor: ``[0, 0, gain lower bounds...]``."""
    return [0.0, 0.0, *cfg["science"][f"{law}_lo"]]


def train_science_predictor(ds: dict[str, Any], cfg: dict[str, Any], *, seed: int = 0,
                            ) -> tuple[MLPWeights, TrainResult]:
    """Fit a science f_θ (17 → 2 + d: ``[E, e, gains]``) on a science dataset."""
    law = ds["meta"]["kind"].split("-", 1)[1]
    tr = cfg["train"]
    Yd = ds["Y"]
    box = np.asarray(cfg["science"][f"{law}_hi"]) - np.asarray(cfg["science"][f"{law}_lo"])
    # normalise errors of E, e by their data range and of the gains by the search box, so
    # that a gain pinned at a bound (range ~ 0) does not blow the figure up
    norm = [float(np.ptp(Yd[:, 0])), float(np.ptp(Yd[:, 1])), *box.tolist()]
    res = train_mlp(ds["X"], Yd, floors=science_floors(cfg, law),
                    hidden=tr["hidden"], epochs=tr["epochs"], batch_size=tr["batch_size"],
                    lr=tr["lr"], weight_decay=tr["weight_decay"],
                    val_fraction=tr["val_fraction"], test_fraction=tr["test_fraction"],
                    patience=tr["patience"], optimizer=tr["optimizer"], seed=seed,
                    mse_norm=norm)
    X = ds["X"]
    span = X.max(axis=0) - X.min(axis=0)
    meta = {"kind": f"science-{law}", "seed": int(seed), "train": tr,
            "config_sha256": config_sha256(cfg), "code": code_version(),
            "dataset_sha256": ds["meta"]["content_sha256"], "n_samples": int(X.shape[0]),
            "best_epoch": int(res.best_epoch), "test_index": res.test_idx.tolist(),
            "test_mse": dict(zip(ds["meta"]["output_names"], map(float, res.test_mse),
                                 strict=True)),
            "test_mse_normalised": float(res.test_mse_scaled.mean()),
            "mse_normalisation": "E, e by their data range; gains by the search box width",
            "domain": "bounding box of the science dataset's inputs (+1 % margin)"}
    w = MLPWeights.from_module(res.model, ds["meta"]["input_names"], ds["meta"]["output_names"],
                               X.min(axis=0) - 0.01 * span, X.max(axis=0) + 0.01 * span, meta)
    return w, res


def train_any(ds: dict[str, Any], cfg: dict[str, Any], *, seed: int = 0,
              ) -> tuple[MLPWeights, TrainResult]:
    """Train the predictor that fits the dataset's kind (transient or science-smc/pd)."""
    kind = ds["meta"].get("kind", "")
    if kind == "transient":
        return train_transient_predictor(ds, cfg, seed=seed)
    if kind in ("science-smc", "science-pd"):
        return train_science_predictor(ds, cfg, seed=seed)
    raise DatasetError(f"dataset kind {kind!r} has no predictor")
