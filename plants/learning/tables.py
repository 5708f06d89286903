r"""The paper's learning tables and figures, regenerated from datasets and predictors.

* Table ``tab:stats_dnn`` — mean, mode (centre of the fullest of 30 histogram bins), var,
  P1, max, P99 of ``k1, k2, e, E, T`` in the transient data, and the P99 of the DNN's
  predictions on the held-out scenarios;
* Table ``tab:omega_f`` — terminal rate ``ω(T)`` statistics [deg/s];
* mission compliance — the held-out scenarios re-simulated in closed loop with the DNN's
  ``(k1, k2, T)``: ``P99(e) < 0.09°`` and ``P99(E) < 0.5 J`` (``e``: geodesic angle θ);
* science — held-out MSE (normalised outputs) of the SMC vs PD predictors, their predicted
  gains and closed-loop ``(e, E)`` for two weight settings (Table ``tab:k_perf``), and the
  SMC Pareto front (PNG).

Examples
--------
>>> import numpy as np
>>> row = describe(np.array([1.0, 2.0, 2.0, 3.0]))
>>> row["mean"], row["max"]
(2.0, 3.0)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..attitude_loop import simulate_attitude
from ..controllers.attitude import LyapunovAttitude
from ..spacecraft import AttitudeDisturbance, AttitudeSensors
from .dataset import load_dataset
from .weights import load_npz
from .problems import ScienceProblem, along_run

__all__ = ["PAPER", "describe", "paper_tables"]

#: The paper's printed numbers (Tables tab:stats_dnn, tab:omega_f, tab:k_perf, §science).
PAPER: dict[str, Any] = {
    "stats": {  # mean, mode, var, P1, max, P99, DNN P99
        "k1": (0.1342, 0.085, 0.0070, 0.0244, 0.4998, 0.41, 0.5627),
        "k2": (0.2906, 0.25, 0.0077, 0.0926, 0.4998, 0.49, 0.7580),
        "e_deg": (0.0233, 0.015, 6.24e-4, 0.0035, 0.0990, 0.067, 0.0867),
        "E_J": (0.1349, 0.075, 0.0058, 0.0229, 0.6302, 0.37, 0.4695),
        "T_s": (48.0, 72, 326.46, 9.0, 72.0, 70.53, 129.26),
    },
    "omega_f": {  # mean (deg/s), var, P99, P1
        "w1": (1.03e-4, 0.0027, 0.1164, -0.0972),
        "w2": (-5.88e-4, 0.0023, 0.0592, -0.1927),
        "w3": (9.08e-5, 0.0034, 0.1211, -0.0938),
    },
    "mse": {"smc": 0.0124, "pd": 0.0434},
    "k_perf": {"pd": (0.2219, 0.0353, (0.1208, 0.3786)),
               "smc": (0.1738, 0.0066, (2.9947, 0.0193, 0.2601))},
}


def describe(x: NDArray[np.float64]) -> dict[str, float]:
    """Mean, mode (30-bin histogram), variance, P1, max and P99 of a sample."""
    x = np.asarray(x, dtype=float)
    h, edges = np.histogram(x, bins=30)
    j = int(np.argmax(h))
    return {"mean": float(x.mean()), "mode": float(0.5 * (edges[j] + edges[j + 1])),
            "var": float(x.var()), "P1": float(np.percentile(x, 1)), "max": float(x.max()),
            "P99": float(np.percentile(x, 99))}


def _closed_loop_transient(cfg: dict[str, Any], ds: dict[str, Any], rows: NDArray[np.int64],
                           k: NDArray[np.float64], T: NDArray[np.float64]
                           ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Re-simulate dataset rows with gains ``k`` (n, 2) for durations ``T``: ``(e, E)``."""
    t = cfg["transient"]
    s = cfg["scenario"]
    X = ds["X"][rows]
    run = simulate_attitude(
        LyapunovAttitude(1.0, 1.0), X[:, 0:4], X[:, 4:7], duration=t["T_hi"], dt=t["dt"],
        q_f=X[:, 10:14], w_f=X[:, 14:17], J=ds["J"][rows],
        disturbance=AttitudeDisturbance(0.0, s["torque_noise_max"]),
        sensors=AttitudeSensors(s["q_noise_max"], s["w_noise_max"]), record_every=1,
        gains=np.clip(k, t["k_lo"], t["k_hi"]), bias=ds["bias"][rows],
        streams=ds["streams"][rows])
    n = np.clip(np.round(np.clip(T, t["T_lo"], t["T_hi"]) / t["dt"]).astype(int), 1,
                run.rec.shape[1])
    Ecum, ang, _, _ = along_run(run, t["dt"])
    ar = np.arange(len(rows))
    return np.degrees(ang[ar, n]), Ecum[ar, n]


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def paper_tables(cfg: dict[str, Any], transient: str | Path, *, model: str | Path | None = None,
                 smc: str | Path | None = None, pd: str | Path | None = None,
                 out_dir: str | Path | None = None, seed: int = 0) -> tuple[str, list[Path]]:
    """Markdown tables beside the paper's numbers (and figures when ``out_dir`` is given).

    Parameters
    ----------
    cfg : dict
        The configuration the datasets were made with.
    transient : path
        Transient dataset.
    model : path, optional
        Transient f_θ (``.npz``); adds the DNN column and the compliance check.
    smc, pd : path, optional
        Science datasets; adds the science MSE, gains and the Pareto front.
    out_dir : path, optional
        Where ``learning_tables.md`` and the PNG figures go.
    seed : int
        Training seed of the science predictors.

    Returns
    -------
    (text, files)
    """
    ds = load_dataset(transient)
    names = ["k1", "k2", "e_deg", "E_J", "T_s"]
    cols = {"E_J": 0, "e_deg": 1, "k1": 2, "k2": 3, "T_s": 4}
    feas = ds["feasible"].astype(bool)
    Y = ds["Y"][feas]
    out: list[str] = []
    files: list[Path] = []
    w = load_npz(model) if model is not None else None
    test_rows = (np.asarray(w.meta.get("test_index", []), dtype=np.int64) if w is not None
                 else np.zeros(0, dtype=np.int64))
    pred = w.predict(ds["X"][test_rows]) if w is not None and test_rows.size else None
    out.append(f"### Data statistics and DNN predictions ({int(feas.sum())} feasible of "
               f"{feas.size} scenarios; DNN on {test_rows.size} held-out)\n")
    out.append("| y | Mean | Mode | Var | P1 | Max | P99 / DNN P99 | paper P99 / DNN |")
    out.append("|---|---|---|---|---|---|---|---|")
    for nm in names:
        d = describe(Y[:, cols[nm]])
        dnn = _fmt(float(np.percentile(pred[:, cols[nm]], 99))) if pred is not None else "–"
        p = PAPER["stats"][nm]
        out.append(f"| {nm} | {_fmt(d['mean'])} | {_fmt(d['mode'])} | {_fmt(d['var'])} | "
                   f"{_fmt(d['P1'])} | {_fmt(d['max'])} | {_fmt(d['P99'])} / {dnn} | "
                   f"{p[5]} / {p[6]} |")
    wT = np.degrees(ds["w_T"][feas])
    out.append("\n### Terminal rate statistics ω(T) [deg/s]\n")
    out.append("| | Mean | Var | P99 | P1 | paper mean / var / P99 / P1 |")
    out.append("|---|---|---|---|---|---|")
    for i in range(3):
        p = PAPER["omega_f"][f"w{i + 1}"]
        out.append(f"| ω_f{i + 1} | {_fmt(wT[:, i].mean())} | {_fmt(wT[:, i].var())} | "
                   f"{_fmt(np.percentile(wT[:, i], 99))} | {_fmt(np.percentile(wT[:, i], 1))} "
                   f"| {p[0]} / {p[1]} / {p[2]} / {p[3]} |")
    if pred is not None and w is not None:
        e, E = _closed_loop_transient(cfg, ds, test_rows, pred[:, 2:4], pred[:, 4])
        pe, pE = float(np.percentile(e, 99)), float(np.percentile(E, 99))
        out.append(f"\n### Mission compliance, {test_rows.size} held-out scenarios in closed "
                   f"loop with the DNN's (k1, k2, T)\n")
        out.append(f"- P99(e) = {pe:.4f}° ({'<' if pe < 0.09 else '≥'} 0.09°: "
                   f"{'pass' if pe < 0.09 else 'FAIL'}); e = geodesic angle θ at T "
                   f"(the paper's ‖q − q_f‖ is ≈ θ/2)")
        out.append(f"- P99(E) = {pE:.4f} J ({'<' if pE < 0.5 else '≥'} 0.5 J: "
                   f"{'pass' if pE < 0.5 else 'FAIL'}); paper: P99(e) = 0.067°, P99(E) = 0.37 J")
        rmse_T = float(np.sqrt(w.meta.get("test_mse", {}).get("T_s", 0.0)))
        Tm = np.minimum(pred[:, 4] + 2.0 * rmse_T, cfg["transient"]["T_hi"])
        e2, E2 = _closed_loop_transient(cfg, ds, test_rows, pred[:, 2:4], Tm)
        pe2, pE2 = float(np.percentile(e2, 99)), float(np.percentile(E2, 99))
        out.append(f"- with a duration margin, T = min(T̂ + 2·RMSE_T, T_hi) (RMSE_T = "
                   f"{rmse_T:.1f} s): P99(e) = {pe2:.4f}° ({'pass' if pe2 < 0.09 else 'FAIL'}),"
                   f" P99(E) = {pE2:.4f} J ({'pass' if pE2 < 0.5 else 'FAIL'})")
        out.append("- held-out MSE per output: " + ", ".join(
            f"{k} {v:.3g}" for k, v in w.meta.get("test_mse", {}).items()))
    if smc is not None and pd is not None:
        out.extend(_science(cfg, smc, pd, seed, out_dir, files))
    text = "\n".join(out) + "\n"
    if out_dir is not None:
        from ._io import atomic_write_bytes

        od = Path(out_dir)
        od.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(od / "learning_tables.md", text.encode())
        files.insert(0, od / "learning_tables.md")
    return text, files


