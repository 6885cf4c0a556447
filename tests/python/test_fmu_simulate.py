"""fmpy drives the chain FMUs through a press stroke with input signals; FMI 2
and FMI 3 give the same numbers; states round-trip through fmpy; FMI 3
exposes the particle arrays."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, extract, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from fmu_paths import fmu

N, R = 10, 1e-3
L0 = 2 * N * R


def stroke_signal(strain=0.02, t_right=450.0, n=11):
    t = np.linspace(0.0, 1.0, n)
    return np.array(
        list(zip(t, strain * L0 * t, 293.0 + (t_right - 293.0) * t)),
        dtype=[("time", float), ("right.displacement", float), ("right.temperature", float)],
    )


@pytest.mark.parametrize("version", [2, 3])
def test_a_press_stroke_runs_and_stress_rises_with_the_stroke(version):
    r = simulate_fmu(fmu(version), stop_time=1.0, output_interval=0.05, input=stroke_signal(),
                     start_values={"material": "aluminium"})
    assert len(r) == 21
    assert all(r["converged"])
    stress = r["stress"]
    # Hertz chains stiffen under compression: stress strictly increases once loaded
    assert np.all(np.diff(stress[2:]) > 0), stress
    # heat flows from the hot right wall into the bed: negative into that wall, positive into the cold one
    assert r["right.heat_flow"][-1] < 0 < r["left.heat_flow"][-1]
    # steady state: what enters on one side leaves on the other (Newton tolerance 1e-10)
    assert math.isclose(r["left.heat_flow"][-1], -r["right.heat_flow"][-1], rel_tol=1e-8)
    # force balance: both walls carry the same force
    assert math.isclose(r["left.force"][-1], r["right.force"][-1], rel_tol=1e-9)


def test_fmi2_and_fmi3_give_identical_results():
    kw = dict(stop_time=1.0, output_interval=0.1, input=stroke_signal(), start_values={"n_particles": 12})
    r2 = simulate_fmu(fmu(2), **kw)
    r3 = simulate_fmu(fmu(3), **kw)
    for name in ["stress", "left.heat_flow", "right.force", "probe_50.temperature"]:
        # the same library code in the same order: bit for bit
        assert np.array_equal(r2[name], r3[name]), name


def test_unconverged_stroke_stops_with_discard_not_a_hang():
    sig = stroke_signal(strain=1.5)  # the walls would pass through each other
    r = simulate_fmu(fmu(2), stop_time=1.0, output_interval=0.1, input=sig, terminate=False)
    # fmpy stops at the last successful step (Terminated = true)
    assert 1 < len(r) < 11
    assert r["time"][-1] < 1.0


@pytest.mark.parametrize("version", [2, 3])
def test_state_rollback_through_fmpy(version):
    path = fmu(version)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(path)
    cls = FMU2Slave if version == 2 else FMU3Slave
    s = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rollback")
    s.instantiate()
    if version == 2:
        s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    get = (lambda: s.getReal([vr["stress"]])[0]) if version == 2 else (lambda: s.getFloat64([vr["stress"]])[0])
    put = (lambda x: s.setReal([vr["right.displacement"]], [x])) if version == 2 else (lambda x: s.setFloat64([vr["right.displacement"]], [x]))
    put(0.01 * L0)
    s.doStep(0.0, 0.1)
    state = s.getFMUState() if version == 3 else s.getFMUstate()
    blob = s.serializeFMUState(state) if version == 3 else s.serializeFMUstate(state)
    first = get()
    put(0.02 * L0)
    s.doStep(0.1, 0.1)
    second = get()
    restored = s.deserializeFMUState(blob) if version == 3 else s.deSerializeFMUstate(blob)
    (s.setFMUState if version == 3 else s.setFMUstate)(restored)
    assert get() == first
    put(0.02 * L0)
    s.doStep(0.1, 0.1)
    assert get() == second
    s.terminate()
    s.freeInstance()


def test_fmi3_particle_arrays_follow_the_structural_parameter():
    path = fmu(3)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="arrays")
    s.instantiate()
    s.enterConfigurationMode()
    s.setUInt64([vr["n_particles"]], [7])
    s.exitConfigurationMode()
    s.setFloat64([vr["right.temperature"]], [400.0])
    s.setFloat64([vr["right.displacement"]], [0.01 * 14e-3])
    s.enterInitializationMode()
    s.exitInitializationMode()
    temps = s.getFloat64([vr["particle.temperature"]], nValues=7)
    x = s.getFloat64([vr["particle.position"]], nValues=7)
    assert len(temps) == 7 and list(temps) == sorted(temps), "heated from the right: temperature rises left to right"
    assert list(x) == sorted(x)
    s.terminate()
    s.freeInstance()
