"""The RAC-AFC loop of one wheel, linearised along the paper's path (docs/linearisation.md).

At chosen times of the case ``rac_afc_none`` (and ``rac_none`` for comparison) the diagram is
linearised from the right wheel's disturbance torque (``plant.disturbance[0]``) to its speed
and to the pose error. The loop's oscillatory poles are compared with the roots of the
designed error dynamics s^2 + K_d s + K_p (eq 13; K_p = 2, K_d = 1 in the study); the DC gain
from the disturbance to the position error shows what AFC rejects.

    python -m wmr_study.linear_loop            # the table of docs/linearisation.md
"""
from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

import cosim

from .cases import BY_NAME

TIMES = (3.0, 20.0, 40.0)
"""Linearisation times [s] on the path: the approach, inside the roundabout, near its exit."""
INPUT = "plant.disturbance[0]"
OUTPUTS = ("plant.wheel_speed[0]", "rac.error[0]", "rac.error[1]")
KP, KD = 2.0, 1.0


@dataclass(frozen=True)
class LoopPoles:
    case: str
    t: float
    poles: np.ndarray          # every eigenvalue of A
    oscillatory: np.ndarray    # the poles with positive imaginary part
    worst: float               # largest |p - p_design| / |p_design| over them
    dc_error: tuple[float, float]  # DC gain disturbance -> e_x, e_y [m / (N m)]


def design_poles(kp: float = KP, kd: float = KD) -> np.ndarray:
    """The roots of s^2 + K_d s + K_p, positive imaginary part first."""
    return np.array(sorted(np.roots([1.0, kd, kp]), key=lambda z: -z.imag))


def loop_poles(case: str = "rac_afc_none", t: float = 20.0) -> LoopPoles:
    """Linearise ``case`` at ``t`` and compare its oscillatory poles with the design."""
    lin = cosim.linear_model(BY_NAME[case].diagram(), t, [INPUT], list(OUTPUTS))
    poles = lin.eigenvalues()
    osc = np.array([p for p in poles if p.imag > 1e-9])
    target = design_poles()[0]
    worst = float(max(abs(p - target) for p in osc) / abs(target)) if osc.size else np.inf
    gain = lin.dc_gain()
    return LoopPoles(case, lin.t, poles, osc, worst, (float(gain[1, 0]), float(gain[2, 0])))


def table(cases=("rac_afc_none", "rac_none"), times=TIMES) -> str:
    """Markdown: per case and time, the oscillatory poles, their distance to the design and
    the DC gain of the disturbance on the position error."""
    target = design_poles()[0]
    lines = [f"design: s^2 + {KD:g} s + {KP:g} -> {target.real:.4f} +/- {target.imag:.4f}j",
             "", "| case | t [s] | oscillatory poles | max deviation | DC e_x, e_y [m/(N m)] |",
             "|---|---|---|---|---|"]
    for case in cases:
        for t in times:
            r = loop_poles(case, t)
            poles = ", ".join(f"{p.real:.4f} +/- {p.imag:.4f}j" for p in r.oscillatory)
            lines.append(f"| {case} | {r.t:g} | {poles} | {100 * r.worst:.1f} % | "
                         f"{r.dc_error[0]:.3g}, {r.dc_error[1]:.3g} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    print(table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
