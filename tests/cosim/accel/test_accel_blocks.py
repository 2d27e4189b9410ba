"""Every block type that got its kernel form last: compiled equals interpreted.

One diagram (one cold compile) holds them all: the generic sources and math (clock, sine,
ramp, product, lookup1d both ways, white_noise), the discrete linear blocks, the
disturbances (torque_steps, torque_noise), torque_from_speed, diff_drive_kinematic, the
fuzzy IN (table and exact inference) and RAC / AFC (ideal and delayed) with an inertia
input, one of them clipped by eq 15 so that the warning path runs in both modes. A
parameter change (the divisor's step time) reuses the compiled code for the error run.
"""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

import cosim  # noqa: E402
from cosim.errors import RunError  # noqa: E402
from cosim.recording import read_signals  # noqa: E402
from test_accel_core import assert_same  # noqa: E402

BLOCKS = """
name: accel-blocks
simulation: {step: 0.001, stop_time: 0.3, solver: rk4, seed: 7}
blocks:
  clk:   {type: clock}
  sn:    {type: sine, params: {amplitude: [0.5, 0.4], frequency: [2.0, 3.0],
                               phase: [0.0, 1.0], bias: [4.0, 3.0]}}
  rp:    {type: ramp, params: {slope: [0.5, -0.2], start_time: 0.05, initial: [1.0, 2.0]}}
  den:   {type: step, params: {time: 10.0, before: [2.0, 1.5], after: [0.0, 1.0]}}
  prod:  {type: product, params: {ops: "**/"}}
  lk:    {type: lookup1d, params: {breakpoints: [0, 1, 2, 3], values: [0, 1, 0.5, 2],
                                   extrapolation: linear}}
  lkc:   {type: lookup1d, params: {breakpoints: [0.05, 0.1, 0.2], values: [1, -1, 3]}}
  wn:    {type: white_noise, params: {std: [0.1, 0.2], mean: [1.0, 0.0]}}
  wn1:   {type: white_noise, params: {std: [0.3]}}
  dtf:   {type: discrete_transfer_fn, params: {num: [0.2], den: [1.0, -0.8]}}
  dtf2:  {type: discrete_transfer_fn, params: {num: [1.0, 0.5], den: [1.0, -0.3]}}
  dss:   {type: discrete_state_space, params: {A: [[0.9, 0.1], [0.0, 0.8]], B: [[0.0], [1.0]],
                                               C: [[1.0, 0.0]], D: [[0.5]], x0: [1.0, 0.0]}}
  steps: {type: torque_steps, params: {times: [0.05, 0.15], values: [[0.1, 0.2], [-0.1, 0.3]]}}
  tn:    {type: torque_noise, params: {std: [0.1, 0.05], mean: [0.0, 0.01]}}
  kin:   {type: diff_drive_kinematic, params: {pose0: [0.0, 0.0, -2.0]}}
  tfs:   {type: torque_from_speed, params: {noise_std: [0.01, 0.02]}}
  g:     {type: gain, params: {k: 2.0}}
  dm:    {type: demux, params: {sizes: [1, 1, 1]}}
  fz:    {type: fuzzy_inertia}
  fz0:   {type: fuzzy_inertia, params: {lut_points: 0, phi_unit: deg, wrap: true}}
  pref:  {type: constant, params: {value: [0.5, 0.2, 0.3]}}
  vref:  {type: constant, params: {value: [0.1, 0.0, 0.0]}}
  aref:  {type: constant, params: {value: [0.0, 0.0, 0.0]}}
  inq:   {type: step, params: {time: 0.15, before: [0.3, 0.3], after: [0.9, 0.1]}}
  rac1:  {type: rac, params: {inertia_source: input}}
  rac2:  {type: rac, params: {inertia_source: input, mapping: pseudo_inverse}}
  afc1:  {type: afc, params: {inertia_source: input}}
  afc2:  {type: afc, params: {inertia_source: input, form: delayed, filter_time_constant: 0.01}}
connections:
  - rp.y -> prod.u1
  - sn.y -> prod.u2
  - den.y -> prod.u3
  - prod.y -> lk.u
  - clk.y -> lkc.u
  - clk.y -> dtf.u
  - wn1.y -> dtf2.u
  - dtf.y -> dss.u
  - sn.y -> kin.wheel_speed
  - sn.y -> tfs.speed
  - kin.pose -> dm.u
  - dm.y3 -> fz.phi
  - dm.y3 -> fz0.phi
  - pref.y -> rac1.pose_ref
  - vref.y -> rac1.vel_ref
  - aref.y -> rac1.acc_ref
  - kin.pose -> rac1.pose
  - kin.velocity -> rac1.velocity
  - fz.inertia -> rac1.inertia
  - pref.y -> rac2.pose_ref
  - vref.y -> rac2.vel_ref
  - aref.y -> rac2.acc_ref
  - kin.pose -> rac2.pose
  - kin.velocity -> rac2.velocity
  - inq.y -> rac2.inertia
  - rac1.torque -> afc1.torque_cmd
  - tn.torque -> afc1.torque_meas
  - rac1.wheel_accel_cmd -> afc1.wheel_accel
  - fz0.inertia -> afc1.inertia
  - rac2.torque -> afc2.torque_cmd
  - steps.torque -> afc2.torque_meas
  - tfs.torque -> g.u
  - g.y -> afc2.wheel_accel
  - inq.y -> afc2.inertia
"""
SIGNALS = ["clk.y", "sn.y", "rp.y", "prod.y", "lk.y", "lkc.y", "wn.y", "dtf.y", "dtf2.y",
           "dss.y", "steps.torque", "tn.torque", "kin.pose", "kin.velocity",
           "kin.body_velocity", "kin.wheel_angle", "tfs.torque", "fz.inertia", "fz.saturated",
           "fz0.inertia", "fz0.saturated", "rac1.torque", "rac1.error", "rac2.torque",
           "afc1.torque", "afc1.current_cmd", "afc2.torque", "afc2.disturbance_est"]


