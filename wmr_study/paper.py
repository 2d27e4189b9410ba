"""The numbers the paper quotes for its simulation study, and why ours differ.

Each quote is in mm, as printed ("about", "in the region of", "maximum"). REASONS says
why ours differ, once per reason; docs/study.md gives the full argument.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Quote:
    x: float                 # mm
    y: float                 # mm
    wording: str             # how the paper states it
    source: str              # where
    reason: str              # key of REASONS: why ours differ


REASONS: dict[str, str] = {
    "path": "Our Figure 4(b) path is a reconstruction (its shape only; 0.5 m/s assumed). RAC's "
            "error is the Coriolis and inertia coupling its IN-times-acceleration torque map "
            "ignores, which grows with speed and curvature; the paper gives neither, so only "
            "the order of magnitude can match.",
    "unstoppable": "10^4 N m on a wheel of 0.34 kg m^2 is 3e4 rad/s^2, and RAC has no "
                   "disturbance compensation. Its error grows linearly with the amplitude (the "
                   "amplitude sweep below gives the error per N m and the amplitude that fits "
                   "the paper's 50 / 60 mm); at 10^4 N m the robot is thrown off the path and "
                   "the run diverges.",
    "loop": "Our ideal AFC solves the torque -> wheel-acceleration loop in every solver stage "
            "with the same IN as the outer loop, so the robot follows the commanded "
            "acceleration to the loop tolerance (1e-10) and rounding. The paper does not say "
            "how its Simulink loop was closed; a one-step delay leaves a residual of about h "
            "times the rate of change of the disturbance and Coriolis torques (see the step "
            "study), far above the paper's numbers under 10^4 N m. The paper's values lie "
            "between the two forms.",
    "experiment": "For scale only: the paper's Figure 16 is its experiment (another robot, "
                  "0.15 m/s). Our RAC acts on the KF pose from simulated sensors (LRF 10 mm, "
                  "camera 20 mm noise), so the robot tracks the KF's mm-level error; 1e-4 mm "
                  "is far below what such sensors resolve.",
}

SHORT: dict[str, str] = {
    "path": "reconstructed path and speed",
    "unstoppable": "10^4 N m without compensation",
    "loop": "ideal AFC loop solved exactly",
    "experiment": "experiment, not simulation",
}

PAPER: dict[str, Quote] = {
    "rac_none": Quote(30.0, 35.0, "about 30 / 35 mm", "Fig 5 text",
                      "path"),
    "rac_harmonic": Quote(50.0, 60.0, "about 50 / 60 mm", "Fig 7 text",
                          "unstoppable"),
    "afc_none": Quote(1e-2, 1e-2, "in the region of 1e-2 mm", "Fig 5 text", "loop"),
    "afc_harmonic": Quote(1e-2, 1e-2, "in the region of 1e-2 mm", "Fig 7 text", "loop"),
    "rac_afc_none": Quote(0.5e-4, 4e-4, "max 0.5e-4 / 4e-4 mm", "Fig 8, without disturbance",
                          "loop"),
    "rac_afc_harmonic": Quote(1e-3, 1e-3, "about 1e-3 mm or less", "Fig 7 text", "loop"),
    "rac_afc_harmonic2": Quote(2.5e-4, 5e-4, "max 2.5e-4 / 5e-4 mm", "Fig 8, with disturbance",
                               "loop"),
    "rac_afc_kf_none": Quote(7e-5, 6e-4, "max 7e-5 / 6e-4 mm (experiment)", "Fig 16",
                             "experiment"),
}
