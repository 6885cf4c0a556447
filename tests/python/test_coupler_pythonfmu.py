"""`hotpress sim` against FMUs nobody here wrote: FMI 2.0 co-simulation FMUs
built in the test run by pythonfmu from small Python models, simulated by
our importer and by fmpy with the same step, inputs and start values; the
results must agree to 1e-12 (absolute; both hosts feed the FMU bit-identical
inputs, so any difference is a bug in one of them).

pythonfmu's binary does not link libpython: a Rust host preloads it with
global symbols (`--preload`, a documented importer option) and points the
embedded interpreter at this venv's site-packages (PYTHONPATH).
"""

import math
import os
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import numpy as np
import pytest

pythonfmu = pytest.importorskip("pythonfmu")
fmpy = pytest.importorskip("fmpy")
from fmpy import simulate_fmu  # noqa: E402
from pythonfmu.builder import FmuBuilder  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TOL = 1e-12

MODELS = {
    "Gain": """
        from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real

        class Gain(Fmi2Slave):
            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.k = 2.0
                self.u = 0.0
                self.y = 0.0
                self.register_variable(Real("k", causality=Fmi2Causality.parameter,
                                            variability=Fmi2Variability.tunable))
                self.register_variable(Real("u", causality=Fmi2Causality.input))
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def do_step(self, current_time, step_size):
                self.y = self.k * self.u
                return True
    """,
    "Lag": """
        import math
        from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real

        class Lag(Fmi2Slave):
            '''T x' = u - x, y = x; exact over a step for u held constant.'''
            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.T = 0.5
                self.x0 = 0.0
                self.u = 0.0
                self.x = 0.0
                self.y = 0.0
                self.register_variable(Real("T", causality=Fmi2Causality.parameter,
                                            variability=Fmi2Variability.fixed))
                self.register_variable(Real("x0", causality=Fmi2Causality.parameter,
                                            variability=Fmi2Variability.fixed))
                self.register_variable(Real("u", causality=Fmi2Causality.input))
                self.register_variable(Real("x", causality=Fmi2Causality.local))
                self.register_variable(Real("y", causality=Fmi2Causality.output))

            def exit_initialization_mode(self):
                self.x = self.x0
                self.y = self.x

            def do_step(self, current_time, step_size):
                a = math.exp(-step_size / self.T)
                self.x = self.u + (self.x - self.u) * a
                self.y = self.x
                return True
    """,
    "Integrator": """
        from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Real, Integer, Boolean

        class Integrator(Fmi2Slave):
            def __init__(self, **kwargs):
                super().__init__(**kwargs)
                self.u = 0.0
                self.x = 0.0
                self.steps = 0
                self.positive = False
                self.register_variable(Real("u", causality=Fmi2Causality.input))
                self.register_variable(Real("x", causality=Fmi2Causality.output))
                self.register_variable(Integer("steps", causality=Fmi2Causality.output,
                                               variability=Fmi2Variability.discrete))
                self.register_variable(Boolean("positive", causality=Fmi2Causality.output,
                                               variability=Fmi2Variability.discrete))

            def do_step(self, current_time, step_size):
                self.x += self.u * step_size
                self.steps += 1
                self.positive = self.x > 0
                return True
    """,
}


def hotpress_bin():
    b = os.environ.get("HOTPRESS_BIN")
    if b:
        return b
    for cand in (ROOT / "target/release/hotpress", ROOT / "target-coupler/release/hotpress"):
        if cand.exists():
            return str(cand)
    pytest.skip("HOTPRESS_BIN not set and no release binary found")


def libpython():
    lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("LDLIBRARY") or "")
    if not lib.is_file() or not lib.name.endswith(".so") and ".so." not in lib.name:
        pytest.skip(f"this Python has no shared libpython ({lib})")
    return lib


