"""The Markdown report: error table, comparison with the paper, step study, figures.

``write_report(out_dir, results, step_results)`` draws the figures into ``out_dir`` and
writes ``out_dir/report.md``; numbers are in mm with three significant digits.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

from . import figures
from .cases import CONTROLLERS
from .metrics import loglog_slope
from .paper import PAPER, REASONS, SHORT
from .results import CaseResult
from .step_study import NAME as STEP_SWEEP, StepStudy

REPORT_NAME = "report.md"
FULL_RUN = 64.0     # s: the whole Figure 4(b) path (diagrams/paper/_base.yaml)


def fmt(v: float) -> str:
    """A length in mm, three significant digits."""
    if v is None or not math.isfinite(v):
        return "—"
    return f"{v:.3g}"


def fmt_ratio(r: float) -> str:
    if not math.isfinite(r):
        return "—"
    return f"{r:.1e}" if (r >= 1e4 or r < 1e-2) else f"{r:.2g}"


def _ratio(ours: float, paper: float) -> str:
    if not math.isfinite(ours) or paper <= 0:
        return "—"
    return fmt_ratio(ours / paper)


# ------------------------------------------------------------------------------- sections

def error_table(results: Mapping[str, CaseResult]) -> list[str]:
    lines = ["| case | controller | disturbance | max \\|e_x\\| [mm] | max \\|e_y\\| [mm] | "
             "RMS \\|e_x\\| [mm] | RMS \\|e_y\\| [mm] | run |",
             "|---|---|---|---:|---:|---:|---:|---|"]
    for name, r in results.items():
        if r.ok:
            mm = r.stats.as_mm()
            cells = [fmt(mm["max_x"]), fmt(mm["max_y"]), fmt(mm["rms_x"]), fmt(mm["rms_y"])]
            run = f"{r.stop_time:g} s, h = {r.step * 1e3:g} ms"
        else:
            cells = ["—"] * 4
            run = r.status_text()
        lines.append(f"| `{name}` | {r.case.controller_label} | {r.case.disturbance_label} | "
                     + " | ".join(cells) + f" | {run} |")
    return lines


def comparison(results: Mapping[str, CaseResult]) -> list[str]:
    rows = ["| case | paper (x / y) | where | ours max (x / y) [mm] | ours / paper (x / y) | why |",
            "|---|---|---|---|---|---|"]
    prose = []
    used: list[str] = []
    for name, q in PAPER.items():
        r = results.get(name)
        if r is None:
            continue
        if r.ok:
            mm = r.stats.as_mm()
            ours = f"{fmt(mm['max_x'])} / {fmt(mm['max_y'])}"
            ratio = f"{_ratio(mm['max_x'], q.x)} / {_ratio(mm['max_y'], q.y)}"
            prose.append(f"{r.case.label}: {ours} mm against the paper's {q.wording} "
                         f"(ours/paper {ratio})")
        else:
            ours, ratio = r.status_text(), "—"
            prose.append(f"{r.case.label}: {r.status_text()}, where the paper quotes {q.wording}")
        if q.reason not in used:
            used.append(q.reason)
        rows.append(f"| `{name}` | {q.wording} | {q.source} | {ours} | {ratio} | "
                    f"{SHORT[q.reason]} [{used.index(q.reason) + 1}] |")
    if len(rows) == 2:
        return ["No case with a number quoted by the paper was run."]
    notes = [f"{i + 1}. {REASONS[k]}" for i, k in enumerate(used)]
    return rows + ["", _summary(results) + " " + "; ".join(prose) + ".", "", "Why:", ""] + notes


AFC_FORMS = (("rac_afc", "ideal (solved loop)"), ("rac_afc_delayed", "delayed (one step)"),
             ("rac_afc_measured", "measured (K_t i, eq 30 filtered)"))
"""The AFC forms of RAC-AFC (eq 14): case prefix and column title."""
FORM_LABEL = dict(AFC_FORMS)


def _cell(r: CaseResult | None) -> str:
    if r is None:
        return "not run"
    if not r.ok:
        return r.status_text()
    return fmt(_max_err(r) * 1e3)


def afc_form_table(results: Mapping[str, CaseResult]) -> list[str]:
    """RAC-AFC's max error per disturbance, a column per AFC form, RAC beside it."""
    dists = [d for d in ("none", "constant", "harmonic_paper_scale", "harmonic")
             if any(f"{c}_{d}" in results for c, _ in AFC_FORMS)]
    if not dists:
        return []
    lines = ["## RAC-AFC by AFC form", "",
             "Max position error max(|e_x|, |e_y|) [mm] of RAC-AFC with each AFC form "
             "(docs/study.md), RAC alone for reference, and the ratio RAC / measured form "
             "(the paper's ordering RAC >> RAC-AFC holds where it is large).", "",
             "| disturbance | RAC | " + " | ".join(t for _, t in AFC_FORMS)
             + " | RAC / measured |", "|---|---:|" + "---:|" * len(AFC_FORMS) + "---:|"]
    from .cases import DISTURBANCES
    for d in dists:
        rac, meas = results.get(f"rac_{d}"), results.get(f"rac_afc_measured_{d}")
        ratio = (_max_err(rac) / _max_err(meas)) if rac is not None and meas is not None \
            and rac.ok and meas.ok else math.nan
        lines.append(f"| {DISTURBANCES[d]} | {_cell(rac)} | "
                     + " | ".join(_cell(results.get(f"{c}_{d}")) for c, _ in AFC_FORMS)
                     + f" | {fmt_ratio(ratio)} |")
    return lines


