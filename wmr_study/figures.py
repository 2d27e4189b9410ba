"""PNG figures in the manner of the paper's Figures 5-8, and the AFC residual against h.

matplotlib with the Agg backend (no display needed). As in the paper, errors are plotted
signed, in mm, on linear axes; because the controllers' errors span ten decades, each such
figure has a second one (``*_log.png``) with |e| on log axes. Trajectory rows have a zoom
panel around the worst error so the curves can be told apart; legends sit outside the
data. A diverged case has no curve, only a legend entry saying when it diverged.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .metrics import tracking_error  # noqa: E402
from .results import CaseResult  # noqa: E402

COLORS = {"rac": "tab:red", "afc": "tab:blue", "rac_afc": "tab:green",
          "rac_afc_kf": "tab:purple", "rac_afc_delayed": "tab:orange",
          "rac_afc_measured": "tab:brown"}
LINESTYLES = {"none": "--", "constant": ":", "harmonic": "-", "harmonic2": "-"}
DPI = 110


def _label(r: CaseResult, with_disturbance: bool = False) -> str:
    text = r.case.label if with_disturbance else r.case.controller_label
    return text if r.ok else f"{text} ({r.status_text()})"


def _abs_mm(e: np.ndarray) -> np.ndarray:
    a = np.abs(e) * 1e3
    return np.where(a > 0, a, np.nan)      # log axes: leave exact zeros out


def _outside_legend(ax, below: bool = False) -> None:
    if below:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                  frameon=False)
    else:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


def _worst(results: Sequence[CaseResult]):
    """(case, sample index, error) of the largest finite cross-track error (the part of e
    normal to the reference heading, the part that separates the paths) among the ok cases."""
    best = None
    for r in results:
        if not r.ok or not len(r.t):
            continue
        ex, ey = tracking_error(r.ref, r.plant)
        phi = r.ref[:, 2]
        e = np.abs(-np.sin(phi) * ex + np.cos(phi) * ey)
        if not np.isfinite(e).any():
            continue
        i = int(np.nanargmax(e))
        if best is None or e[i] > best[2]:
            best = (r, i, float(e[i]))
    return best


def _draw_paths(ax, results: Sequence[CaseResult]) -> None:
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


def trajectory_panel(ax, results: Sequence[CaseResult], title: str, zoom_ax=None) -> None:
    """The paths on the map (legend outside); with ``zoom_ax``, a zoom around the worst
    cross-track error (half-width 4 x that error, at least 1 cm) where the curves separate."""
    _draw_paths(ax, results)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    worst = _worst(results)
    if zoom_ax is None or worst is None:
        _outside_legend(ax)
        return
    r, i, e = worst
    cx, cy = r.ref[i, 0], r.ref[i, 1]
    half = max(4.0 * e, 0.01)
    ax.add_patch(matplotlib.patches.Rectangle((cx - half, cy - half), 2 * half, 2 * half,
                                              fill=False, ec="0.3", lw=0.8))
    _draw_paths(zoom_ax, results)
    for line in zoom_ax.lines:
        line.set_marker(".")
        line.set_markersize(2)
    zoom_ax.set_xlim(cx - half, cx + half)
    zoom_ax.set_ylim(cy - half, cy + half)
    zoom_ax.set_aspect("equal", adjustable="box")
    zoom_ax.set_title(f"zoom (box in the map) at the largest cross-track error, {e * 1e3:.3g} mm\n"
                      f"({r.case.controller_label}, t = {r.t[i]:.1f} s)", fontsize=9)
    zoom_ax.set_xlabel("x [m]")
    zoom_ax.grid(alpha=0.3)
    _outside_legend(zoom_ax, below=True)


def error_panel(ax, results: Sequence[CaseResult], axis: int, title: str,
                with_disturbance: bool = False, log: bool = False) -> None:
    """e_x (axis 0) or e_y (axis 1) in mm against time: signed and linear (as the paper's
    Figures 5-8), or ``log``: |e| on a log scale."""
    for r in results:
        color = COLORS.get(r.case.controller)
        ls = LINESTYLES.get(r.case.disturbance, "-") if with_disturbance else "-"
        if not r.ok or not len(r.t):
            ax.plot([], [], ls=":", color=color, label=_label(r, with_disturbance))
            continue
        e = tracking_error(r.ref, r.plant)[axis]
        ax.plot(r.t, _abs_mm(e) if log else e * 1e3, lw=0.8, ls=ls, color=color,
                label=_label(r, with_disturbance))
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"|e_{'xy'[axis]}| [mm]" if log else f"e_{'xy'[axis]} [mm]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    _outside_legend(ax, below=True)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def log_path(path: Path) -> Path:
    """The log |e| companion of a figure: ``fig5.png`` -> ``fig5_log.png``."""
    return path.with_name(f"{path.stem}_log{path.suffix}")


def figure5(results: Sequence[CaseResult], zoom: Sequence[CaseResult], path: Path,
            title: str, log: bool = False) -> Path:
    """(a) trajectories and a zoom; (b) y errors, all; (c) y errors, AFC and RAC-AFC;
    (d) x all; (e) x AFC and RAC-AFC. Signed linear errors; ``log``: |e| on log axes."""
    fig = plt.figure(figsize=(12, 13))
    gs = fig.add_gridspec(3, 2, height_ratios=[1.3, 1, 1])
    if not log:
        trajectory_panel(fig.add_subplot(gs[0, 0]), results, f"(a) trajectory: {title}",
                         zoom_ax=fig.add_subplot(gs[0, 1]))
    else:
        trajectory_panel(fig.add_subplot(gs[0, :]), results, f"(a) trajectory: {title}")
    error_panel(fig.add_subplot(gs[1, 0]), results, 1, "(b) y tracking error, all controllers",
                log=log)
    error_panel(fig.add_subplot(gs[1, 1]), zoom, 1, "(c) y tracking error, AFC and RAC-AFC",
                log=log)
    error_panel(fig.add_subplot(gs[2, 0]), results, 0, "(d) x tracking error, all controllers",
                log=log)
    error_panel(fig.add_subplot(gs[2, 1]), zoom, 0, "(e) x tracking error, AFC and RAC-AFC",
                log=log)
    return _save(fig, path)


def figure_trajectory_xy(results: Sequence[CaseResult], path: Path, title: str,
                         log: bool = False) -> Path:
    """Figures 6 and 7: (a) trajectories and a zoom; (b) x errors; (c) y errors."""
    fig = plt.figure(figsize=(12, 10))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.3, 1])
    if not log:
        trajectory_panel(fig.add_subplot(gs[0, 0]), results, f"(a) trajectory: {title}",
                         zoom_ax=fig.add_subplot(gs[0, 1]))
    else:
        trajectory_panel(fig.add_subplot(gs[0, :]), results, f"(a) trajectory: {title}")
    error_panel(fig.add_subplot(gs[1, 0]), results, 0, "(b) x tracking error", log=log)
    error_panel(fig.add_subplot(gs[1, 1]), results, 1, "(c) y tracking error", log=log)
    return _save(fig, path)


def figure_errors(results: Sequence[CaseResult], path: Path, title: str,
                  log: bool = False) -> Path:
    """Figure 8 and the like: (a) x errors; (b) y errors, one curve per case, labelled with
    its disturbance (dashed: none, dotted: constant, solid: harmonic)."""
    fig, (ax, ay) = plt.subplots(1, 2, figsize=(12, 5.5))
    error_panel(ax, results, 0, f"(a) x tracking error, {title}", with_disturbance=True,
                log=log)
    error_panel(ay, results, 1, f"(b) y tracking error, {title}", with_disturbance=True,
                log=log)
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
