"""Plots of fuzzy partitions and control surfaces (matplotlib; safe under the ``Agg`` backend).

Nothing here selects a backend or calls ``plt.show()``: functions draw into a given (or new)
``Axes`` and return it, so scripts can save figures headless. The surface plot is the usual
way to inspect a 2-input fuzzy controller (Passino & Yurkovich 1998, sec. 2.3; seed 002 Fig. 2
shows the controller as a map from (e_p, e_v) to u).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from agents.fuzzy.variable import FuzzyVariable

__all__ = ["plot_control_surface", "plot_memberships"]


def _new_axes(projection: str | None = None) -> Any:
    from matplotlib.figure import Figure  # a bare Figure needs no GUI backend

    fig = Figure(figsize=(6.0, 4.0))
    return fig.add_subplot(1, 1, 1, projection=projection)


def plot_memberships(
    variable: FuzzyVariable, ax: Any | None = None, n_points: int = 501, unit: str = ""
) -> Any:
    """Draw every set of ``variable`` over its universe; returns the ``Axes``."""
    if not isinstance(variable, FuzzyVariable):
        raise TypeError(f"variable must be a FuzzyVariable, got {type(variable).__name__}")
    ax = ax if ax is not None else _new_axes()
    x = np.linspace(*variable.universe, n_points)
    mu = variable.memberships(x)
    for j, name in enumerate(variable.names):
        ax.plot(x, mu[:, j], label=name)
    ax.set_xlim(*variable.universe)
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlabel(f"{variable.name} [{unit}]" if unit else variable.name)
    ax.set_ylabel("membership")
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_control_surface(
    system: Callable[[ArrayLike], Any],
    x_range: tuple[float, float],
    y_range: tuple[float, float],
    ax: Any | None = None,
    n_grid: int = 41,
    labels: tuple[str, str, str] = ("x1", "x2", "y"),
    kind: str = "surface",
) -> Any:
    """Evaluate a 2-input system (any callable taking a batch ``(N, 2)``) on a grid and draw it.

    ``kind`` is ``"surface"`` (3-D) or ``"contour"`` (filled contours); returns the ``Axes``.
    """
    if kind not in ("surface", "contour"):
        raise ValueError(f"kind={kind!r} not supported; allowed: 'surface', 'contour'")
    gx, gy = np.meshgrid(np.linspace(*x_range, n_grid), np.linspace(*y_range, n_grid))
    z = np.asarray(system(np.column_stack([gx.ravel(), gy.ravel()])), dtype=np.float64).reshape(gx.shape)
    if kind == "surface":
        ax = ax if ax is not None else _new_axes("3d")
        ax.plot_surface(gx, gy, z, cmap="viridis", linewidth=0)
        ax.set_zlabel(labels[2])
    else:
        ax = ax if ax is not None else _new_axes()
        cs = ax.contourf(gx, gy, z, levels=20, cmap="viridis")
        ax.figure.colorbar(cs, ax=ax, label=labels[2])
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    return ax
