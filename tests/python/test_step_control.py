"""Communication step-size control (issue 21) on the two-mass oscillator: two Mass C
test FMUs coupled by position and speed, whose monolithic solution (a linear ODE of four
states) is computed here exactly by eigendecomposition. The controlled run is closer to
it than the fixed step it starts from, lands on every output point, and every rejected
step is rolled back exactly: fmpy, stepping the same two FMUs along the accepted steps
alone (no rejection, no rollback), reproduces every recorded value bit for bit. The
steps-for-accuracy comparison is a benchmark (benches/step_control.py), not a test."""
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import c_fmus
from test_master import cosim, read_csv, write_ssd

M1 = {"m": 1.0, "c": 10.0, "d": 0.4, "c_c": 100.0, "d_c": 0.8, "x0": 1.0, "v0": 0.0}
M2 = {"m": 2.0, "c": 25.0, "d": 0.6, "c_c": 100.0, "d_c": 0.8, "x0": 0.0, "v0": 0.0}
STOP = 10.0


@pytest.fixture(scope="module")
def mass(tmp_path_factory):
    return c_fmus.build("Mass", tmp_path_factory.mktemp("mass"))


def oscillator(tmp_path, mass):
    ports = [("x_other", "input"), ("v_other", "input"), ("x", "output"), ("v", "output")]
    links = [("m1", "x", "m2", "x_other"), ("m1", "v", "m2", "v_other"),
             ("m2", "x", "m1", "x_other"), ("m2", "v", "m1", "v_other")]
    parameters = [(f"{c}.{k}", "Real", v) for c, p in (("m1", M1), ("m2", M2)) for k, v in p.items()]
    return write_ssd(tmp_path / "oscillator.ssd", {"m1": (mass, ports), "m2": (mass, ports)}, links, parameters)


def monolithic(t):
    """x1, x2 of the coupled system at the times t, exactly."""
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    for i, (p, q) in enumerate(((M1, M2), (M2, M1))):
        row = 2 * i + 1
        a[row, 2 * i] = (-p["c"] - p["c_c"]) / p["m"]
        a[row, 2 * i + 1] = (-p["d"] - p["d_c"]) / p["m"]
        a[row, 2 * (1 - i)] = p["c_c"] / p["m"]
        a[row, 2 * (1 - i) + 1] = p["d_c"] / p["m"]
    values, vectors = np.linalg.eig(a)
    start = np.linalg.solve(vectors, [M1["x0"], M1["v0"], M2["x0"], M2["v0"]])
    states = (vectors @ (start[:, None] * np.exp(values[:, None] * np.asarray(t)[None, :]))).real
    return states[0], states[2]


def run(tmp_path, ssd, name, *options):
    out = tmp_path / f"{name}.csv"
    done = cosim("simulate", ssd, "--stop-time", STOP, "--output", out, *options)
    assert done.returncode == 0, done.stderr
    return read_csv(out), done.stderr


def error(r):
    x1, x2 = monolithic(r["time"])
    return max(np.max(np.abs(r["m1.x"] - x1)), np.max(np.abs(r["m2.x"] - x2)))


def test_the_controlled_step_lands_on_the_output_points_and_beats_its_first_step(tmp_path, mass):
    ssd = oscillator(tmp_path, mass)
    fixed, _ = run(tmp_path, ssd, "fixed", "--step", 0.01)
    controlled, said = run(tmp_path, ssd, "controlled", "--step", 0.01, "--step-control", "--tolerance", 1e-3)
    assert np.array_equal(controlled["time"], fixed["time"]), "rows at the multiples of --step"
    assert "rejected and rolled back" in said, said
    assert error(controlled) < error(fixed), (error(controlled), error(fixed))
    # A tighter tolerance is closer still.
    tight, _ = run(tmp_path, ssd, "tight", "--step", 0.01, "--step-control", "--tolerance", 1e-4)
    assert error(tight) < error(controlled) / 3, (error(tight), error(controlled))


def test_rejected_steps_are_rolled_back_exactly(tmp_path, mass):
    ssd = oscillator(tmp_path, mass)
    r, said = run(tmp_path, ssd, "steps", "--step", 0.05, "--step-control", "--tolerance", 1e-3, "--record-steps")
    rejected = int(said.split("steps (")[1].split(" rejected")[0])
    assert rejected > 0, said
    t = r["time"]
    assert len(set(np.round(np.diff(t), 12))) > 5, "the step varied"
    # fmpy steps the same FMUs along the accepted steps, with no rejection in between.
    description = read_model_description(str(mass))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    folder = extract(str(mass))
    slaves = []
    for name, p in (("m1", M1), ("m2", M2)):
        s = FMU2Slave(guid=description.guid, unzipDirectory=folder, modelIdentifier="Mass", instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0, stopTime=STOP)
        s.setReal([vr[k] for k in p], list(p.values()))
        s.enterInitializationMode()
        slaves.append(s)
    # Initial values as our master settles them: each input the other's initial output.
    outs = [s.getReal([vr["x"], vr["v"]]) for s in slaves]
    for s, other in zip(slaves, reversed(outs)):
        s.setReal([vr["x_other"], vr["v_other"]], other)
    for s in slaves:
        s.exitInitializationMode()
    outs = [s.getReal([vr["x"], vr["v"]]) for s in slaves]
    for k in range(len(t) - 1):
        for s, other in zip(slaves, reversed(outs)):
            s.setReal([vr["x_other"], vr["v_other"]], other)
        for s in slaves:
            s.doStep(currentCommunicationPoint=t[k], communicationStepSize=t[k + 1] - t[k])
        outs = [s.getReal([vr["x"], vr["v"]]) for s in slaves]
        got = [r["m1.x"][k + 1], r["m1.v"][k + 1], r["m2.x"][k + 1], r["m2.v"][k + 1]]
        assert [*outs[0], *outs[1]] == got, (k, t[k + 1])
    for s in slaves:
        s.terminate()
        s.freeInstance()
    import shutil
    shutil.rmtree(folder, ignore_errors=True)


def test_step_control_is_refused_where_it_cannot_work(tmp_path, mass):
    ssd = oscillator(tmp_path, mass)
    done = cosim("simulate", ssd, "--stop-time", 1, "--step", 0.01, "--step-control", "--algorithm", "gauss-seidel",
                 "--output", tmp_path / "o.csv")
    assert done.returncode == 3 and "jacobi" in done.stderr, done.stderr
    done = cosim("simulate", ssd, "--stop-time", 1, "--step", 0.01, "--step-control", "--min-step", 0.1,
                 "--max-step", 0.01, "--output", tmp_path / "o.csv")
    assert done.returncode == 3 and "min step" in done.stderr, done.stderr