def host_env():
    env = dict(os.environ)
    paths = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    env["PYTHONPATH"] = os.pathsep.join(paths + [env.get("PYTHONPATH", "")])
    return env


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("pythonfmu")
    out = {}
    for name, src in MODELS.items():
        script = d / f"{name.lower()}.py"
        script.write_text(textwrap.dedent(src))
        out[name] = Path(FmuBuilder.build_FMU(
            script, dest=d, needsExecutionTool="false",
            canGetAndSetFMUstate="true", canSerializeFMUstate="true"))
    return out


def input_table(path, fn, t_end, n=7):
    # Sample points deliberately off the communication grid, so the
    # interpolation itself is compared.
    ts = np.linspace(0.0, t_end, n) * 0.999 + 0.0005
    ts[0] = 0.0
    with open(path, "w") as f:
        f.write("time,u\n")
        for t in map(float, ts):
            f.write(f"{t!r},{fn(t)!r}\n")
    return np.array([(float(t), fn(float(t))) for t in ts], dtype=[("time", np.float64), ("u", np.float64)])


def run_hotpress(fmu, out, stop, step, inp=None, starts=()):
    cmd = [hotpress_bin(), "sim", str(fmu), "--stop-time", repr(stop), "--step", repr(step),
           "--csv", str(out), "--preload", str(libpython())]
    if inp is not None:
        cmd += ["--input", str(inp)]
    for k, v in starts:
        cmd += ["--start", f"{k}={v}"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=host_env(), timeout=300)
    assert p.returncode == 0, p.stderr
    return np.genfromtxt(out, delimiter=",", names=True)


def compare(ours, ref):
    assert list(ours.dtype.names) == list(ref.dtype.names), (ours.dtype.names, ref.dtype.names)
    assert len(ours) == len(ref)
    for n in ref.dtype.names:
        np.testing.assert_allclose(ours[n], np.asarray(ref[n], dtype=float), rtol=0, atol=TOL, err_msg=n)


@pytest.mark.parametrize("name,stop,step,starts", [
    ("Gain", 1.0, 0.1, [("k", 3.5)]),
    ("Lag", 2.0, 0.05, [("T", 0.3), ("x0", 0.25)]),
    ("Integrator", 1.5, 0.01, []),
])
def test_pythonfmu_sim_matches_fmpy(fmus, tmp_path, name, stop, step, starts):
    u = lambda t: math.sin(3.0 * t) - 0.2  # noqa: E731 - changes sign, so `positive` flips
    signals = input_table(tmp_path / "in.csv", u, stop)
    ours = run_hotpress(fmus[name], tmp_path / "out.csv", stop, step, tmp_path / "in.csv", starts)
    ref = simulate_fmu(str(fmus[name]), start_time=0.0, stop_time=stop, output_interval=step,
                       input=signals, start_values=dict(starts))
    compare(ours, ref)
    assert abs(ours["time"][-1] - stop) < 1e-12
    # Not trivially equal: the outputs move.
    out_col = ref.dtype.names[1]
    assert np.ptp(np.asarray(ours[out_col], dtype=float)) > 0.1


def test_lag_matches_the_analytic_step_response(fmus, tmp_path):
    # u = 1 constant: y(t) = 1 - (1 - x0) exp(-t/T) exactly on the grid.
    inp = tmp_path / "in.csv"
    inp.write_text("time,u\n0,1\n10,1\n")
    ours = run_hotpress(fmus["Lag"], tmp_path / "o.csv", 1.0, 0.1, inp, [("T", 0.5), ("x0", 0.0)])
    expected = 1.0 - np.exp(-ours["time"] / 0.5)
    np.testing.assert_allclose(ours["y"], expected, rtol=0, atol=1e-12)


def test_preload_is_needed_and_missing_input_file_is_one_clear_line(fmus, tmp_path):
    # Without libpython preloaded the FMU binary cannot resolve Python's
    # symbols: a clear error, not a crash.
    p = subprocess.run([hotpress_bin(), "sim", str(fmus["Gain"]), "--stop-time", "1", "--step", "0.1",
                        "--csv", str(tmp_path / "x.csv")], capture_output=True, text=True, env=host_env())
    if p.returncode == 0:
        pytest.skip("this platform resolves libpython without a preload")
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), p.stderr
    assert not (tmp_path / "x.csv").exists()
    p = subprocess.run([hotpress_bin(), "sim", str(fmus["Gain"]), "--stop-time", "1", "--step", "0.1",
                        "--input", str(tmp_path / "nope.csv"), "--csv", str(tmp_path / "y.csv"),
                        "--preload", str(libpython())], capture_output=True, text=True, env=host_env())
    assert p.returncode != 0 and "nope.csv" in p.stderr


