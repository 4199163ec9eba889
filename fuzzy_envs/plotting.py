"""Matplotlib figures of recorded episodes (Agg backend; files written atomically)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

from fuzzy_envs.io import atomic_path

if "MPLBACKEND" not in os.environ and not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")  # headless: never try a GUI backend; a user's own choice is left alone
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from fuzzy_envs.trajectory import Trajectory


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Save ``fig`` via a temporary file and a rename, then close it."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return Path(path)


def plot_tracking(curves: Mapping[str, Trajectory], path: str | Path, title: str = "", unit: str = "") -> Path:
    """Per joint: desired vs actual position, tracking error and applied input, one line per policy
    (Cartesian episodes: the end-effector error norm and the joint increments instead)."""
    first = next(iter(curves.values()))
    if first.q_ref.size == 0 and "ee_pos" in first.extra:
        return plot_cartesian(curves, path, title)
    n = first.q.shape[1]
    fig, axes = plt.subplots(3, n, figsize=(5.2 * n, 8.0), sharex=True, squeeze=False)
    for j in range(n):
        ax_q, ax_e, ax_u = axes[0, j], axes[1, j], axes[2, j]
        ax_q.plot(first.t, np.degrees(first.q_ref[:, j]), "k--", lw=1.2, label="reference")
        for name, tr in curves.items():
            ax_q.plot(tr.t, np.degrees(tr.q[:, j]), lw=1.0, label=name)
            ax_e.plot(tr.t, np.degrees(tr.error[:, j]), lw=1.0, label=name)
            ax_u.plot(tr.t, tr.applied[:, j], lw=0.8, label=name)
        ax_q.set_ylabel(f"q{j + 1} [deg]")
        ax_e.set_ylabel(f"error q{j + 1} [deg]")
        ax_u.set_ylabel(f"input {j + 1} {unit}".strip())
        ax_u.set_xlabel("t [s]")
        for ax in (ax_q, ax_e, ax_u):
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def plot_cartesian(curves: Mapping[str, Trajectory], path: str | Path, title: str = "") -> Path:
    """Cartesian episodes: ‖x_ref − x‖ [mm] on a log scale and the applied joint increments [rad]."""
    fig, (ax_e, ax_u) = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True)
    for name, tr in curves.items():
        err = np.linalg.norm(tr.extra["ee_ref"] - tr.extra["ee_pos"], axis=1)
        ax_e.semilogy(tr.t, 1e3 * np.maximum(err, 1e-9), lw=1.0, label=name)
        ax_u.plot(tr.t, tr.applied, lw=0.6)
    ax_e.axhline(1.0, color="k", ls=":", lw=0.8)
    ax_e.set_ylabel("Cartesian error [mm]")
    ax_u.set_ylabel("Δq per step [rad]")
    ax_u.set_xlabel("t [s]")
    for ax in (ax_e, ax_u):
        ax.grid(alpha=0.3)
    ax_e.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def plot_phase(curves: Mapping[str, Trajectory], path: str | Path, dt: float, title: str = "") -> Path:
    """Phase plots (error vs error rate) per joint, as in seed 002's Figs. 6 and 9."""
    first = next(iter(curves.values()))
    n = first.q.shape[1]
    fig, axes = plt.subplots(1, n, figsize=(5.0 * n, 4.0), squeeze=False)
    for j in range(n):
        for name, tr in curves.items():
            de = np.gradient(tr.error[:, j], dt)
            axes[0, j].plot(tr.error[:, j], de, lw=0.8, label=name)
        axes[0, j].set_xlabel(f"e{j + 1} [rad]")
        axes[0, j].set_ylabel(f"de{j + 1}/dt [rad/s]")
        axes[0, j].grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)