def harmonic_scale_table(results: Mapping[str, CaseResult]) -> list[str]:
    """Every controller under the 10^4 N m harmonic case and the paper-scale 0.24 N m one."""
    ctrls = [c for c in CONTROLLERS if f"{c}_harmonic_paper_scale" in results
             or f"{c}_harmonic" in results]
    if not ctrls:
        return []
    lines = ["## Harmonic disturbance: 10^4 N m and the paper-scale 0.24 N m", "",
             "Max position error max(|e_x|, |e_y|) [mm]. The paper quotes about 50 / 60 mm "
             "for RAC under its harmonic disturbance, which fits an amplitude of about "
             "0.24 N m (docs/study.md), not 10^4 N m.", "",
             "| controller | 1e4 sin t, 1e4 cos t N m | 0.24 sin t, 0.24 cos t N m | paper |",
             "|---|---:|---:|---|"]
    for c in ctrls:
        q = PAPER.get(f"{c}_harmonic")
        lines.append(f"| {CONTROLLERS[c]} | {_cell(results.get(f'{c}_harmonic'))} | "
                     f"{_cell(results.get(f'{c}_harmonic_paper_scale'))} | "
                     f"{q.wording if q else '—'} |")
    return lines


def _max_err(r: CaseResult | None) -> float:
    if r is None:
        return math.nan
    if not r.ok:
        return math.inf
    return max(r.stats.max_x, r.stats.max_y)


def _summary(results: Mapping[str, CaseResult]) -> str:
    """The paper's qualitative claim (RAC far behind AFC and RAC-AFC), checked on the cases."""
    parts, far = [], True
    for d in ("none", "constant", "harmonic"):
        rac, afc, both = (results.get(f"{c}_{d}") for c in ("rac", "afc", "rac_afc"))
        others = [x for x in (afc, both) if x is not None and x.ok]
        if rac is None or not others:
            continue
        best = min(_max_err(x) for x in others)
        if not rac.ok:
            parts.append(f"with {rac.case.disturbance_label} RAC {rac.status_text()} while the "
                         f"AFC-based controllers stay at {fmt(best * 1e3)} mm")
        else:
            ratio = _max_err(rac) / best
            far = far and ratio >= 100
            parts.append(f"with {rac.case.disturbance_label} RAC's error is "
                         f"{fmt_ratio(ratio)} times the best AFC-based one")
    if not parts:
        return "Case by case:"
    head = ("As in the paper, RAC is far behind the AFC-based controllers: " if far else
            "Unlike the paper, RAC is not far behind the AFC-based controllers in every case: ")
    return head + "; ".join(parts) + ". Case by case:"