def _science(cfg: dict[str, Any], smc: str | Path, pd: str | Path, seed: int,
             out_dir: str | Path | None, files: list[Path]) -> list[str]:
    from .train import train_science_predictor

    out = ["\n### Science phase: f_θ for SMC vs PD\n"]
    rows = []
    models = {}
    for law, path in (("smc", smc), ("pd", pd)):
        ds = load_dataset(path)
        w, res = train_science_predictor(ds, cfg, seed=seed)
        models[law] = (ds, w, res)
        rows.append(f"| {law.upper()} | {float(res.test_mse_scaled.mean()):.4f} | "
                    f"{PAPER['mse'][law]} |")
    out.append("| controller | held-out MSE (normalised outputs, mean) | paper |")
    out.append("|---|---|---|")
    out.extend(rows)
    out.append("\n### Predicted gains and closed-loop performance (science, held-out "
               "scenarios, mean)\n")
    out.append("| controller | weights (w_E, w_e) | e (deg) | E (J) | mean k̂ | paper e / E / k̂ |")
    out.append("|---|---|---|---|---|---|")
    for law in ("pd", "smc"):
        ds, w, res = models[law]
        te = res.test_idx
        if te.size == 0:
            continue
        X = ds["X"][te].copy()
        src_q, src_w = X[:, 0:4], X[:, 4:7]
        for wset in ((1.0, 0.5), (1.0, 1.5)):
            X[:, 7], X[:, 8] = wset
            k = w.predict(X)[:, 2:]
            pb = ScienceProblem(cfg, law, src_q, src_w, X[:, 10:14], X[:, 14:17],
                                ds["J"][te], ds["bias"][te], ds["streams"][te])
            E, e = pb.evaluate(k[:, None, :], np.arange(te.size))
            p = PAPER["k_perf"][law]
            out.append(f"| {law.upper()} | {wset} | {e.mean():.4f} | {E.mean():.3g} | "
                       f"{np.round(k.mean(axis=0), 4).tolist()} | {p[0]} / {p[1]} / "
                       f"{list(p[2])} |")
    if out_dir is not None:
        files.append(_pareto_png(models["smc"][0], Path(out_dir) / "smc_pareto.png"))
    return out


def _pareto_png(ds: dict[str, Any], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    F = ds["front_F"]
    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=120)
    for r in range(min(F.shape[0], 40)):
        f = F[r][np.all(np.isfinite(F[r]), axis=1)]
        ax.plot(f[:, 1], f[:, 0], ".-", ms=2, lw=0.5, color="0.75")
    f = F[0][np.all(np.isfinite(F[0]), axis=1)]
    ax.plot(f[:, 1], f[:, 0], "o-", ms=3, color="C0", label="scenario 0")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("e: mean error over the final tail [deg]")
    ax.set_ylabel("E [J]")
    ax.set_title(f"SMC Pareto fronts, NSGA-II ({min(F.shape[0], 40)} scenarios)", fontsize=10)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path
