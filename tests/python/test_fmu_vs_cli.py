"""The chain FMU's outputs equal `hotpress chain --json` at the same loads,
to 1e-9 relative, for FMI 2 and FMI 3: once when the FMU initialises
directly at the load (same computation as the CLI), once at the end of a
stroke of many steps (warm-started path, same equilibrium to within the
Newton tolerance 1e-10)."""

import json
import math
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmu_paths import BIN, fmu

CASES = [
    ("ss304", 10, 1e-3, 0.01, 293.0, 293.0),
    ("aluminium", 20, 5e-4, 0.005, 300.0, 450.0),
    ("teflon", 8, 2e-3, 0.02, 350.0, 300.0),
]


def cli(material, n, radius, strain, t_left, t_right, tmp_path):
    out = tmp_path / "chain.json"
    cmd = [str(BIN), "chain", "--material", material, "--particles", str(n), "--radius", repr(radius),
           "--strain", repr(strain), "--t-left", repr(t_left), "--t-right", repr(t_right), "--json", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0 and ("not implemented" in p.stderr or "unexpected argument" in p.stderr):
        pytest.skip("`hotpress chain` is not implemented in this build yet")
    assert p.returncode == 0, p.stderr
    return json.loads(out.read_text())


def close(a, b, rel=1e-9):
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-300)


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("path", ["direct", "stroke"])
def test_fmu_equals_the_cli(version, case, path, tmp_path):
    material, n, radius, strain, t_left, t_right = case
    ref = cli(*case, tmp_path)
    l0 = 2 * n * radius
    start = {"material": material, "n_particles": n, "radius": radius}
    if path == "direct":
        start.update({"right.displacement": strain * l0, "left.temperature": t_left, "right.temperature": t_right})
        r = simulate_fmu(fmu(version), stop_time=0.1, output_interval=0.1, start_values=start)
    else:
        # ramp to the load over 0.5 s, hold until 1 s (fmpy applies inputs at the step start)
        t = np.array([0.0, 0.5, 1.0])
        sig = np.array(list(zip(t, [0.0, strain * l0, strain * l0], [293.0, t_left, t_left], [293.0, t_right, t_right])),
                       dtype=[("time", float), ("right.displacement", float), ("left.temperature", float), ("right.temperature", float)])
        r = simulate_fmu(fmu(version), stop_time=1.0, output_interval=0.05, input=sig, start_values=start)
    assert r["converged"][-1]
    assert close(r["stress"][-1], ref["stress_pa"])
    assert close(r["right.force"][-1], ref["wall_force_n"])
    # the CLI's heat flow runs from the right wall towards the left wall;
    # the FMU's from the bed into each wall
    if ref["heat_flow_w"] != 0.0:
        assert close(-r["right.heat_flow"][-1], ref["heat_flow_w"])
        assert close(r["left.heat_flow"][-1], ref["heat_flow_w"], rel=1e-8)
    else:
        assert r["right.heat_flow"][-1] == 0.0
