r"""A small, deterministic trained example of the transient f_θ (for other packages' tests).

:func:`train_example` runs the real pipeline at toy size — 40 scenarios, SA with 6 chains ×
6 iterations, the numpy kernel, a 17-16-16-5 network trained for at most 150 epochs — in a few
seconds of CPU, and writes ``transient_example.npz`` / ``.onnx`` in the f_θ contract.  The
same ``seed`` gives the same bytes.  The network is *not* accurate (tiny data); it is a
well-formed, honestly trained instance for verification and closed-loop tests.

Examples
--------
>>> import tempfile
>>> ex = train_example(tempfile.mkdtemp(), seed=0)
>>> ex.npz.name, ex.onnx.name
('transient_example.npz', 'transient_example.onnx')
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .config import load_config
from .dataset import build_transient_dataset, load_dataset
from .train import train_transient_predictor, write_predictor

__all__ = ["EXAMPLE_OVERRIDES", "ExampleModel", "train_example"]

#: The toy-size settings of the example (applied over the shipped defaults).
EXAMPLE_OVERRIDES: dict[str, dict[str, Any]] = {
    "sa": {"chains": 6, "iterations": 6},
    "train": {"hidden": [16, 16], "epochs": 150, "patience": 30, "batch_size": 16,
              "test_fraction": 0.1, "val_fraction": 0.2},
}


@dataclass(frozen=True)
class ExampleModel:
    """Paths written by :func:`train_example`, and the dataset size."""

    npz: Path
    onnx: Path
    n_scenarios: int


def train_example(out_dir: str | Path, seed: int = 0, n_scenarios: int = 40) -> ExampleModel:
    """Generate a tiny dataset, train f_θ on it and write ``transient_example.{npz,onnx}``.

    Parameters
    ----------
    out_dir : path
        Folder for the two files (created if needed).
    seed : int
        Seeds the scenarios, the SA and the training.
    n_scenarios : int
        Dataset size (default 40: a few seconds).

    Returns
    -------
    ExampleModel
    """
    cfg = load_config(overrides=EXAMPLE_OVERRIDES)
    with tempfile.TemporaryDirectory() as tmp:
        path = build_transient_dataset(cfg, n_scenarios, Path(tmp) / "example.npz", seed=seed,
                                       workers=1, chunk=n_scenarios, backend="numpy",
                                       progress=False)
        ds = load_dataset(path)
    w, _ = train_transient_predictor(ds, cfg, seed=seed, feasible_only=False)
    w.meta["example"] = {"n_scenarios": int(n_scenarios), "overrides": EXAMPLE_OVERRIDES}
    npz, onnx_path = write_predictor(w, out_dir, "transient_example")
    return ExampleModel(npz, onnx_path, int(n_scenarios))