@pytest.fixture(scope="module")
def diagram(tmp_path_factory):
    path = tmp_path_factory.mktemp("blocks") / "accel_blocks.yaml"
    path.write_text(BLOCKS + "record: {signals: [" + ", ".join(SIGNALS) + "]}\n")
    return str(path)


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("COSIM_ACCEL_CACHE", str(tmp_path_factory.getbasetemp() / "accel"))


def run(diagram, tmp_path, mode, *sets):
    trace = tmp_path / f"{mode}.mcap"
    summary = cosim.run(diagram, trace, overrides=[*sets, f"simulation.mode={mode}"],
                        writer="inline")
    return summary, read_signals(trace, None)


def test_every_block_compiled_equals_interpreted_and_warns_the_same(diagram, tmp_path):
    si, a = run(diagram, tmp_path, "interpreted")
    sa, b = run(diagram, tmp_path, "accelerated")
    assert sa.result.steps == si.result.steps == 301
    assert len(a) == len(SIGNALS)
    assert_same(a, b)
    # the seeded streams are not constant (the tables are read, not their last row)
    for topic in ("/wn/y", "/tn/torque", "/tfs/torque"):
        for values in a[topic].fields.values():
            assert len(np.unique(values)) > 250, topic
    clip = [w for w in si.result.warnings if "eq 15" in w]
    assert clip == [w for w in sa.result.warnings if "eq 15" in w]
    bounds = "outside eq 15's bounds [0.1344, 0.4702] kg m^2: clipped (warned once)"
    assert sorted(clip) == [f"afc2: AFC inertia input [0.9, 0.1] {bounds}",   # once each
                            f"rac2: RAC inertia input [0.9, 0.1] {bounds}"]


def test_division_by_zero_stops_both_modes_naming_the_input(diagram, tmp_path):
    why = {}
    for mode in ("interpreted", "accelerated"):
        with pytest.raises(RunError) as e:
            run(diagram, tmp_path, mode, "den.time=0.1")
        why[mode] = str(e.value)
    for text in why.values():
        assert "'prod'" in text and "division by zero" in text and "u3" in text
        assert "t=0.1" in text