def step_table(study: StepStudy) -> list[str]:
    """Rows of max error vs h per (AFC form, disturbance) of the step sweep, with the
    observed slope."""
    series = study.series
    hs = sorted({h for pts in series.values() for h, _ in pts}, reverse=True)
    lines = ["| AFC form | disturbance | " + " | ".join(f"h = {h * 1e3:g} ms" for h in hs)
             + " | slope d log e / d log h | observed |",
             "|---|---|" + "---:|" * len(hs) + "---:|---|"]
    for (c, d), pts in series.items():
        pts = dict(pts)
        slope = loglog_slope(list(pts), list(pts.values()))
        cells = [fmt(pts[h] * 1e3) if h in pts else "—" for h in hs]
        lines.append(f"| {FORM_LABEL.get(c, c)} | {d} | " + " | ".join(cells)
                     + f" | {fmt(slope)} | {_scaling(slope, pts)} |")
    return lines


def _scaling(slope: float, pts: dict[float, float]) -> str:
    errs = [e for e in pts.values() if math.isfinite(e)]
    if not errs or not math.isfinite(slope):
        return "—"
    if abs(slope - 1.0) < 0.3:
        text = "error ~ h"
    elif abs(slope) < 0.3:
        text = "independent of h"
    else:
        text = f"error ~ h^{slope:.1f}"
    if max(errs) < 1e-8:      # below 1e-5 mm
        text += ", below 1e-5 mm (loop tolerance and rounding)"
    return text


# ------------------------------------------------------------------------------- writer

def _group(results: Mapping[str, CaseResult], disturbance: str, controllers=None):
    ctrls = controllers or CONTROLLERS
    return [results[f"{c}_{disturbance}"] for c in ctrls if f"{c}_{disturbance}" in results]


def draw_figures(out_dir: Path, results: Mapping[str, CaseResult],
                 series: dict | None) -> list[tuple[str, str]]:
    """(file name, caption) of every figure drawn."""
    out: list[tuple[str, str]] = []
    def both(draw, name: str, caption: str, *args) -> None:
        """The signed linear figure (as the paper's) and its log |e| companion."""
        draw(*args, out_dir / name)
        draw(*args, figures.log_path(out_dir / name), log=True)
        out.append((name, caption))
        out.append((figures.log_path(Path(name)).name, caption + ", |e| on log axes"))

    none = _group(results, "none")
    if none:
        zoom = _group(results, "none", ("afc", "rac_afc"))
        both(lambda p, log=False: figures.figure5(none, zoom, p, "no disturbance", log=log),
             "fig5_no_disturbance.png", "Figure 5: all controllers without disturbance")
    const = _group(results, "constant")
    if const:
        both(lambda p, log=False: figures.figure_trajectory_xy(
            const, p, "constant disturbance 0.1 N m on both wheels", log=log),
            "fig6_constant.png", "Figure 6: constant disturbance 0.1 N m")
    harm = _group(results, "harmonic", ("afc", "rac_afc", "rac"))
    if harm:
        both(lambda p, log=False: figures.figure_trajectory_xy(
            harm, p, "harmonic disturbance 1e4 sin t, 1e4 cos t N m", log=log),
            "fig7_harmonic.png", "Figure 7: AFC and RAC-AFC under the harmonic disturbance "
                                 "(RAC for reference)")
    paper_scale = _group(results, "harmonic_paper_scale",
                         ("rac", "afc", "rac_afc", "rac_afc_measured"))
    if paper_scale:
        both(lambda p, log=False: figures.figure_trajectory_xy(
            paper_scale, p, "harmonic disturbance 0.24 sin t, 0.24 cos t N m (paper scale)",
            log=log), "fig7_harmonic_paper_scale.png",
            "Figure 7 at the paper-scale amplitude 0.24 N m")
    fig8 = [results[n] for n in ("rac_afc_none", "rac_afc_harmonic2") if n in results]
    if fig8:
        both(lambda p, log=False: figures.figure_errors(fig8, p, "RAC-AFC", log=log),
             "fig8_rac_afc.png", "Figure 8: RAC-AFC without and with the disturbance "
                                 "1e4 cos t, 1e4 sin(t + pi/2) N m")
    others = [r for d in ("none", "constant", "harmonic")
              for r in _group(results, d, ("rac_afc_kf", "rac_afc_delayed",
                                           "rac_afc_measured"))]
    if others:
        both(lambda p, log=False: figures.figure_errors(
            others, p, "RAC-AFC-KF, delayed and measured AFC", log=log),
            "fig_kf_delayed.png", "RAC-AFC-KF and RAC-AFC with the delayed and the measured "
                                  "AFC under each disturbance (dashed: none, dotted: constant, "
                                  "solid: harmonic)")
    if series:
        figures.figure_steps(series, out_dir / "fig_afc_residual_vs_step.png")
        out.append(("fig_afc_residual_vs_step.png", "AFC residual against the step size"))
    return out


