"""``tafsm learn``: Monte Carlo datasets, f_θ training, prediction and the paper's tables.

Sub-commands::

    tafsm learn dataset  --n N --out DS.npz [--seed S] [--config C.toml] [--workers W]
    tafsm learn science  --transient DS.npz --law smc|pd --out SCI.npz [--n N]
    tafsm learn train    --dataset DS.npz --out-dir DIR [--name NAME] [--seed S]
    tafsm learn predict  --model NAME.npz (--x v1,...,v17 | --input X.npy|X.csv) [--json]
    tafsm learn tables   --transient DS.npz [--model NAME.npz] [--smc SCI.npz --pd SCI.npz]
                         [--out-dir DIR]
    tafsm learn example  --out-dir DIR [--seed S]

Exit codes: 0 done; 1 ``predict`` got an input outside the model's declared domain; 2 bad
usage, configuration, dataset or model file (one line naming the field or file).  torch is
imported only by the commands that train.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ._common import EXIT_FAIL, EXIT_OK, UsageError, print_json


def _guard(fn: Any) -> Any:
    """Turn the learning pipeline's input errors into usage errors (exit 2, one line)."""
    def run(a: argparse.Namespace) -> int:
        from plants.errors import PlantsError

        try:
            return int(fn(a))
        except PlantsError as exc:
            raise UsageError(str(exc)) from None
        except FileNotFoundError as exc:
            raise UsageError(f"{exc.filename}: no such file") from None
    return run


def _config(a: argparse.Namespace) -> dict[str, Any]:
    from plants.learning.config import load_config

    return load_config(a.config)


def _positive(name: str, v: int | None) -> None:
    if v is not None and v < 1:
        raise UsageError(f"{name} must be >= 1; got {v}")
    if name == "--seed" and v is not None and v < 0:
        raise UsageError(f"--seed must be >= 0; got {v}")


@_guard
def cmd_dataset(a: argparse.Namespace) -> int:
    from plants.learning.dataset import build_transient_dataset

    for name, v in (("--n", a.n), ("--workers", a.workers), ("--chunk", a.chunk)):
        _positive(name, v)
    if a.seed < 0:
        raise UsageError(f"--seed must be >= 0; got {a.seed}")
    out = build_transient_dataset(_config(a), a.n, a.out, seed=a.seed, workers=a.workers,
                                  chunk=a.chunk, backend=a.backend, progress=not a.quiet)
    print(f"wrote {out} ({a.n} scenarios)")
    return EXIT_OK


@_guard
def cmd_science(a: argparse.Namespace) -> int:
    from plants.learning.science import build_science_dataset

    for name, v in (("--n", a.n), ("--workers", a.workers), ("--chunk", a.chunk)):
        _positive(name, v)
    out = build_science_dataset(_config(a), a.transient, a.law, a.out, n=a.n, seed=a.seed,
                                workers=a.workers, chunk=a.chunk, backend=a.backend,
                                progress=not a.quiet)
    print(f"wrote {out}")
    return EXIT_OK


@_guard
def cmd_train(a: argparse.Namespace) -> int:
    from plants.learning.dataset import load_dataset
    from plants.learning.train import train_any, write_predictor

    ds = load_dataset(a.dataset)
    w, res = train_any(ds, _config(a), seed=a.seed)
    name = a.name or f"{Path(a.dataset).stem}_ftheta"
    if (Path(a.out_dir) / f"{name}.npz").resolve() == Path(a.dataset).resolve():
        raise UsageError(f"--name {name!r} would overwrite the dataset {a.dataset}")
    npz, onnx_path = write_predictor(w, a.out_dir, name)
    doc = {"npz": str(npz), "onnx": str(onnx_path), "best_epoch": res.best_epoch,
           "test_mse": dict(zip(w.output_names, map(float, res.test_mse), strict=True)),
           "test_mse_normalised": float(res.test_mse_scaled.mean())}
    if a.json:
        print_json(doc)
    else:
        print(f"wrote {npz} and {onnx_path} (best epoch {res.best_epoch})")
        for k, v in doc["test_mse"].items():
            print(f"  held-out MSE {k:>6}: {v:.4g}")
        print(f"  held-out MSE, normalised outputs (mean): {doc['test_mse_normalised']:.4g}")
    return EXIT_OK


def _read_inputs(a: argparse.Namespace, n_in: int) -> Any:
    import numpy as np

    if (a.x is None) == (a.input is None):
        raise UsageError("give exactly one of --x and --input")
    if a.x is not None:
        try:
            X = np.array([[float(v) for v in a.x.split(",")]])
        except ValueError:
            raise UsageError(f"--x: {a.x!r} is not a comma-separated list of numbers") from None
    else:
        p = Path(a.input)
        try:
            X = (np.load(p, allow_pickle=False) if p.suffix == ".npy"
                 else np.loadtxt(p, delimiter=",", ndmin=2))
        except (OSError, ValueError) as exc:
            raise UsageError(f"{p}: cannot read inputs ({exc})") from None
        X = np.atleast_2d(np.asarray(X, dtype=float))
    if X.shape[1] != n_in:
        raise UsageError(f"inputs have {X.shape[1]} columns; the model takes {n_in}")
    if not np.all(np.isfinite(X)):
        r = int(np.nonzero(~np.isfinite(X).all(axis=1))[0][0])
        raise UsageError(f"input row {r} is not finite")
    return X


