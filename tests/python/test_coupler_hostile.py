"""Hostile FMUs through the `hotpress sim` command line: each is one clear
error line and a non-zero exit; nothing is written outside the temporary
folder; the results computed before a mid-run failure are kept."""

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "coupler/tests/fixtures"
MD2 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="trivial" guid="{trivial-guid}">
  <CoSimulation modelIdentifier="trivial" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="5" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="discard_at" valueReference="6" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"""


def hotpress_bin():
    b = os.environ.get("HOTPRESS_BIN")
    if b:
        return b
    for cand in (ROOT / "target/release/hotpress", ROOT / "target-coupler/release/hotpress"):
        if cand.exists():
            return str(cand)
    pytest.skip("HOTPRESS_BIN not set and no release binary found")


@pytest.fixture(scope="module")
def trivial_so(tmp_path_factory):
    if shutil.which("cc") is None:
        pytest.skip("no C compiler")
    out = tmp_path_factory.mktemp("so") / "trivial.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O2", "-o", str(out), str(FIXTURES / "trivial_fmu.c")], check=True)
    return out


def pack(path, entries):
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
    return path


def sim(fmu, csv, *extra):
    return subprocess.run([hotpress_bin(), "sim", str(fmu), "--stop-time", "1", "--step", "0.1",
                           "--csv", str(csv), *extra], capture_output=True, text=True, timeout=120)


def one_error_line(p):
    assert p.returncode != 0
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), p.stderr
    return lines[0]


def test_error_mid_run_keeps_partial_results(trivial_so, tmp_path):
    fmu = pack(tmp_path / "t.fmu", {"modelDescription.xml": MD2,
                                    "binaries/linux64/trivial.so": trivial_so.read_bytes()})
    csv = tmp_path / "out.csv"
    line = one_error_line(sim(fmu, csv, "--start", "fail_at=0.45", "--start", "u=1"))
    assert "fmi2DoStep returned Error" in line and "fail_at reached" in line, line
    r = np.genfromtxt(csv, delimiter=",", names=True)
    # Samples at t = 0 ... 0.5; the step from 0.5 failed.
    assert len(r) == 6
    np.testing.assert_allclose(r["time"][-1], 0.5, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["y"][-1], 0.5, rtol=0, atol=1e-12)


def test_discard_mid_run_is_an_error_too(trivial_so, tmp_path):
    fmu = pack(tmp_path / "t.fmu", {"modelDescription.xml": MD2,
                                    "binaries/linux64/trivial.so": trivial_so.read_bytes()})
    line = one_error_line(sim(fmu, tmp_path / "o.csv", "--start", "discard_at=0.25"))
    assert "Discard" in line and "discard_at reached" in line, line


def test_zip_slip_writes_nothing_outside(trivial_so, tmp_path):
    victim = tmp_path / "victim.txt"
    fmu = pack(tmp_path / "slip.fmu", {"modelDescription.xml": MD2,
                                       "../victim.txt": "pwned",
                                       "binaries/linux64/trivial.so": trivial_so.read_bytes()})
    line = one_error_line(sim(fmu, tmp_path / "o.csv"))
    assert "unsafe path" in line, line
    assert not victim.exists()
    assert not (tmp_path / "o.csv").exists()


def test_missing_binary_and_bad_xml_are_clear(tmp_path):
    fmu = pack(tmp_path / "nobin.fmu", {"modelDescription.xml": MD2})
    assert "binaries/linux64/trivial.so" in one_error_line(sim(fmu, tmp_path / "o.csv"))
    bad = MD2.replace('valueReference="1" ', "")
    fmu = pack(tmp_path / "badxml.fmu", {"modelDescription.xml": bad})
    line = one_error_line(sim(fmu, tmp_path / "o.csv"))
    assert "line 6" in line and "valueReference" in line, line
    fmu = tmp_path / "notzip.fmu"
    fmu.write_text("not a zip")
    assert "zip" in one_error_line(sim(fmu, tmp_path / "o.csv"))
