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


SAMPLER_PORTS = [("u", "input"), ("y", "output"), ("last_point", "output"), ("last_step", "output"),
                 ("steps", "output"), ("off_grid", "output")]


@pytest.fixture(scope="module")
def sampler(tmp_path_factory):
    return c_fmus.build("Sampler", tmp_path_factory.mktemp("sampler"))


def sampled_oscillator(tmp_path, mass, sampler, period=None):
    """The oscillator with a Sampler C test FMU (a sampled component that cannot vary its
    step and has no FMU state) integrating m1.x at its instants."""
    ports = [("x_other", "input"), ("v_other", "input"), ("x", "output"), ("v", "output")]
    links = [("m1", "x", "m2", "x_other"), ("m1", "v", "m2", "v_other"),
             ("m2", "x", "m1", "x_other"), ("m2", "v", "m1", "v_other"), ("m1", "x", "s", "u")]
    parameters = [(f"{c}.{k}", "Real", v) for c, p in (("m1", M1), ("m2", M2)) for k, v in p.items()]
    if period is not None:
        parameters.append(("s.period", "Real", period))
    components = {"m1": (mass, ports), "m2": (mass, ports), "s": (sampler, SAMPLER_PORTS)}
    return write_ssd(tmp_path / "sampled.ssd", components, links, parameters)


def test_a_sampled_component_keeps_its_period_and_holds_its_inputs(tmp_path, mass, sampler):
    ssd = sampled_oscillator(tmp_path, mass, sampler)
    period = 0.05  # the system's --step: the Sampler cannot vary its step
    r, said = run(tmp_path, ssd, "sampled", "--step", period, "--step-control", "--tolerance", 1e-3,
                  "--record-steps")
    rejected = int(said.split("steps (")[1].split(" rejected")[0])
    assert rejected > 0, "the masses roll back without the Sampler, which has no FMU state: " + said
    t = r["time"]
    assert len(set(np.round(np.diff(t), 12))) > 5, "the masses' step varied"
    assert np.all(r["s.off_grid"] == 0), "every step of the Sampler on its grid, exactly its period"
    assert np.array_equal(r["s.steps"], np.floor(t / period + 1e-9).astype(int)), "one step per instant"
    stepped = r["s.steps"] > 0
    # The FMU measures its step as (t + T) − t: T to the rounding of t.
    assert np.allclose(r["s.last_step"][stepped], period, rtol=1e-12, atol=0)
    assert np.allclose(r["s.last_point"][stepped], (r["s.steps"][stepped] - 1) * period, rtol=0, atol=1e-12)
    # Its input held from one instant to the next: y is the sum of T·x over the instants
    # before, x read in the row of each instant (T as the FMU measured it).
    instants = np.flatnonzero(np.diff(r["s.steps"], prepend=-1))
    assert len(instants) == round(STOP / period) + 1 and np.allclose(t[instants], np.arange(len(instants)) * period, rtol=0, atol=1e-9)
    y = 0.0
    for k, row in enumerate(instants[:-1]):
        y += r["s.last_step"][instants[k + 1]] * r["m1.x"][row]
        assert r["s.y"][instants[k + 1]] == y, (k, t[instants[k + 1]])
    assert len(t) > len(instants), "steps between the instants"


def test_a_sample_period_option_names_the_period_and_equals_fixed_step(tmp_path, mass, sampler):
    ssd = sampled_oscillator(tmp_path, mass, sampler, period=0.1)
    # Sampled at the system's step (0.05) the Sampler says it was stepped off its own grid.
    r, _ = run(tmp_path, ssd, "default", "--step", 0.05, "--step-control")
    assert r["s.off_grid"][-1] > 0
    r, _ = run(tmp_path, ssd, "named", "--step", 0.05, "--step-control", "--sample-period", "s=0.1")
    assert np.all(r["s.off_grid"] == 0) and r["s.steps"][-1] == round(STOP / 0.1)
    # With the masses held at the period too, the scheme is fixed-step Jacobi's (to the
    # rounding of the times: the controlled steps are differences of output points).
    (tmp_path / "fine").mkdir()
    ssd = sampled_oscillator(tmp_path / "fine", mass, sampler, period=0.02)
    fixed, _ = run(tmp_path, ssd, "fixed", "--step", 0.02)
    held, _ = run(tmp_path, ssd, "held", "--step", 0.02, "--step-control", "--tolerance", 1e9, "--max-step", 0.02)
    assert np.array_equal(fixed["time"], held["time"]) and np.all(held["s.off_grid"] == 0)
    for column in ("m1.x", "m2.x", "s.y"):
        assert np.allclose(held[column], fixed[column], rtol=0, atol=1e-12), column


def test_broken_sample_periods_are_refused(tmp_path, mass, sampler):
    ssd = sampled_oscillator(tmp_path, mass, sampler)
    base = ("simulate", ssd, "--stop-time", 1, "--step", 0.05, "--step-control", "--output", tmp_path / "o.csv")
    done = cosim(*base, "--sample-period", "sampler=0.1")
    assert done.returncode == 3 and 'no component "sampler"' in done.stderr, done.stderr
    done = cosim(*base, "--sample-period", "s=0")
    assert done.returncode == 3 and "must be a number of seconds > 0" in done.stderr, done.stderr
    done = cosim("simulate", ssd, "--sample-period", "s=0.1", "--output", tmp_path / "o.csv")
    assert done.returncode == 2 and "--step-control" in done.stderr, done.stderr


def test_the_python_package_takes_the_same_options(tmp_path, mass, sampler):
    import tunnel_cosim
    ssd = sampled_oscillator(tmp_path, mass, sampler, period=0.1)
    cli, _ = run(tmp_path, ssd, "cli", "--step", 0.05, "--step-control", "--tolerance", 1e-4, "--step-error",
                 "step-doubling", "--sample-period", "s=0.1", "--max-step", 0.05)
    py = tunnel_cosim.simulate(ssd, stop_time=STOP, step=0.05, step_control=True, tolerance=1e-4,
                               step_error="step-doubling", sample_periods={"s": 0.1}, max_step=0.05)
    assert np.array_equal(py["time"], cli["time"])
    for column in ("m1.x", "m2.v", "s.y", "s.steps", "s.off_grid"):
        assert np.array_equal(py[column], cli[column]), column
    with pytest.raises(ValueError, match="tolerance needs step_control=True"):
        tunnel_cosim.simulate(ssd, stop_time=1, tolerance=1e-4)
    with pytest.raises(ValueError, match="step-doubling"):
        tunnel_cosim.simulate(ssd, stop_time=1, step_control=True, step_error="doubling")
    with pytest.raises(tunnel_cosim.BrokenInput, match='no component "x"'):
        tunnel_cosim.simulate(ssd, stop_time=1, step_control=True, sample_periods={"x": 0.1})
