"""Figures 7–8 of seed 000: the generated membership functions of dr_i and J_ij (matplotlib, Agg)."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from agents.fikm.generation import ElementModel
from fuzzy_envs.plotting import save_figure

__all__ = ["plot_membership_functions"]


def _partition(ax: plt.Axes, centers: np.ndarray, label: str) -> None:
    """Draw the triangular partition with the given centres (sets sum to one)."""
    for k, c in enumerate(centers):
        xs = [centers[max(k - 1, 0)], c, centers[min(k + 1, centers.size - 1)]]
        ys = [0.0 if k > 0 else 1.0, 1.0, 0.0 if k < centers.size - 1 else 1.0]
        ax.plot(xs, ys, color="k", lw=0.9)
    ax.set_ylim(0, 1.05)
    ax.set_xlim(centers[0], centers[-1])
    ax.set_xlabel(label)
    ax.set_ylabel("membership")
    ax.set_title(f"Generated membership functions ({centers.size} sets)")


def plot_membership_functions(model: ElementModel, path: str | os.PathLike[str]) -> Path:
    """Save Fig. 7 (sets of dr_i, [m]) and Fig. 8 (sets of J_ij, [m]) side by side to ``path``."""
    fig, (a7, a8) = plt.subplots(1, 2, figsize=(10, 3.5))
    _partition(a7, model.dr_centers, "dr_i [m]  (seed Fig. 7)")
    _partition(a8, model.j_centers, "J_ij [m]  (seed Fig. 8)")
    fig.tight_layout()
    return save_figure(fig, path, dpi=120)
