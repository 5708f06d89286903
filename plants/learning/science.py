r"""Science-phase data: NSGA-II Pareto fronts of SMC and PD from the transient's final states.

For scenario ``i`` of a transient dataset the science run starts where the transient ended
(``x0⁽ⁱ⁺¹⁾ ← x_f⁽ⁱ⁾``: true ``q(T), ω(T)``, reference ``q_f(T)``, same ``ω_f``, the same
inertia; the bias keeps its direction and is rescaled to the science level
``science.bias_max``).  pymoo's NSGA-II finds the ``(E, e)`` Pareto front of the law's gains
(one kernel call per generation); the scenario's weights ``(w_E, w_e)`` then pick one point
of the front, ``argmin w_E E/E_ref + w_e e/e_ref`` — the label the science f_θ learns.

Dataset arrays (one row per scenario): ``X`` (n, 17) the science inputs ``[q(T), ω(T), w,
q_f(T), ω_f]``, ``Y`` (n, 2 + d) ``[E (J), e (deg), gains...]``, ``front_X`` (n, pop, d),
``front_F`` (n, pop, 2) (NaN-padded), ``n_evals`` (n,), ``index`` (n,), and the science
run's uncertainty ``J``, ``bias`` (science level), ``streams``.

Examples
--------
>>> import tempfile, os
>>> from plants.learning.config import load_config
>>> from plants.learning.dataset import build_transient_dataset, load_dataset
>>> cfg = load_config(overrides={"transient": {"T_hi": 12.0}, "sa": {"chains": 2,
...     "iterations": 1}, "science": {"duration": 5.0, "pop_size": 4, "n_gen": 2}})
>>> d = tempfile.mkdtemp()
>>> t = build_transient_dataset(cfg, 2, os.path.join(d, "t.npz"), workers=1,
...                             backend="numpy", progress=False)
>>> s = build_science_dataset(cfg, t, "pd", os.path.join(d, "s.npz"), workers=1,
...                           backend="numpy", progress=False)
>>> load_dataset(s)["Y"].shape
(2, 4)
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._rng import seed_streams
from .config import config_sha256
from .dataset import DATASET_FORMAT, code_version, load_dataset, run_chunks
from .errors import DatasetError
from .optimise import nsga2_front
from .problems import ScienceProblem

__all__ = [
    "SCIENCE_INPUT_NAMES",
    "build_science_dataset",
    "science_chunk",
    "science_output_names",
]

SCIENCE_INPUT_NAMES: tuple[str, ...] = (
    "q_0", "q_1", "q_2", "q_3", "w_1", "w_2", "w_3", "w_E", "w_e", "w_T",
    "qf_0", "qf_1", "qf_2", "qf_3", "wf_1", "wf_2", "wf_3")
_ARRAYS = ("X", "Y", "front_X", "front_F", "n_evals", "index", "J", "bias", "streams")


def science_output_names(law: str) -> tuple[str, ...]:
    """``("E_J", "e_deg", gains...)`` for ``law`` ``"smc"`` (k, Z, eps) or ``"pd"`` (kp, kd)."""
    return ("E_J", "e_deg") + (("k", "Z", "eps") if law == "smc" else ("kp", "kd"))


def science_chunk(cfg: dict[str, Any], seed: int, start: int, stop: int, backend: str,
                  *, source: str, law: str) -> dict[str, NDArray[Any]]:
    """NSGA-II fronts and selected labels for rows ``start .. stop-1`` of ``source``."""
    ds = load_dataset(source)
    sel = np.arange(start, stop)
    X = ds["X"][sel]
    scale = (cfg["science"]["bias_max"] / cfg["scenario"]["bias_max"]
             if cfg["scenario"]["bias_max"] > 0 else 0.0)
    idx = ds["index"][sel]
    streams = np.array([seed_streams(int(seed) + 1_000_003, 1, offset=int(i))[0] for i in idx],
                       dtype=np.uint64)
    wf = X[:, 14:17]
    pb = ScienceProblem(cfg, law, ds["q_T"][sel], ds["w_T"][sel], ds["qf_T"][sel], wf,
                        ds["J"][sel], ds["bias"][sel] * scale, streams, backend=backend)
    c = cfg["science"]
    pop = int(c["pop_size"])
    d = pb.dim
    fX = np.full((len(sel), pop, d), np.nan)
    fF = np.full((len(sel), pop, 2), np.nan)
    Y = np.zeros((len(sel), 2 + d))
    nev = np.zeros(len(sel), dtype=np.int64)
    for r in range(len(sel)):
        one = np.array([r])

        def ev(Xp: NDArray[np.float64], one: NDArray[np.int64] = one
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
            E, e = pb.evaluate(Xp[None, :, :], one)
            return E[0], e[0]

        s = int(np.random.default_rng([int(seed), int(idx[r]), 3]).integers(2**31 - 1))
        PX, PF, n_ev = nsga2_front(ev, pb.lo, pb.hi, seed=s, pop_size=pop, n_gen=c["n_gen"])
        m = min(PX.shape[0], pop)
        fX[r, :m], fF[r, :m] = PX[:m], PF[:m]
        wE, we = X[r, 7], X[r, 8]
        j = int(np.argmin(wE * PF[:, 0] / c["E_ref"] + we * PF[:, 1] / c["e_ref_deg"]))
        Y[r] = np.concatenate([PF[j], PX[j]])
        nev[r] = n_ev
    Xs = np.concatenate([ds["q_T"][sel], ds["w_T"][sel], X[:, 7:10], ds["qf_T"][sel], wf],
                        axis=1)
    return {"X": Xs, "Y": Y, "front_X": fX, "front_F": fF, "n_evals": nev, "index": idx,
            "J": ds["J"][sel], "bias": pb.bias, "streams": streams}


def build_science_dataset(
    cfg: dict[str, Any], transient: str | Path, law: str, out: str | Path, *,
    n: int | None = None, seed: int = 0, workers: int | None = None, chunk: int = 8,
    backend: str = "auto", progress: bool = True,
    on_chunk: Callable[[int], None] | None = None,
) -> Path:
    """Science dataset of ``law`` for the first ``n`` rows (default all) of ``transient``.

    Resumable and parallel like :func:`.dataset.build_transient_dataset`.

    Raises
    ------
    DatasetError
        Bad transient dataset, ``n`` larger than it, or an unknown law.
    """
    if law not in ("smc", "pd"):
        raise DatasetError(f"law must be 'smc' or 'pd'; got {law!r}")
    src = load_dataset(transient)
    if src["meta"].get("kind") != "transient":
        raise DatasetError(f"{transient}: not a transient dataset")
    total = int(src["meta"]["n"])
    n = total if n is None else int(n)
    if not 1 <= n <= total:
        raise DatasetError(f"n = {n}: the transient dataset has {total} scenarios")
    man = {"format": DATASET_FORMAT, "kind": f"science-{law}", "n": n, "seed": int(seed),
           "chunk": int(chunk), "config_sha256": config_sha256(cfg),
           "source_sha256": src["meta"]["content_sha256"],
           "code_sha256": code_version()["source_sha256"]}
    extra_meta = {"input_names": list(SCIENCE_INPUT_NAMES),
                  "output_names": list(science_output_names(law)),
                  "e_measure": "mean geodesic angle over the final tail [deg]"}
    return run_chunks(f"science-{law}", cfg, n, out, man, extra_meta, _ARRAYS,
                      {"source": str(Path(transient).resolve()), "law": law}, seed=seed,
                      workers=workers, chunk=chunk, backend=backend, progress=progress,
                      on_chunk=on_chunk)