# ---------------------------------------------------------------------------
# Systems: two pythonfmu lags in a loop, `hotpress cosim`.
#
#   T1 x1' = x2 - x1,  T2 x2' = x1 - x2,  x1(0) = 1, x2(0) = 0
#
# has the monolithic solution x1(t) = (b + a exp(-(a+b) t)) / (a+b) with
# a = 1/T1, b = 1/T2. Each lag integrates exactly for a held input, so the
# only error is the coupling's zero-order hold: first order in the step.

T1, T2 = 0.5, 0.25


def x1_exact(t):
    a, b = 1 / T1, 1 / T2
    return (b + a * math.exp(-(a + b) * t)) / (a + b)


def run_cosim(fmus, tmp_path, algorithm, step, acceleration="aitken", stop=1.0):
    lag = fmus["Lag"]
    system = tmp_path / f"sys_{algorithm}_{acceleration}_{step}.toml"
    system.write_text(textwrap.dedent(f"""
        stop_time = {stop!r}
        step = {step!r}
        algorithm = "{algorithm}"
        acceleration = "{acceleration}"
        tolerance = 1e-13
        max_iterations = 100
        preload = ["{libpython()}"]
        outputs = ["lag1.y", "lag2.y"]

        [[components]]
        name = "lag1"
        fmu = "{lag}"
        parameters = {{ T = {T1!r}, x0 = 1.0 }}

        [[components]]
        name = "lag2"
        fmu = "{lag}"
        parameters = {{ T = {T2!r}, x0 = 0.0 }}

        [[connections]]
        from = "lag2.y"
        to = "lag1.u"

        [[connections]]
        from = "lag1.y"
        to = "lag2.u"
    """))
    out = system.with_suffix(".csv")
    its = system.with_suffix(".its.csv")
    p = subprocess.run([hotpress_bin(), "cosim", str(system), "--csv", str(out), "--iterations", str(its)],
                       capture_output=True, text=True, env=host_env(), timeout=600)
    assert p.returncode == 0, p.stderr
    return np.genfromtxt(out, delimiter=",", names=True), np.genfromtxt(its, delimiter=",", names=True)


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel", "iterative"])
def test_two_lags_in_a_loop_converge_first_order(fmus, tmp_path, algorithm):
    errors = []
    for h in (0.1, 0.05, 0.025):
        res, its = run_cosim(fmus, tmp_path, algorithm, h)
        assert abs(res["time"][-1] - 1.0) < 1e-12
        errors.append(abs(res["lag1y"][-1] - x1_exact(1.0)))
        # The invariant x1 + x2 is kept only as well as the scheme allows;
        # the iterative scheme conserves it (a T1-weighted sum) exactly.
        if algorithm == "iterative":
            assert np.all(its["converged"] == 1)
            assert its["iterations"].max() > 1
            assert its["residual"].max() <= 1e-13
    # First order: halving the step halves the error (stated tolerance +-20 %).
    for e0, e1 in zip(errors, errors[1:]):
        assert 1.6 < e0 / e1 < 2.4, (algorithm, errors)
    assert errors[-1] < 0.02, errors


def test_iqn_ils_and_aitken_reach_the_same_fixed_point(fmus, tmp_path):
    a, ia = run_cosim(fmus, tmp_path, "iterative", 0.05, "aitken")
    q, iq = run_cosim(fmus, tmp_path, "iterative", 0.05, "iqn-ils")
    n, iN = run_cosim(fmus, tmp_path, "iterative", 0.05, "none")
    np.testing.assert_allclose(a["lag1y"], q["lag1y"], rtol=0, atol=1e-11)
    np.testing.assert_allclose(a["lag1y"], n["lag1y"], rtol=0, atol=1e-11)
    # Acceleration pays: fewer evaluations than plain fixed-point iteration.
    assert iq["iterations"].sum() < iN["iterations"].sum()
    assert ia["iterations"].sum() < iN["iterations"].sum()


