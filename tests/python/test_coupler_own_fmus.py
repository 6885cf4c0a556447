"""Our own chain FMU (FMI 2.0 and 3.0) through `hotpress sim` equals fmpy's
result for the same run (1e-12 relative to the signal's scale: same binary,
same inputs, so only a host difference could separate them)."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import simulate_fmu  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_own_chain_fmu_matches_fmpy(tmp_path, version):
    fmu_dir = Path(os.environ.get("HOTPRESS_FMU_DIR", ROOT / "target/fmu"))
    fmu = fmu_dir / version / "hotpress_chain.fmu"
    if not fmu.exists():
        pytest.skip(f"{fmu} not built (hotpress fmu --out target/fmu)")
    exe = os.environ.get("HOTPRESS_BIN", str(ROOT / "target/release/hotpress"))
    inp = tmp_path / "in.csv"
    # Wall moves into the bed by up to 2e-7 m over 1 s.
    inp.write_text("time,right.displacement\n0.0,0.0\n1.0,2e-7\n")
    out = tmp_path / "out.csv"
    p = subprocess.run([exe, "sim", str(fmu), "--stop-time", "1", "--step", "0.25",
                        "--input", str(inp), "--csv", str(out)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    ours = np.genfromtxt(out, delimiter=",", names=True)
    signals = np.array([(0.0, 0.0), (1.0, 2e-7)], dtype=[("time", np.float64), ("right.displacement", np.float64)])
    ref = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.25, input=signals)
    # genfromtxt drops dots from names; compare by position.
    assert len(ours.dtype.names) == len(ref.dtype.names)
    for a, b in zip(ours.dtype.names, ref.dtype.names):
        r = np.asarray(ref[b], dtype=float)
        scale = max(1.0, float(np.max(np.abs(r))))
        np.testing.assert_allclose(ours[a], r, rtol=0, atol=1e-12 * scale, err_msg=b)
    # Not trivially equal: the press loads the chain.
    assert np.max(ours["stress"]) > 0
