"""The `tunnel-cosim simulate` master against FMUs other people wrote (built here with
pythonfmu) and against fmpy's own SSP master on the paper's system."""
import csv
import os
import pathlib
import subprocess
import sys
import sysconfig

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp

from conftest import ROOT, cosim_binary, fmu_path
from fmpy_ssp import ssp_parameter_set

THIRDPARTY = pathlib.Path(__file__).parent / "thirdparty"
H = 0.01


def libpython() -> str:
    """pythonfmu binaries call into libpython without linking it: a non-Python host
    (our master) must preload it, as the pythonfmu docs say."""
    path = pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME")
    assert path.is_file(), f"{path} missing: the python3 development library is needed for pythonfmu FMUs"
    return str(path)


def cosim(*args, preload=True):
    env = dict(os.environ)
    if preload:
        env["LD_PRELOAD"] = libpython()
    return subprocess.run([str(cosim_binary()), *map(str, args)], capture_output=True, text=True, env=env)


@pytest.fixture(scope="session")
def thirdparty(tmp_path_factory):
    """Constant, Gain, Integrator and Faulty as pythonfmu co-simulation FMUs."""
    out = tmp_path_factory.mktemp("pythonfmu")
    tool = pathlib.Path(sys.executable).with_name("pythonfmu")
    fmus = {}
    for script in sorted(THIRDPARTY.glob("*.py")):
        done = subprocess.run([str(tool), "build", "-f", str(script), "-d", str(out)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        fmus[script.stem] = out / f"{script.stem}.fmu"
        assert fmus[script.stem].is_file()
    return fmus


def write_ssd(path, components, connections, parameters=()):
    """components: {name: (fmu, [(connector, kind)])}; connections: [(a, ca, b, cb)];
    parameters: [(component.variable, ssv type, value)]."""
    comps = []
    for name, (source, connectors) in components.items():
        conns = "".join(f'<ssd:Connector name="{c}" kind="{k}"/>' for c, k in connectors)
        comps.append(f'<ssd:Component name="{name}" source="{source}"><ssd:Connectors>{conns}</ssd:Connectors></ssd:Component>')
    links = "".join(f'<ssd:Connection startElement="{a}" startConnector="{ca}" endElement="{b}" endConnector="{cb}"/>'
                    for a, ca, b, cb in connections)
    params = "".join(f'<ssv:Parameter name="{n}"><ssv:{t} value="{v}"/></ssv:Parameter>' for n, t, v in parameters)
    bindings = (f'<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p">'
                f'<ssv:Parameters>{params}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>'
                f'</ssd:ParameterBindings>') if parameters else ""
    path.write_text(f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="{path.stem}"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="{path.stem}">{bindings}<ssd:Elements>{"".join(comps)}</ssd:Elements><ssd:Connections>{links}</ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>''')
    return path


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: values[:, j] for j, name in enumerate(header)}


def chain(tmp_path, thirdparty, c=1.5, k=2.0):
    return write_ssd(tmp_path / "chain.ssd", {
        "integrator": (thirdparty["Integrator"], [("u", "input"), ("y", "output")]),
        "gain": (thirdparty["Gain"], [("u", "input"), ("y", "output")]),
        "source": (thirdparty["Constant"], [("y", "output")]),
    }, [("source", "y", "gain", "u"), ("gain", "y", "integrator", "u")],
        [("source.c", "Real", c), ("gain.k", "Real", k)])


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_chain_of_thirdparty_fmus_matches_the_analytic_solution(tmp_path, thirdparty, algorithm):
    c, k, stop = 1.5, 2.0, 1.0
    out = tmp_path / "out.csv"
    done = cosim("simulate", chain(tmp_path, thirdparty, c, k), "--algorithm", algorithm, "--step", H,
                 "--stop-time", stop, "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    t = r["time"]
    assert len(t) == 101 and t[-1] == stop
    # Gauss-Seidel steps source, gain, integrator in that order (the file lists them the
    # other way round): the integrator sees k·c from the first step, y = k·c·t. Jacobi
    # hands every value on one step later: the gain sees c (the source's initial output)
    # from the first step, the integrator sees k·c from the second, y = k·c·(t − h).
    lag = 0.0 if algorithm == "gauss-seidel" else H
    expected = k * c * np.maximum(t - lag, 0.0)
    assert np.max(np.abs(r["integrator.y"] - expected)) < 1e-12, r["integrator.y"][:4]


def test_a_feedthrough_loop_is_refused_as_an_algebraic_loop(tmp_path, thirdparty):
    ssd = write_ssd(tmp_path / "loop.ssd", {
        "a": (thirdparty["Gain"], [("u", "input"), ("y", "output")]),
        "b": (thirdparty["Gain"], [("u", "input"), ("y", "output")]),
    }, [("a", "y", "b", "u"), ("b", "y", "a", "u")])
    out = tmp_path / "out.csv"
    done = cosim("simulate", ssd, "--step", H, "--output", out)
    assert done.returncode == 3, done.stderr
    assert "algebraic loop" in done.stderr and "a.y → b.u" in done.stderr, done.stderr
    assert not out.exists()


def test_a_thirdparty_source_drives_our_robot(tmp_path, thirdparty):
    ssd = write_ssd(tmp_path / "mixed.ssd", {
        "source": (thirdparty["Constant"], [("y", "output")]),
        "robot": (fmu_path("TrackedRobot"), [("u_left", "input"), ("u_right", "input"), ("v", "output")]),
        "odometer": (thirdparty["Integrator"], [("u", "input"), ("y", "output")]),
    }, [("source", "y", "robot", "u_left"), ("source", "y", "robot", "u_right"), ("robot", "v", "odometer", "u")],
        [("source.c", "Real", 0.5)])
    out = tmp_path / "out.csv"
    done = cosim("simulate", ssd, "--algorithm", "gauss-seidel", "--step", H, "--stop-time", 2.0, "--output", out,
                 "--columns", "robot.x,robot.v,odometer.y")
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    t = r["time"]
    # u = 0.5 of 1.5 m/s through the first-order drive lag T = 0.1 s.
    v_inf, T = 0.75, 0.1
    assert np.max(np.abs(r["robot.x"] - v_inf * (t - T * (1 - np.exp(-t / T))))) < 1e-9
    # The odometer integrates the robot's speed at the end of each step (right Riemann
    # sum of a rising speed): above x by less than v∞·h.
    gap = r["odometer.y"] - r["robot.x"]
    assert np.all(gap >= -1e-12) and np.max(gap) < v_inf * H, np.max(gap)


def test_a_failing_fmu_ends_the_run_with_its_message_and_keeps_the_previous_result(tmp_path, thirdparty):
    out = tmp_path / "out.csv"
    out.write_text("previous,complete,result\n")
    done = cosim("simulate", thirdparty["Faulty"], "--step", H, "--stop-time", 1.0, "--output", out)
    assert done.returncode == 4, done.stderr
    assert "Faulty: fmi2DoStep returned fmi2Fatal" in done.stderr and "--log" in done.stderr, done.stderr
    # pythonfmu reports the exception only with loggingOn: --log brings it to the error.
    done = cosim("simulate", thirdparty["Faulty"], "--step", H, "--stop-time", 1.0, "--output", out, "--log")
    assert done.returncode == 4 and "Faulty model gave up at t >= 0.5" in done.stderr, done.stderr
    assert out.read_text() == "previous,complete,result\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"], "no partial file left behind"


def test_a_pythonfmu_binary_without_libpython_gets_a_hint(tmp_path, thirdparty):
    done = cosim("simulate", thirdparty["Gain"], "--step", H, "--stop-time", 0.1, "--output", tmp_path / "o.csv",
                 preload=False)
    assert done.returncode == 3
    assert "LD_PRELOAD" in done.stderr, done.stderr


def test_info_and_validate(thirdparty, tmp_path):
    done = cosim("info", thirdparty["Gain"])
    assert done.returncode == 0, done.stderr
    assert "PythonFMU" in done.stdout and "Gain" in done.stdout
    for line in ["k ", "u ", "y "]:
        assert any(l.startswith(line) for l in done.stdout.splitlines()), done.stdout
    for name in ["TrackedRobot", "FnnPidController", "Terrain", "Sensors"]:
        done = cosim("validate", fmu_path(name))
        assert done.returncode == 0 and "no problems" in done.stdout, done.stdout + done.stderr
    # pythonfmu leaves InitialUnknowns out: fmpy's validator and ours both say so.
    from fmpy.validation import validate_fmu
    fmpy_problems = validate_fmu(str(thirdparty["Gain"]))
    assert any("InitialUnknowns" in p for p in fmpy_problems), fmpy_problems
    done = cosim("validate", thirdparty["Gain"])
    assert done.returncode == 1 and '"y" (initial approx/calculated) is missing from ModelStructure/InitialUnknowns' in done.stdout, done.stdout
    done = cosim("validate", ROOT / "scenarios" / "keypoints.ssp")
    assert done.returncode == 0 and "no problems" in done.stdout, done.stdout + done.stderr
    broken = tmp_path / "broken.fmu"
    broken.write_bytes(b"PK\x03\x04 not really")
    done = cosim("validate", broken)
    assert done.returncode == 3 and "zip" in done.stderr, done.stderr


def test_fmpy_simulate_ssp_and_our_master_agree_on_the_paper_system(tmp_path):
    ssp = ROOT / "scenarios" / "straight.ssp"
    assert ssp.is_file(), "run `cargo run --release -p fmu-pack` (tools/test does)"
    stop = 20.0
    reference = simulate_ssp(str(ssp), stop_time=stop, step_size=H, parameter_set=ssp_parameter_set(ssp))
    out = tmp_path / "ours.csv"
    done = cosim("simulate", ssp, "--algorithm", "jacobi", "--fmpy-compatible", "--stop-time", stop, "--step", H,
                 "--output", out)
    assert done.returncode == 0, done.stderr
    ours = read_csv(out)
    # fmpy stamps each row with the time before its step; ours with the time after it.
    n = len(reference)
    assert n == 2000 and len(ours["time"]) == n + 1
    assert np.allclose(reference["time"] + H, ours["time"][1:], rtol=0, atol=1e-9)
    compared = [name for name in reference.dtype.names if name in ours and name != "time"]
    assert len(compared) == 20, compared  # every connected output: 2 controller, 6 robot, 5 sensors, 7 terrain
    for name in compared:
        diff = np.max(np.abs(reference[name].astype(float) - ours[name][1:]))
        assert diff <= 1e-12, f"{name}: max |fmpy - ours| = {diff:.3e}"
    # Not a trivial agreement: the robot moved and the interference acted.
    assert np.ptp(ours["robot.x"]) > 5.0 and np.ptp(ours["terrain.slip_left"]) > 1e-3


def test_discard_with_terminated_ends_the_run_cleanly(tmp_path, thirdparty):
    # Quitter returns False from do_step at t >= 0.5: pythonfmu reports fmi2Discard and
    # fmi2Terminated, which a master must take as the model ending the simulation.
    out = tmp_path / "out.csv"
    done = cosim("simulate", thirdparty["Quitter"], "--step", 0.1, "--stop-time", 1.0, "--output", out)
    assert done.returncode == 0, done.stderr
    assert "ended the simulation" in done.stderr and "fmi2Terminated" in done.stderr, done.stderr
    r = read_csv(out)
    assert r["time"][-1] == 0.5 and len(r["time"]) == 6
    assert np.allclose(r["Quitter.y"], r["time"], rtol=0, atol=1e-12)


def test_negative_times_are_values_not_flags(tmp_path):
    """`--start-time -1` is a start time, not an unknown flag -1 (clap's default)."""
    out = tmp_path / "r.csv"
    done = cosim("simulate", fmu_path("TrackedRobot"), "--start-time", "-1", "--stop-time", "0.5",
                 "--step", "0.5", "--output", out, preload=False)
    assert done.returncode == 0, done.stderr
    rows = list(csv.reader(out.open()))
    assert [float(r[0]) for r in rows[1:]] == [-1.0, -0.5, 0.0, 0.5]