@_guard
def cmd_predict(a: argparse.Namespace) -> int:
    import numpy as np

    from plants.learning.weights import load_npz

    w = load_npz(a.model)
    X = _read_inputs(a, w.n_in)
    Y = w.predict(X)
    outside = ~np.all((X >= w.domain_lo) & (X <= w.domain_hi), axis=1)
    if a.json:
        print_json({"model": str(a.model), "output_names": w.output_names,
                    "predictions": Y.tolist(), "outside_domain": outside.tolist()})
    else:
        print("  ".join(f"{n:>10}" for n in w.output_names))
        for r, y in enumerate(Y):
            flag = "  (outside the declared domain)" if outside[r] else ""
            print("  ".join(f"{v:>10.5g}" for v in y) + flag)
    return EXIT_FAIL if outside.any() else EXIT_OK


@_guard
def cmd_tables(a: argparse.Namespace) -> int:
    from plants.learning.tables import paper_tables

    if (a.smc is None) != (a.pd is None):
        raise UsageError("give both --smc and --pd, or neither")
    text, files = paper_tables(_config(a), a.transient, model=a.model, smc=a.smc, pd=a.pd,
                               out_dir=a.out_dir, seed=a.seed)
    print(text)
    for f in files:
        print(f"wrote {f}")
    return EXIT_OK


@_guard
def cmd_example(a: argparse.Namespace) -> int:
    from plants.learning.examples import train_example

    ex = train_example(a.out_dir, seed=a.seed)
    print(json.dumps({"npz": str(ex.npz), "onnx": str(ex.onnx)}))
    return EXIT_OK


def register(sub: Any) -> None:
    """Add ``tafsm learn ...`` to the command parser."""
    p = sub.add_parser("learn", help="Monte Carlo datasets, f_theta training and prediction, "
                       "the paper's learning tables")
    ls = p.add_subparsers(dest="learn_command", required=True)

    def common(q: argparse.ArgumentParser) -> None:
        q.add_argument("--config", default=None, help="TOML overriding the shipped defaults")
        q.add_argument("--seed", type=int, default=0)

    def runner(q: argparse.ArgumentParser) -> None:
        q.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
        q.add_argument("--backend", choices=("auto", "numba", "numpy"), default="auto")
        q.add_argument("--quiet", action="store_true", help="no progress bar")

    q = ls.add_parser("dataset", help="transient-phase dataset (SA per scenario), resumable")
    q.add_argument("--n", type=int, required=True, help="number of scenarios")
    q.add_argument("--out", required=True)
    q.add_argument("--chunk", type=int, default=16, help="scenarios per work unit")
    common(q)
    runner(q)
    q.set_defaults(fn=cmd_dataset)

    q = ls.add_parser("science", help="science-phase dataset (NSGA-II) from a transient one")
    q.add_argument("--transient", required=True)
    q.add_argument("--law", choices=("smc", "pd"), required=True)
    q.add_argument("--out", required=True)
    q.add_argument("--n", type=int, default=None)
    q.add_argument("--chunk", type=int, default=8)
    common(q)
    runner(q)
    q.set_defaults(fn=cmd_science)

    q = ls.add_parser("train", help="train f_theta on a dataset; write NAME.npz and NAME.onnx")
    q.add_argument("--dataset", required=True)
    q.add_argument("--out-dir", required=True)
    q.add_argument("--name", default=None, help="file stem (default: DATASET_ftheta)")
    q.add_argument("--json", action="store_true")
    common(q)
    q.set_defaults(fn=cmd_train)

    q = ls.add_parser("predict", help="evaluate f_theta (.npz weights, float64 reference)")
    q.add_argument("--model", required=True)
    q.add_argument("--x", default=None, help="one input row, comma-separated")
    q.add_argument("--input", default=None, help=".npy or .csv of input rows")
    q.add_argument("--json", action="store_true")
    q.set_defaults(fn=cmd_predict)

    q = ls.add_parser("tables", help="the paper's learning tables and figures")
    q.add_argument("--transient", required=True)
    q.add_argument("--model", default=None, help="transient f_theta (.npz) for the DNN column")
    q.add_argument("--smc", default=None, help="science dataset of the SMC")
    q.add_argument("--pd", default=None, help="science dataset of the PD")
    q.add_argument("--out-dir", default=None, help="write tables (.md) and figures (.png)")
    common(q)
    q.set_defaults(fn=cmd_tables)

    q = ls.add_parser("example", help="train the small deterministic example f_theta")
    q.add_argument("--out-dir", required=True)
    q.add_argument("--seed", type=int, default=0)
    q.set_defaults(fn=cmd_example)
