"""PNG figures in the manner of the paper's Figures 5-8, and the AFC residual against h.

matplotlib with the Agg backend (no display needed). Errors are plotted as |e| in mm on log
axes: the controllers' errors span ten decades. A diverged case has no curve, only a legend
entry saying when it diverged.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .metrics import tracking_error  # noqa: E402
from .results import CaseResult  # noqa: E402

COLORS = {"rac": "tab:red", "afc": "tab:blue", "rac_afc": "tab:green",
          "rac_afc_kf": "tab:purple", "rac_afc_delayed": "tab:orange"}
LINESTYLES = {"none": "--", "constant": ":", "harmonic": "-", "harmonic2": "-"}
DPI = 110


def _label(r: CaseResult, with_disturbance: bool = False) -> str:
    text = r.case.label if with_disturbance else r.case.controller_label
    return text if r.ok else f"{text} ({r.status_text()})"


def _abs_mm(e: np.ndarray) -> np.ndarray:
    a = np.abs(e) * 1e3
    return np.where(a > 0, a, np.nan)      # log axes: leave exact zeros out


def trajectory_panel(ax, results: Sequence[CaseResult], title: str) -> None:
    ref = next((r for r in results if len(r.t)), None)
    if ref is not None:
        ax.plot(ref.ref[:, 0], ref.ref[:, 1], color="black", lw=2.5, alpha=0.35,
                label="reference")
    for r in results:
        if r.ok:
            ax.plot(r.plant[:, 0], r.plant[:, 1], lw=1.0, color=COLORS.get(r.case.controller),
                    label=_label(r))
        else:
            ax.plot([], [], lw=1.0, ls=":", color=COLORS.get(r.case.controller), label=_label(r))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def error_panel(ax, results: Sequence[CaseResult], axis: int, title: str,
                with_disturbance: bool = False) -> None:
    """|e_x| (axis 0) or |e_y| (axis 1) in mm against time, log scale."""
    for r in results:
        color = COLORS.get(r.case.controller)
        ls = LINESTYLES.get(r.case.disturbance, "-") if with_disturbance else "-"
        if not r.ok or not len(r.t):
            ax.plot([], [], ls=":", color=color, label=_label(r, with_disturbance))
            continue
        e = tracking_error(r.ref, r.plant)[axis]
        ax.plot(r.t, _abs_mm(e), lw=0.8, ls=ls, color=color, label=_label(r, with_disturbance))
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"|e_{'xy'[axis]}| [mm]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def figure5(results: Sequence[CaseResult], zoom: Sequence[CaseResult], path: Path,
            title: str) -> Path:
    """(a) trajectories; (b) y errors, all; (c) y errors, zoom; (d) x all; (e) x zoom."""
    fig = plt.figure(figsize=(11, 12))
    gs = fig.add_gridspec(3, 2, height_ratios=[1.3, 1, 1])
    trajectory_panel(fig.add_subplot(gs[0, :]), results, f"(a) trajectory: {title}")
    error_panel(fig.add_subplot(gs[1, 0]), results, 1, "(b) y tracking error, all controllers")
    error_panel(fig.add_subplot(gs[1, 1]), zoom, 1, "(c) y tracking error, AFC and RAC-AFC")
    error_panel(fig.add_subplot(gs[2, 0]), results, 0, "(d) x tracking error, all controllers")
    error_panel(fig.add_subplot(gs[2, 1]), zoom, 0, "(e) x tracking error, AFC and RAC-AFC")
    return _save(fig, path)


def figure_trajectory_xy(results: Sequence[CaseResult], path: Path, title: str) -> Path:
    """Figures 6 and 7: (a) trajectories; (b) x errors; (c) y errors."""
    fig = plt.figure(figsize=(11, 9))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.3, 1])
    trajectory_panel(fig.add_subplot(gs[0, :]), results, f"(a) trajectory: {title}")
    error_panel(fig.add_subplot(gs[1, 0]), results, 0, "(b) x tracking error")
    error_panel(fig.add_subplot(gs[1, 1]), results, 1, "(c) y tracking error")
    return _save(fig, path)


def figure_errors(results: Sequence[CaseResult], path: Path, title: str) -> Path:
    """Figure 8 and the like: (a) x errors; (b) y errors, one curve per case, labelled with
    its disturbance (dashed: none, dotted: constant, solid: harmonic)."""
    fig, (ax, ay) = plt.subplots(1, 2, figsize=(11, 4.5))
    error_panel(ax, results, 0, f"(a) x tracking error, {title}", with_disturbance=True)
    error_panel(ay, results, 1, f"(b) y tracking error, {title}", with_disturbance=True)
    return _save(fig, path)


def figure_steps(table: dict[tuple[str, str], list[tuple[float, float]]], path: Path) -> Path:
    """Max position error against the step, one line per (controller, disturbance).

    ``table[(controller, disturbance)]`` = [(h [s], max error [m]), ...]."""
    fig, ax = plt.subplots(figsize=(7, 5))
    markers = {"constant": "o", "harmonic": "s", "none": "^"}
    for (ctrl, dist), pts in sorted(table.items()):
        pts = [(h, e) for h, e in pts if np.isfinite(e) and e > 0]
        if not pts:
            continue
        h, e = np.array(pts).T
        ax.plot(h * 1e3, e * 1e3, marker=markers.get(dist, "x"), color=COLORS.get(ctrl),
                ls="-" if dist == "harmonic" else "--", label=f"{ctrl}, {dist}")
    delayed = table.get(("rac_afc_delayed", "harmonic"))
    if delayed:
        h0, e0 = max(delayed)
        if np.isfinite(e0) and e0 > 0:
            hs = np.array([min(h for h, _ in delayed), h0])
            ax.plot(hs * 1e3, e0 * 1e3 * hs / h0, color="gray", lw=0.8, ls=":",
                    label="slope 1 (error ~ h)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("step h [ms]")
    ax.set_ylabel("max(|e_x|, |e_y|) [mm]")
    ax.set_title("AFC residual against the step size", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, path)
