"""The FMU examples run and produce their table and plot."""

import csv
import pathlib
import os
import subprocess
import sys

from fmu_paths import ROOT, fmu


def run(script, *args, tmp_path):
    env = dict(os.environ)
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / script), *args],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_press_stroke_writes_plot_and_table(tmp_path):
    out = run("press_stroke.py", "--fmu", fmu(2), "--steps", "20", "--out", str(tmp_path / "p.png"), tmp_path=tmp_path)
    assert "all converged: True" in out
    rows = list(csv.DictReader(open(tmp_path / "p.csv")))
    assert len(rows) == 21
    stress = [float(r["stress_pa"]) for r in rows]
    assert stress[-1] > stress[len(stress) // 2] > 0
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_system_study_runs_on_a_dask_local_cluster(tmp_path):
    out = run("system_study.py", "--fmu", fmu(3), "--quick", "--out", str(tmp_path / "s.png"), tmp_path=tmp_path)
    assert "LocalCluster of 2 workers" in out and "all converged: True" in out
    rows = list(csv.DictReader(open(tmp_path / "s.csv")))
    assert len(rows) == 8
    # hotter walls expand the particles: more stress at the same stroke
    by = {(r["material"], float(r["t_hot_k"]), float(r["strain"])): float(r["stress_pa"]) for r in rows}
    for m in ("ss304", "aluminium"):
        assert by[(m, 473.0, 0.01)] > by[(m, 293.0, 0.01)]


def test_force_press_drives_the_rod_by_its_force(tmp_path):
    """The rod pressed by a force ramp (`right.force_given`): the force it
    reports is the ramp's (a step late, as every fmpy input; 1e-12), and
    the stroke grows with it."""
    rod = str(pathlib.Path(fmu(2)).with_name("hotpress_rod.fmu"))
    out = run("force_press.py", "--fmu", rod, "--steps", "20", "--out", str(tmp_path / "f.png"), tmp_path=tmp_path)
    assert "all converged: True" in out
    rows = list(csv.DictReader(open(tmp_path / "f.csv")))
    assert len(rows) == 21
    force = [float(r["force_n"]) for r in rows]
    strain = [float(r["strain"]) for r in rows]
    for k in range(1, len(rows)):
        applied = 2000.0 * (0.01 + 0.99 * float(rows[k - 1]["time_s"]))
        assert abs(force[k] - applied) <= 1e-12 * applied, (k, force[k], applied)
    assert all(b > a for a, b in zip(strain[1:], strain[2:])) and strain[1] > 0
    assert (tmp_path / "f.png").stat().st_size > 10_000
