"""Figures of one closed-loop run (matplotlib, Agg): phase timeline, pointing error, torque,
energy.  Each figure has a whole-mission panel (time in days) and a zoom on the first
``zoom_s`` seconds after commissioning, where the slews and the first science target are.

Without matplotlib, :func:`write_figures` returns an empty list (the CLI says so).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from tafsm.exact import parse_frac

__all__ = ["write_figures"]


def _phase_steps(run: Any) -> tuple[list[float], list[int], list[str]]:
    names = list(run.bindings.get("phases", {}))
    ts, ys = [], []
    for p in run.phases:
        ts += [float(parse_frac(p["t_enter"])), float(parse_frac(p["t_exit"]))]
        y = names.index(p["location"]) if p["location"] in names else -1
        ys += [y, y]
    return ts, ys, names


def write_figures(run: Any, out_dir: str, zoom_s: float = 2500.0) -> list[str]:
    """Write ``timeline.png``, ``pointing.png``, ``torque.png``, ``energy.png`` (and, for the
    AUV pair, ``formation.png``) into ``out_dir``; returns the paths written (empty without
    matplotlib)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    os.makedirs(out_dir, exist_ok=True)
    day = 86400.0
    ts, ys, names = _phase_steps(run)
    t0 = next((float(parse_frac(p["t_exit"])) for p in run.phases
               if p["location"] == "Commissioning"), 0.0)
    s = run.samples
    paths = []

    def save(fig: Any, name: str) -> None:
        p = os.path.join(out_dir, name)
        tmp = p + ".tmp.png"
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        os.replace(tmp, p)
        paths.append(p)

    zoom = (s["t"] >= t0) & (s["t"] <= t0 + zoom_s)
    # timeline
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.5))
    ax[0].step(np.array(ts) / day, ys, where="post")
    ax[0].set_xlabel("mission time [days]")
    ax[1].step(np.array(ts) - t0, ys, where="post")
    ax[1].set_xlim(0, zoom_s)
    ax[1].set_xlabel("time after commissioning [s]")
    for a in ax:
        a.set_yticks(range(len(names)))
        a.set_yticklabels(names, fontsize=7)
        a.grid(alpha=0.3)
    ax[0].set_title(f"{run.model}: supervisor phases (seed {run.seed})")
    fig.tight_layout()
    save(fig, "timeline.png")
    # pointing
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.5))
    ok = s["pointing_deg"] > 0
    ax[0].semilogy(s["t"][ok] / day, s["pointing_deg"][ok], ".", ms=1)
    z = zoom & ok
    ax[1].semilogy(s["t"][z] - t0, s["pointing_deg"][z], lw=0.8)
    for a in ax:
        a.axhline(0.18, color="r", lw=0.8, ls="--", label="0.18° (accuracy_lost)")
        a.set_ylabel("pointing error [deg]")
        a.grid(alpha=0.3)
    ax[0].set_xlabel("mission time [days]")
    ax[1].set_xlabel("time after commissioning [s]")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    save(fig, "pointing.png")
    # torque
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.5))
    ax[0].plot(s["t"] / day, np.linalg.norm(s["tau"], axis=1), ".", ms=1)
    ax[0].set_yscale("log")
    for i in range(3):
        ax[1].plot(s["t"][zoom] - t0, s["tau"][zoom, i], lw=0.8, label=f"τ{i + 1}")
    ax[0].set_ylabel("|τ| [N·m]")
    ax[1].set_ylabel("τ [N·m]")
    ax[0].set_xlabel("mission time [days]")
    ax[1].set_xlabel("time after commissioning [s]")
    ax[1].legend(fontsize=7)
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, "torque.png")
    # energy (per phase, cumulative)
    fig, ax = plt.subplots(figsize=(9, 3.5))
    te = [float(parse_frac(p["t_exit"])) for p in run.phases]
    ce = np.cumsum([p["energy_J"] for p in run.phases])
    ax.step(np.array(te) / day, ce, where="post")
    ax.set_xlabel("mission time [days]")
    ax.set_ylabel("cumulative control energy ∫|τᵀω|dt [J]")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, "energy.png")
    fe = s.get("formation_error_m")
    if fe is not None and np.isfinite(fe).any():  # the AUV pair
        fig, ax = plt.subplots(figsize=(9, 3.5))
        ok = np.isfinite(fe)
        ax.semilogy(s["t"][ok], fe[ok], lw=0.8)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("formation error |p_F − p_L − d| [m]")
        for t_, y_ in zip(ts[::2], ys[::2]):
            ax.axvline(t_, color="0.7", lw=0.5)
            ax.text(t_, float(np.nanmax(fe)), names[y_] if 0 <= y_ < len(names) else "?",
                    fontsize=6, rotation=90, va="top")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        save(fig, "formation.png")
    return paths
