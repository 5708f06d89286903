r"""Monte Carlo datasets: N scenarios with their optimal gains and performance, resumable.

:func:`build_transient_dataset` samples scenarios (:mod:`.sampling`), solves each one's
transient tuning problem by batched SA (:mod:`.problems`, :mod:`.optimise`) and writes one
``.npz`` file (no pickles) with

* ``X`` (n, 17): ``[q0, ω0, w, q_f, ω_f]`` (SI), ``Y`` (n, 5): ``[E (J), e (deg), k1, k2, T (s)]``
  — ``e`` is the geodesic error angle θ at ``T``;
* ``feasible`` (n,): ``e ≤ e_max``; ``cost`` (n,); ``index`` (n,);
* ``q_T``, ``w_T`` (n, 4), (n, 3): the true final state (the terminal rate ``ω_f`` of the
  paper's table is ``w_T``), ``qf_T`` (n, 4): the reference at ``T`` — the science phase
  starts there (``x0⁽ⁱ⁺¹⁾ ← x_f⁽ⁱ⁾``);
* ``J`` (n, 3, 3), ``bias`` (n, 3), ``streams`` (n,): the scenario's uncertainty;
* ``meta_json``: config, seed, code version, chunk layout, ``content_sha256`` (SHA-256 of
  every other array's bytes, checked by :func:`load_dataset`).

Work is split in fixed chunks of consecutive scenario indices.  Each finished chunk is
written atomically to ``OUT.parts/`` before the next is started, so an interrupted run
resumes where it stopped (same config, seed, size, chunk and code required — the parts
record them; nothing is recomputed or lost).
Chunks run in a process pool (``workers``, default: all cores).  A scenario's result does
not depend on the chunk size, the worker count or the order (per-scenario seeds, per-trial
kernel streams), so the final file is byte-identical whatever the parallelism.

Examples
--------
>>> import tempfile, os
>>> from plants.learning.config import load_config
>>> cfg = load_config(overrides={"transient": {"T_hi": 12.0}, "sa": {"chains": 2,
...                                                                    "iterations": 1}})
>>> d = tempfile.mkdtemp()
>>> path = build_transient_dataset(cfg, 3, os.path.join(d, "t.npz"), seed=0, workers=1,
...                                backend="numpy", progress=False)
>>> ds = load_dataset(path)
>>> ds["X"].shape, ds["Y"].shape, ds["meta"]["n"]
((3, 17), (3, 5), 3)
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .config import config_sha256
from .errors import DatasetError
from ._io import atomic_write_bytes, npz_bytes
from .optimise import batched_sa
from .problems import TransientProblem
from .sampling import INPUT_NAMES, sample_scenarios

__all__ = [
    "DATASET_FORMAT",
    "OUTPUT_NAMES",
    "build_transient_dataset",
    "code_version",
    "content_sha256",
    "load_dataset",
    "transient_chunk",
]

#: Outputs of the transient predictor, in order (``e``: geodesic angle θ at T, degrees).
OUTPUT_NAMES: tuple[str, ...] = ("E_J", "e_deg", "k1", "k2", "T_s")
DATASET_FORMAT = "tafsm-dataset/1"
_ARRAYS = ("X", "Y", "feasible", "cost", "index", "q_T", "w_T", "qf_T", "J", "bias", "streams")


#: The source files whose content the learning results depend on (relative to ``plants``).
_CODE_FILES = ("_jit.py", "_rng.py", "_validate.py", "errors.py", "quaternion.py",
               "spacecraft.py", "attitude_loop.py", "controllers/attitude.py")


def code_version() -> dict[str, str]:
    """``tafsm`` version and a SHA-256 over the source the results depend on.

    That is :mod:`plants.learning` and the physics it runs (the attitude kernel, the
    controllers, the spacecraft model and their helpers) — not the rest of the tree, so
    unrelated edits elsewhere do not change a dataset's bytes.
    """
    from tafsm import __version__

    root = Path(__file__).resolve().parents[1]
    files = [root / f for f in _CODE_FILES] + sorted((root / "learning").glob("*.py"))
    files.append(root / "learning" / "defaults.toml")
    h = hashlib.sha256()
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return {"tafsm": __version__, "source_sha256": h.hexdigest()}


def content_sha256(arrays: dict[str, NDArray[Any]]) -> str:
    """SHA-256 over the names, dtypes, shapes and bytes of ``arrays`` (sorted by name)."""
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def transient_chunk(cfg: dict[str, Any], seed: int, start: int, stop: int,
                    backend: str = "auto") -> dict[str, NDArray[Any]]:
    """Solve scenarios ``start .. stop-1`` (batched SA, one kernel call per iteration)."""
    sc = sample_scenarios(cfg, range(start, stop), seed)
    pb = TransientProblem(cfg, sc, backend=backend)
    sa = cfg["sa"]
    rngs = [np.random.default_rng([int(seed), int(i), 2]) for i in sc.index]
    res = batched_sa(lambda U: pb.evaluate(U)["cost"], 3, rngs, chains=sa["chains"],
                     iterations=sa["iterations"], step_start=sa["step_start"],
                     step_end=sa["step_end"], temp_end_ratio=sa["temp_end_ratio"])
    best = pb.evaluate(res.x[:, None, :])
    Y = np.stack([best["E"][:, 0], best["e"][:, 0], best["k1"][:, 0], best["k2"][:, 0],
                  best["T"][:, 0]], axis=1)
    return {"X": sc.features(), "Y": Y, "feasible": best["feasible"][:, 0],
            "cost": best["cost"][:, 0], "index": sc.index, "q_T": best["q_T"][:, 0],
            "w_T": best["w_T"][:, 0], "qf_T": best["qf_T"][:, 0], "J": sc.J,
            "bias": sc.bias, "streams": sc.streams}


def _chunk_job(args: tuple[str, dict[str, Any], int, int, int, str, dict[str, Any]]
               ) -> tuple[int, dict[str, Any]]:
    kind, cfg, seed, start, stop, backend, extra = args
    from .._jit import numba_or_none

    nb = numba_or_none()
    if nb is not None:  # one kernel thread per worker process: the pool is the parallelism
        nb.set_num_threads(1)
    if kind == "transient":
        return start, transient_chunk(cfg, seed, start, stop, backend)
    from .science import science_chunk

    return start, science_chunk(cfg, seed, start, stop, backend, **extra)


def _manifest(cfg: dict[str, Any], n: int, seed: int, chunk: int) -> dict[str, Any]:
    return {"format": DATASET_FORMAT, "kind": "transient", "n": int(n), "seed": int(seed),
            "chunk": int(chunk), "config_sha256": config_sha256(cfg),
            "code_sha256": code_version()["source_sha256"]}


def build_transient_dataset(
    cfg: dict[str, Any], n: int, out: str | Path, *, seed: int = 0, workers: int | None = None,
    chunk: int = 16, backend: str = "auto", progress: bool = True,
    on_chunk: Callable[[int], None] | None = None,
) -> Path:
    """Generate (or resume) an ``n``-scenario transient dataset at ``out``.

    Parameters
    ----------
    cfg : dict
        Validated configuration.
    n : int
        Number of scenarios (indices ``0 .. n-1`` of ``seed``).
    out : path
        The ``.npz`` to write; partial results live in ``out + ".parts"`` until the end.
    seed : int
        Campaign seed.
    workers : int, optional
        Worker processes (default ``os.cpu_count()``; 1 runs in this process).
    chunk : int
        Scenarios per work unit (the unit of resumption).
    backend : str
        Kernel back end.
    progress : bool
        Show a tqdm progress bar.
    on_chunk : callable, optional
        Called with the number of finished chunks after each one is saved (tests use it to
        simulate an interruption).

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    DatasetError
        ``out.parts`` belongs to a different run (config, seed, n or chunk), or a part is
        corrupted.
    """
    man = _manifest(cfg, n, seed, chunk)
    extra_meta = {"input_names": list(INPUT_NAMES), "output_names": list(OUTPUT_NAMES),
                  "e_measure": "geodesic angle theta at T [deg]"}
    return run_chunks("transient", cfg, n, out, man, extra_meta, _ARRAYS, {}, seed=seed,
                      workers=workers, chunk=chunk, backend=backend, progress=progress,
                      on_chunk=on_chunk)


def run_chunks(kind: str, cfg: dict[str, Any], n: int, out: str | Path, man: dict[str, Any],
               extra_meta: dict[str, Any], array_names: tuple[str, ...],
               extra: dict[str, Any], *, seed: int, workers: int | None, chunk: int,
               backend: str, progress: bool,
               on_chunk: Callable[[int], None] | None = None) -> Path:
    """The resumable, parallel chunk loop shared by the transient and science datasets."""
    if int(n) < 1 or int(chunk) < 1:
        raise DatasetError(f"n and chunk must be >= 1; got {n}, {chunk}")
    outp = Path(out)
    parts = Path(str(outp) + ".parts")
    parts.mkdir(parents=True, exist_ok=True)
    mpath = parts / "manifest.json"
    if mpath.exists():
        try:
            old = json.loads(mpath.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise DatasetError(f"{mpath}: unreadable ({exc})") from None
        if old != man:
            diff = sorted(k for k in man if old.get(k) != man[k])
            raise DatasetError(f"{parts}: partial results of a different run (differs in "
                               f"{', '.join(diff)}); remove the folder or use the same "
                               f"settings")
    else:
        atomic_write_bytes(mpath, json.dumps(man, sort_keys=True).encode())
    starts = list(range(0, int(n), int(chunk)))
    done = {s for s in starts if (parts / f"chunk_{s:09d}.npz").exists()}
    todo = [s for s in starts if s not in done]
    bar: Any = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=int(n), initial=sum(min(chunk, n - s) for s in done),
                   unit="scenario", desc=f"{kind} dataset")

    def save(start: int, arrs: dict[str, Any]) -> None:
        atomic_write_bytes(parts / f"chunk_{start:09d}.npz", npz_bytes(arrs))
        done.add(start)
        if bar is not None:
            bar.update(len(arrs["index"]))
        if on_chunk is not None:
            on_chunk(len(done))

    jobs = [(kind, cfg, int(seed), s, min(s + int(chunk), int(n)), backend, extra)
            for s in todo]
    nw = (os.cpu_count() or 1) if workers is None else int(workers)
    try:
        if nw <= 1 or len(jobs) <= 1:
            for j in jobs:
                save(*_chunk_job(j))
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=min(nw, len(jobs)),
                                     mp_context=mp.get_context("spawn")) as ex:
                futs = [ex.submit(_chunk_job, j) for j in jobs]
                for f in as_completed(futs):
                    save(*f.result())
    finally:
        if bar is not None:
            bar.close()
    chunks = []
    for s in starts:
        p = parts / f"chunk_{s:09d}.npz"
        try:
            with np.load(p, allow_pickle=False) as z:
                chunks.append({k: z[k] for k in array_names})
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise DatasetError(f"{p}: corrupted part ({exc}); delete it to recompute") from None
    arrays = {k: np.concatenate([c[k] for c in chunks]) for k in array_names}
    # the chunk size guards resumption only; the result does not depend on it
    meta = dict({k: v for k, v in man.items() if k != "chunk"}, config=cfg,
                code=code_version(), arrays=list(array_names),
                content_sha256=content_sha256(arrays), **extra_meta)
    arrays["meta_json"] = np.array(json.dumps(meta, sort_keys=True))
    atomic_write_bytes(outp, npz_bytes(arrays))
    shutil.rmtree(parts, ignore_errors=True)
    return outp


def load_dataset(path: str | Path) -> dict[str, Any]:
    """Read a dataset, check its format, shapes and content hash.

    Returns
    -------
    dict
        The arrays plus ``"meta"`` (the decoded ``meta_json``).

    Raises
    ------
    DatasetError
        Missing, truncated or corrupted file, wrong format, hash mismatch.
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            arrs = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise DatasetError(f"{p}: no such dataset") from None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise DatasetError(f"{p}: truncated or corrupted ({exc})") from None
    if "meta_json" not in arrs:
        raise DatasetError(f"{p}: missing field 'meta_json'")
    try:
        meta = json.loads(str(arrs.pop("meta_json")))
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{p}: meta_json is not JSON ({exc})") from None
    if meta.get("format") != DATASET_FORMAT:
        raise DatasetError(f"{p}: format {meta.get('format')!r}, expected {DATASET_FORMAT!r}")
    want = _ARRAYS if meta.get("kind") == "transient" else tuple(meta.get("arrays", ()))
    missing = [k for k in want if k not in arrs]
    if missing:
        raise DatasetError(f"{p}: missing field(s) {missing}")
    n = int(meta.get("n", -1))
    for k in want:
        if arrs[k].shape[0] != n:
            raise DatasetError(f"{p}: field {k!r} has {arrs[k].shape[0]} rows, meta says {n}")
    if content_sha256(arrs) != meta.get("content_sha256"):
        raise DatasetError(f"{p}: content hash mismatch (the file was modified or damaged)")
    arrs["meta"] = meta
    return arrs
