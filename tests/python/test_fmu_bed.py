"""Scene FMUs (`hotpress fmu build SCENE`): fmpy validates them, simulate_fmu
runs them with input signals, and their outputs equal `hotpress bed` on the
same scene at the same loads. The FMU makes the same `Bed::advance` calls as
the CLI (same loads, same increments), so the numbers are the same to the
bit; the comparison allows 1e-12 relative only for the JSON round trip
(serde_json writes shortest round-trip decimals, so it is exact in practice)."""

import json
import math
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from fmu_paths import BIN

SCENES = pathlib.Path(__file__).resolve().parents[2] / "fmu" / "tests" / "scenes"
WALLS_2D = ["left", "right", "bottom", "top"]


def build(scene, version, out_dir):
    out = out_dir / f"{pathlib.Path(scene).stem}_fmi{version}.fmu"
    p = subprocess.run([str(BIN), "fmu", "build", str(SCENES / scene), "--out", str(out), "--fmi", str(version)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return str(out)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("scene_fmus")
    return {(s, v): build(s, v, d) for s in ["lattice_2d.toml", "lattice_3d.toml"] for v in [2, 3]}


def close(a, b, rel=1e-12):
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-300)


@pytest.mark.parametrize("scene", ["lattice_2d.toml", "lattice_3d.toml"])
@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_validates_the_scene_fmu(fmus, scene, version):
    assert validate_fmu(fmus[(scene, version)]) == []
    md = read_model_description(fmus[(scene, version)])
    names = {v.name: v for v in md.modelVariables}
    walls = WALLS_2D if scene == "lattice_2d.toml" else ["left", "right", "front", "back", "bottom", "top"]
    for w in walls:
        assert names[f"{w}.displacement"].causality == "input" and names[f"{w}.displacement"].unit == "m"
        assert names[f"{w}.temperature"].causality == "input" and names[f"{w}.temperature"].unit == "K"
        assert names[f"{w}.force"].causality == "output" and names[f"{w}.force"].unit == "N"
        assert names[f"{w}.heat_flow"].causality == "output" and names[f"{w}.heat_flow"].unit == "W"
    # exactly the scene's walls
    assert {n.split(".")[0] for n in names if n.endswith(".displacement")} == set(walls)


def test_outputs_equal_hotpress_bed_at_the_same_loads(fmus, tmp_path):
    scene = SCENES / "lattice_2d.toml"
    out = tmp_path / "bed.json"
    p = subprocess.run([str(BIN), "bed", str(scene), "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    ref = json.loads(out.read_text())
    increments = [2, 1, 1]  # the scene's load steps
    path = fmus[("lattice_2d.toml", 2)]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(path)
    f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bed")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    t = 0.0
    for step, inc in zip(ref["steps"], increments):
        for load in step["loads"]:
            f.setReal([vr[load["wall"] + ".displacement"], vr[load["wall"] + ".temperature"]],
                      [load["displacement_m"], load["temperature_k"]])
        f.setInteger([vr["increments"]], [inc])
        f.doStep(currentCommunicationPoint=t, communicationStepSize=0.1)
        t += 0.1
        s = step["summary"]
        for w in s["walls"]:
            force, heat, stress = f.getReal([vr[w["name"] + ".force"], vr[w["name"] + ".heat_flow"], vr[w["name"] + ".stress"]])
            assert close(force, w["force_n"]), (step["step"], w)
            assert close(heat, w["heat_w"]), (step["step"], w)
            assert close(stress, w["stress_pa"]), (step["step"], w)
        pf, z, tm = f.getReal([vr["packing_fraction"], vr["coordination"], vr["mean_temperature"]])
        assert close(pf, s["packing_fraction"]) and close(z, s["coordination"]) and close(tm, s["mean_temperature_k"])
        assert f.getBoolean([vr["jammed"]])[0] == s["jammed"]
    f.terminate()
    f.freeInstance()
    # the last step heats the top wall to 493 K: heat flows top -> bottom
    walls = {w["name"]: w for w in ref["steps"][-1]["summary"]["walls"]}
    assert walls["top"]["heat_w"] < 0 < walls["bottom"]["heat_w"]


def stroke_signal():
    t = np.linspace(0.0, 1.0, 11)
    return np.array(list(zip(t, 4e-4 * t, 293.0 + 100.0 * t)),
                    dtype=[("time", float), ("top.displacement", float), ("top.temperature", float)])


@pytest.mark.parametrize("scene", ["lattice_2d.toml", "lattice_3d.toml"])
def test_simulate_fmu_runs_a_press_stroke(fmus, scene):
    sig = stroke_signal()
    heated = scene == "lattice_2d.toml"
    if not heated:
        # the 3D lattice is three layers of 2 mm spheres: a smaller stroke, and
        # athermal: the bed solver does not yet converge the heated 3D simple
        # cubic lattice (`hotpress bed` fails the same way; docs/fmu.md, Limits)
        sig["top.displacement"] *= 0.025
        sig["top.temperature"] = 293.0
    runs = [simulate_fmu(fmus[(scene, v)], stop_time=1.0, output_interval=0.1, input=sig,
                         output=["top.force", "top.heat_flow", "bottom.heat_flow", "heat_balance", "converged"])
            for v in [2, 3]]
    r = runs[0]
    assert r["converged"].all()
    force = r["top.force"]
    assert force[-1] > 0 and np.all(np.diff(force) >= 0), force
    # steady state: the walls' heat flows balance to the Newton tolerance
    q = np.abs(r["top.heat_flow"]).max()
    assert (q > 0) == heated and np.abs(r["heat_balance"]).max() <= 1e-6 * q
    for name in ["top.force", "top.heat_flow", "bottom.heat_flow"]:
        assert np.array_equal(runs[0][name], runs[1][name]), name  # FMI 2 = FMI 3 bit for bit


def test_build_refuses_a_bad_scene(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("dimension = 2\nmaterials = [\"unobtainium\"]\n[particles]\nkind = \"lattice\"\nlattice = \"square\"\n"
                   "counts = [2, 2]\nradius_m = 0.001\n")
    p = subprocess.run([str(BIN), "fmu", "build", str(bad), "--out", str(tmp_path / "bad.fmu")], capture_output=True, text=True)
    assert p.returncode != 0 and "unobtainium" in p.stderr
    assert not (tmp_path / "bad.fmu").exists()
