"""Every FMU built passes fmpy's checks (schema, names, model structure,
start values, causality/variability, units) and exports what fmpy needs."""

import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from fmu_paths import all_fmus, fmu


def test_the_chain_fmus_exist_for_both_versions():
    assert fmu(2) and fmu(3)


@pytest.mark.parametrize("path", all_fmus())
def test_fmpy_validate_reports_no_problems(path):
    assert validate_fmu(path) == []


@pytest.mark.parametrize("path", all_fmus())
def test_description_declares_the_contract(path):
    md = fmpy.read_model_description(path)
    names = {v.name: v for v in md.modelVariables}
    for name, causality, unit in [
        ("left.displacement", "input", "m"),
        ("right.displacement", "input", "m"),
        ("left.temperature", "input", "K"),
        ("right.temperature", "input", "K"),
        ("left.force", "output", "N"),
        ("right.force", "output", "N"),
        ("left.heat_flow", "output", "W"),
        ("right.heat_flow", "output", "W"),
        ("stress", "output", "Pa"),
        ("radius", "parameter", "m"),
        ("h_wall", "parameter", "W/(m2.K)"),
        ("T_ref", "parameter", "K"),
    ]:
        v = names[name]
        assert (v.causality, v.unit) == (causality, unit), name
    assert names["converged"].type == "Boolean"
    assert names["material"].type == "String"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    # fmpy reads only the FMI 2 spelling; FMI 3 says providesDirectionalDerivatives
    with zipfile.ZipFile(path) as z:
        xml = z.read("modelDescription.xml").decode()
    assert 'providesDirectionalDerivative="true"' in xml or 'providesDirectionalDerivatives="true"' in xml
    if md.fmiVersion.startswith("3"):
        assert names["n_particles"].causality == "structuralParameter"
        assert names["particle.temperature"].dimensions[0].valueReference == names["n_particles"].valueReference
