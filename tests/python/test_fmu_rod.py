"""The rod FMU: fmpy drives it with input signals in FMI 2 and 3, and at a
load it equals `hotpress continuum --json` (same library, same start:
1e-12 relative; the rod converges to 1e-12)."""

import json
import math
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmu_paths import BIN, fmu

R = 3.175e-3


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("material,strain,t_right", [("ss304", 0.01, 400.0), ("teflon", 0.02, 330.0)])
def test_rod_fmu_equals_hotpress_continuum(version, material, strain, t_right, tmp_path):
    out = tmp_path / "rod.json"
    p = subprocess.run([str(BIN), "continuum", "--material", material, "--particles", "10", "--radius", repr(R),
                        "--strain", repr(strain), "--t-left", "293", "--t-right", repr(t_right), "--cells", "50",
                        "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    ref = json.loads(out.read_text())
    start = {"material": material, "cells": 50, "right.displacement": strain * 20 * R, "right.temperature": t_right}
    r = simulate_fmu(fmu(version, "hotpress_rod"), stop_time=0.1, output_interval=0.1, start_values=start)
    assert r["converged"][-1] and r["contact"][-1]
    assert math.isclose(r["stress"][-1], ref["stress_pa"], rel_tol=1e-12)
    assert math.isclose(r["right.force"][-1], ref["wall_force_n"], rel_tol=1e-12)
    assert math.isclose(-r["right.heat_flow"][-1], ref["heat_flow_w"], rel_tol=1e-12)


@pytest.mark.parametrize("version", [2, 3])
def test_rod_stroke_with_input_signals(version):
    t = np.linspace(0, 1, 11)
    sig = np.array(list(zip(t, 0.02 * 20 * R * t, 293 + 150 * t)),
                   dtype=[("time", float), ("right.displacement", float), ("right.temperature", float)])
    r = simulate_fmu(fmu(version, "hotpress_rod"), stop_time=1.0, output_interval=0.1, input=sig)
    assert all(r["converged"])
    assert np.all(np.diff(r["stress"][2:]) > 0)
    # steady heat: in at the hot end, out at the cold end
    assert math.isclose(r["left.heat_flow"][-1], -r["right.heat_flow"][-1], rel_tol=1e-9)


@pytest.mark.parametrize("version", [2, 3])
def test_rod_end_given_a_force_and_a_heat_flow(version, tmp_path):
    """The rod's right end given the force and heat flow `hotpress continuum`
    finds at a 1% stroke (`right.force_given`, `right.heat_flow_given`):
    the end goes to that stroke and temperature (`right.end_displacement`,
    `right.end_temperature`) to 1e-9, the rod's Newton tolerance of 1e-12
    on its residuals taken through its compliance, and ignores the
    displacement and temperature inputs its switches do not read."""
    out = tmp_path / "rod.json"
    strain, t_right = 0.01, 400.0
    p = subprocess.run([str(BIN), "continuum", "--material", "ss304", "--particles", "10", "--radius", repr(R),
                        "--strain", repr(strain), "--t-left", "293", "--t-right", repr(t_right), "--cells", "50",
                        "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    ref = json.loads(out.read_text())
    start = {"cells": 50, "right.force_given": True, "right.heat_flow_given": True,
             "right.applied_force": ref["wall_force_n"], "right.applied_heat_flow": -ref["heat_flow_w"],
             "right.displacement": 0.5 * strain * 20 * R, "right.temperature": 350.0}
    r = simulate_fmu(fmu(version, "hotpress_rod"), stop_time=0.1, output_interval=0.1, start_values=start)
    assert r["converged"][-1] and r["contact"][-1]
    assert math.isclose(r["right.end_displacement"][-1], strain * 20 * R, rel_tol=1e-9)
    assert math.isclose(r["right.end_temperature"][-1], t_right, rel_tol=1e-9)
    assert math.isclose(r["right.force"][-1], ref["wall_force_n"], rel_tol=1e-12)
    assert math.isclose(r["stress"][-1], ref["stress_pa"], rel_tol=1e-9)