# ---------------------------------------------------------------------------
# A container FMU made by fmu-manipulation-toolbox: a C implementation of
# FMI 2.0 that itself imports the FMUs packed inside it.

def build_container(tmp_path, fmus_by_name, spec):
    import json
    import shutil
    fmucontainer = Path(sys.executable).parent / "fmucontainer"
    if not fmucontainer.exists():
        pytest.skip("fmu-manipulation-toolbox is not installed")
    for name, path in fmus_by_name.items():
        shutil.copy(path, tmp_path / name)
    (tmp_path / "container.json").write_text(json.dumps(spec))
    p = subprocess.run([str(fmucontainer), "-container", "container.json", "-fmu-directory", str(tmp_path)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    out = tmp_path / spec["name"]
    assert out.exists(), p.stdout + p.stderr
    return out


def test_container_of_pythonfmus_matches_fmpy(fmus, tmp_path):
    container = build_container(tmp_path, {"Gain.fmu": fmus["Gain"], "Lag.fmu": fmus["Lag"]}, {
        "name": "gain_lag_container.fmu", "step_size": 0.05,
        "auto_link": False, "auto_input": False, "auto_output": False,
        "fmu": ["Gain.fmu", "Lag.fmu"],
        "input": [["u", "Gain.fmu", "u"]],
        "link": [["Gain.fmu", "y", "Lag.fmu", "u"]],
        "output": [["Lag.fmu", "y", "y"], ["Gain.fmu", "y", "gain_y"]],
        "start": [["Gain.fmu", "k", "2.0"], ["Lag.fmu", "T", "0.3"]],
    })
    signals = input_table(tmp_path / "in.csv", lambda t: 1.3 * math.cos(2 * t), 1.0)
    ours = run_hotpress(container, tmp_path / "out.csv", 1.0, 0.05, tmp_path / "in.csv")
    ref = simulate_fmu(str(container), stop_time=1.0, output_interval=0.05, input=signals)
    compare(ours, ref)
    assert np.ptp(ours["y"]) > 0.1


def test_container_around_our_chain_fmu(fmus, tmp_path):
    fmu_dir = Path(os.environ.get("HOTPRESS_FMU_DIR", ROOT / "target/fmu"))
    chain = fmu_dir / "fmi2/hotpress_chain.fmu"
    if not chain.exists():
        pytest.skip(f"{chain} not built (hotpress fmu --out target/fmu)")
    container = build_container(tmp_path, {"Gain.fmu": fmus["Gain"], "hotpress_chain.fmu": chain}, {
        "name": "chain_container.fmu", "step_size": 0.1,
        "auto_link": False, "auto_input": False, "auto_output": False,
        "fmu": ["Gain.fmu", "hotpress_chain.fmu"],
        "input": [["u", "Gain.fmu", "u"]],
        "link": [["Gain.fmu", "y", "hotpress_chain.fmu", "right.displacement"]],
        "output": [["hotpress_chain.fmu", "stress", "stress"], ["hotpress_chain.fmu", "right.force", "force"]],
        "start": [["Gain.fmu", "k", "1e-7"]],
    })
    signals = input_table(tmp_path / "in.csv", lambda t: 3.0 * t, 1.0)
    ours = run_hotpress(container, tmp_path / "out.csv", 1.0, 0.1, tmp_path / "in.csv")
    ref = simulate_fmu(str(container), stop_time=1.0, output_interval=0.1, input=signals)
    assert list(ours.dtype.names) == list(ref.dtype.names)
    for n in ref.dtype.names:
        scale = max(1.0, float(np.max(np.abs(ref[n]))))
        np.testing.assert_allclose(ours[n], ref[n], rtol=0, atol=1e-12 * scale, err_msg=n)
    assert np.max(ours["stress"]) > 0, "the press must load the chain"