def roundabout_section(runs, results: Mapping[str, CaseResult]) -> list[str]:
    """The roundabout runs (Figure 15): tracking errors against the paper-study KF case."""
    lines = ["## The roundabout run (Figure 15)", "",
             "The laser-simulator path through the roundabout (docs/roundabout.md), driven by "
             "RAC-AFC with fuzzy IN and the Kalman filter over noisy sensors. Tracking error "
             "e = ref - plant (point P); KF error = KF estimate - plant.", "",
             r"| run | duration [s] | max \|e\| [mm] | RMS \|e\| [mm] | max off the planned "
             "path [mm] | KF error RMS [mm] | fuzzy IN saturated [% of samples] |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name, _, n in runs:
        sat = n.get("in_saturated_share", float("nan"))
        lines.append(f"| `{name}` | {n['duration_s']:.1f} | {fmt(n['tracking_max_norm_mm'])} | "
                     f"{fmt(n['tracking_rms_norm_mm'])} | {fmt(n['path_max_mm'])} | "
                     f"{fmt(n.get('kf_rms_norm_mm', float('nan')))} | "
                     f"{'—' if math.isnan(sat) else f'{100 * sat:.1f}'} |")
    lines += ["", "Fuzzy IN saturated: the share of recorded samples in which the heading "
              "(KF estimate, relative to the entry heading, radians; docs/robot-model.md) lies "
              "beyond Table 1's outer peaks, so IN sits at an outer value (`fuzzy.saturated`)."]
    kf = results.get("rac_afc_kf_constant") or results.get("rac_afc_kf_none")
    if kf is not None and kf.ok:
        e = max(kf.stats.max_x, kf.stats.max_y) * 1e3
        worst = max(n["tracking_max_norm_mm"] for _, _, n in runs)
        lines += ["", f"The paper-study RAC-AFC-KF case (`{kf.name}`) has max error {fmt(e)} mm "
                  f"per axis; the roundabout run's largest is {fmt(worst)} mm: the same order, "
                  "not set by the path (the error decomposition names its sources)."]
    for name, png, _ in runs:
        lines += ["", f"![Figure 15: {name}]({png})", "",
                  f"*Figure 15: map, planned path, sensor path before the KF, KF path and "
                  f"driven (AFC) path of `{name}`, with a zoom at the largest KF error.*"]
    return lines


DRAWN_CONTROLLERS = ("rac", "afc", "rac_afc", "rac_afc_kf")


def diagram_pictures(out_dir: Path) -> list[str]:
    """The block diagram of each controller (as the paper shows its Simulink models), drawn
    by ``cosim draw`` from the shipped diagrams into ``diagram_<controller>.svg``."""
    from cosim import draw_diagram
    from .cases import diagram_dir
    lines = ["## The controllers' block diagrams", "",
             "Drawn by `cosim draw` from `diagrams/paper/<controller>_none.yaml`: sample-time "
             "colours, algebraic loops on yellow, one-step delays (z^-1) and held signals "
             "(ZOH) as `cosim explain` reports them (docs/drawing.md).", ""]
    for c in DRAWN_CONTROLLERS:
        name = f"diagram_{c}.svg"
        draw_diagram(diagram_dir() / f"{c}_none.yaml", Path(out_dir) / name)
        lines += [f"![{CONTROLLERS[c]}]({name})", "", f"*{CONTROLLERS[c]}: the block diagram.*",
                  ""]
    return lines


def write_report(out_dir: Path, results: Mapping[str, CaseResult],
                 steps: StepStudy | None = None, *, source: str = "",
                 roundabout=(), extra: Mapping[str, list[str]] | None = None) -> Path:
    """Write report.md (and the figures); ``extra``: sections by name (table3,
    decomposition, the check sweeps of :mod:`.checks`) and, with "numbers", ``numbers.md``:
    the tables docs/study.md includes (``python -m wmr_study.numbers`` copies it there)."""
    extra = dict(extra or {})
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = ["# The paper's controller comparison, reproduced", ""]
    if source:
        lines += [source, ""]
    runs = sorted({(r.step, r.stop_time) for r in results.values() if r.ok})
    setting = ", ".join(f"{st:g} s at h = {h * 1e3:g} ms" for h, st in runs) or "—"
    lines += [f"Runs: {setting}; solver and path as in `diagrams/paper/_base.yaml`. Error "
              "e = ref.pose[0:2] - plant.pose[0:2] (position of the point P, a distance d "
              "ahead of the axle), from the traces (one sample every `record.every`). See "
              "docs/study.md for what each controller is and why the numbers differ from "
              "the paper's.", "",
              "## Tracking errors", ""]
    lines += error_table(results)
    short = sorted({r.stop_time for r in results.values() if r.ok and r.stop_time < FULL_RUN})
    if short:
        lines += ["", f"Runs of {', '.join(f'{s:g}' for s in short)} s cover only the start of "
                  f"the {FULL_RUN:g} s path: their maxima are not comparable with the paper's."]
    lines += ["", "## Against the paper", ""]
    lines += comparison(results)
    for section in (afc_form_table(results), harmonic_scale_table(results)):
        if section:
            lines += [""] + section
    series = None
    if steps is not None and steps.series:
        series = steps.series
        lines += ["", "## AFC residual against the step size", "",
                  "Max position error max(|e_x|, |e_y|) in mm of RAC-AFC with each AFC form, "
                  f"runs of {steps.stop_time:g} s: the sweep `diagrams/sweeps/{STEP_SWEEP}.yaml` "
                  "(`cosim sweep`; its table is `sweeps/afc_step/results.csv` in the report "
                  "folder). The measured form "
                  "(torque K_t i and eq 30's filtered encoder acceleration, both delayed by "
                  "the filter) is set by its filter, not by h. The delayed form feeds "
                  "forward the previous step's estimate, so its residual is the change of the "
                  "disturbance (and of the Coriolis torques) over about one step: error ~ h. "
                  "The ideal form solves the loop to a tolerance relative to the loop's "
                  "largest signal (1e-10 x 1e4 N m under the harmonic disturbance) starting "
                  "from the previous step's solution: its residual is many orders smaller and "
                  "also shrinks with h (docs/study.md).", ""]
        lines += step_table(steps)
    if roundabout:
        lines += [""] + roundabout_section(roundabout, results)
    for name in ("rac_amplitude", "afc_floor", "afc_measured", "decomposition", "table3"):
        if extra.get(name):
            lines += [""] + extra[name]
    lines += [""] + diagram_pictures(out_dir)
    figs = draw_figures(out_dir, results, series)
    if figs:
        lines += ["", "## Figures", ""]
        for name, caption in figs:
            lines += [f"![{caption}]({name})", "", f"*{caption}.*", ""]
    traces = [(n, r.trace) for n, r in results.items() if r.trace]
    if traces:
        lines += ["", "## Traces", "",
                  "MCAP files (open them in Foxglove; `cosim trace info` lists the channels):", ""]
        for n, t in traces:
            lines.append(f"- `{n}`: `{_rel(t, out_dir)}`")
    path = out_dir / REPORT_NAME
    path.write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")
    if "numbers" in extra:
        from .numbers import NUMBERS_NAME, numbers_markdown
        (out_dir / NUMBERS_NAME).write_text(numbers_markdown(lines), encoding="utf-8")
    return path


def _rel(path: str, base: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(base.resolve()))
    except ValueError:
        return str(path)
