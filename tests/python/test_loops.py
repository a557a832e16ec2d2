"""Algebraic loops (issue 21): two LinearGain C test FMUs (y = k·u + c + r·t, direct
feedthrough) coupled both ways have the closed-form solution
y_a = (c_a + r_a·t + k_a·(c_b + r_b·t)) / (1 − k_a·k_b); the master solves the loop at
every communication point, initialization included. A loop plain fixed-point iteration
cannot solve (|k_a·k_b| > 1) is solved by Newton's method and ends with an error naming
the loop under --loop-solver fixed-point; a loop without a unique solution
(k_a·k_b = 1) ends with an error naming it. fmpy's simulate_ssp, for comparison, passes
every value on one step later (it does not look at feedthrough), so it runs the loop
as a delay and gives another answer."""
import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp

import c_fmus
from fmpy_ssp import ssp_parameter_set
from test_master import cosim, read_csv, write_ssd

H = 0.01


@pytest.fixture(scope="module")
def gain(tmp_path_factory):
    return c_fmus.build("LinearGain", tmp_path_factory.mktemp("linear-gain"))


def loop(tmp_path, gain, ka, kb, ca=1.0, cb=-0.5, ra=0.3, rb=2.0):
    return write_ssd(tmp_path / "loop.ssd", {
        "a": (gain, [("u", "input"), ("y", "output")]),
        "b": (gain, [("u", "input"), ("y", "output")]),
    }, [("a", "y", "b", "u"), ("b", "y", "a", "u")],
        [("a.k", "Real", ka), ("b.k", "Real", kb), ("a.c", "Real", ca), ("b.c", "Real", cb),
         ("a.r", "Real", ra), ("b.r", "Real", rb)])


def closed_form(t, ka, kb, ca=1.0, cb=-0.5, ra=0.3, rb=2.0):
    a = (ca + ra * t + ka * (cb + rb * t)) / (1.0 - ka * kb)
    return a, kb * a + cb + rb * t


@pytest.mark.parametrize("ka, kb", [(0.5, -0.8), (-4.0, 0.5), (2.0, 3.0)])
@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_loop_of_two_linear_gains_gives_its_closed_form_in_every_row(tmp_path, gain, ka, kb, algorithm):
    out = tmp_path / "out.csv"
    done = cosim("simulate", loop(tmp_path, gain, ka, kb), "--step", H, "--algorithm", algorithm,
                 "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    assert len(r["time"]) == 101
    a, b = closed_form(r["time"], ka, kb)
    # Every row, the first (initialization) included.
    assert np.max(np.abs(r["a.y"] - a)) <= 1e-10, (r["a.y"][:3], a[:3])
    assert np.max(np.abs(r["b.y"] - b)) <= 1e-10, (r["b.y"][:3], b[:3])


def test_fixed_point_iteration_solves_a_contracting_loop_and_names_one_it_cannot(tmp_path, gain):
    out = tmp_path / "out.csv"
    done = cosim("simulate", loop(tmp_path, gain, 0.5, -0.8), "--step", H, "--loop-solver", "fixed-point",
                 "--loop-tolerance", "1e-13", "--loop-iterations", "200", "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    a, _ = closed_form(r["time"], 0.5, -0.8)
    assert np.max(np.abs(r["a.y"] - a)) <= 1e-10
    # |k_a·k_b| = 2: the iteration moves away from the solution.
    bad = tmp_path / "bad.csv"
    done = cosim("simulate", loop(tmp_path, gain, -4.0, 0.5), "--step", H, "--loop-solver", "fixed-point",
                 "--output", bad)
    assert done.returncode == 3, done.stderr
    assert "algebraic loop a.y → b.u" in done.stderr and ("did not converge" in done.stderr
                                                          or "diverged" in done.stderr), done.stderr
    assert not bad.exists()


def test_a_loop_without_a_unique_solution_is_named(tmp_path, gain):
    out = tmp_path / "out.csv"
    done = cosim("simulate", loop(tmp_path, gain, 2.0, 0.5), "--step", H, "--output", out)
    assert done.returncode == 3, done.stderr
    assert "algebraic loop a.y → b.u" in done.stderr and "no unique solution" in done.stderr, done.stderr
    assert not out.exists()


def test_the_loop_solver_can_be_turned_off(tmp_path, gain):
    done = cosim("simulate", loop(tmp_path, gain, 0.5, -0.8), "--step", H, "--loop-solver", "refuse",
                 "--output", tmp_path / "out.csv")
    assert done.returncode == 3 and "algebraic loop" in done.stderr and "refuse" in done.stderr, done.stderr


@pytest.fixture(scope="module")
def step_gain(tmp_path_factory):
    return c_fmus.build("StepGain", tmp_path_factory.mktemp("step-gain"))


@pytest.mark.parametrize("ka, kb, solver", [(0.5, -0.8, "newton"), (-4.0, 0.5, "newton"), (0.5, -0.8, "fixed-point")])
def test_a_loop_through_fmus_that_compute_in_their_step_is_solved_on_the_step(tmp_path, step_gain, ka, kb, solver):
    """StepGain declares feedthrough but computes y only in its step: no solution at a
    point, so the master rolls both back and steps again until the inputs held over the
    step equal the outputs at its end; every row after the first is the closed form."""
    out = tmp_path / "out.csv"
    done = cosim("simulate", loop(tmp_path, step_gain, ka, kb), "--step", H, "--loop-solver", solver,
                 "--loop-iterations", 200, "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    assert len(r["time"]) == 101
    a, b = closed_form(r["time"], ka, kb)
    assert np.max(np.abs(r["a.y"][1:] - a[1:])) <= 1e-10, (r["a.y"][:3], a[:3])
    assert np.max(np.abs(r["b.y"][1:] - b[1:])) <= 1e-10, (r["b.y"][:3], b[:3])
    # The same loop without FMU state, or under Gauss-Seidel, is refused naming why.
    description = (c_fmus.SOURCES / "StepGain" / "modelDescription.xml").read_text()
    stateless = c_fmus.build("StepGain", tmp_path, description.replace('canGetAndSetFMUstate="true"',
                                                                       'canGetAndSetFMUstate="false"'),
                             name="Stateless")
    (tmp_path / "stateless").mkdir()
    done = cosim("simulate", loop(tmp_path / "stateless", stateless, ka, kb), "--step", H, "--output", out)
    assert done.returncode == 3 and "cannot get and set its state" in done.stderr, done.stderr
    done = cosim("simulate", loop(tmp_path, step_gain, ka, kb), "--step", H, "--algorithm", "gauss-seidel",
                 "--output", out)
    assert done.returncode == 3 and "only under the jacobi algorithm" in done.stderr, done.stderr


def test_the_python_package_takes_the_loop_options(tmp_path, gain):
    import tunnel_cosim
    contracting = loop(tmp_path, gain, 0.5, -0.8)
    r = tunnel_cosim.simulate(contracting, step=H, loop_solver="fixed-point", loop_tolerance=1e-13,
                              loop_iterations=200, loop_relaxation=0.9)
    a, _ = closed_form(r["time"], 0.5, -0.8)
    assert np.max(np.abs(r["a.y"] - a)) <= 1e-10
    diverging = tmp_path / "diverging"
    diverging.mkdir()
    with pytest.raises(tunnel_cosim.BrokenInput, match="algebraic loop a.y → b.u"):
        tunnel_cosim.simulate(loop(diverging, gain, -4.0, 0.5), step=H, loop_solver="fixed-point")
    with pytest.raises(tunnel_cosim.BrokenInput, match="refuse"):
        tunnel_cosim.simulate(contracting, step=H, loop_solver="refuse")
    with pytest.raises(ValueError, match="newton"):
        tunnel_cosim.simulate(contracting, step=H, loop_solver="broyden")


def test_fmpy_runs_the_loop_as_a_delay(tmp_path, gain):
    """What fmpy 0.3 does with the same loop: no error, and not the loop's solution."""
    import zipfile
    ssd = loop(tmp_path, gain, 0.5, -0.8)
    ssp = tmp_path / "loop.ssp"
    # simulate_ssp wants an archive with the FMUs inside it.
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", ssd.read_text().replace(str(gain), "resources/LinearGain.fmu"))
        z.write(gain, "resources/LinearGain.fmu")
    result = simulate_ssp(str(ssp), stop_time=1.0, step_size=H, parameter_set=ssp_parameter_set(ssp))
    a, _ = closed_form(result["time"], 0.5, -0.8)
    assert np.max(np.abs(result["a.y"] - a)) > 1e-3


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
@pytest.mark.parametrize("latency, age", [(0.0, 0), (0.01, 1), (0.03, 3)])
def test_a_zero_latency_sensor_hands_the_controller_the_pose_of_the_same_point(tmp_path, algorithm, latency, age):
    """Sensors with latency 0 feed through: under Jacobi the controller's step from t_k
    starts from the robot's pose at t_k (the input recorded in row k+1 is the one that
    step used); with latency d·h from the pose at t_(k-d) (the first sample held until
    then). Gauss-Seidel steps robot, sensors, controller in that order, so the sensors
    hold the pose at the end of each step and the controller steps from t_k with the
    pose at t_(k+1) less the latency beyond that one step."""
    from conftest import ROOT
    out = tmp_path / "out.csv"
    noise_free = [a for n in ("position_noise", "heading_noise", "speed_noise")
                  for a in ("--param", f"sensors.{n}=0")]
    done = cosim("simulate", ROOT / "scenarios" / "keypoints.ssp", "--stop-time", 3, "--algorithm", algorithm,
                 "--param", f"sensors.latency={latency}", *noise_free,
                 "--columns", "controller.y,controller.theta,robot.y,robot.theta", "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    for seen, true in [("controller.y", "robot.y"), ("controller.theta", "robot.theta")]:
        used = r[seen][1:]  # the input of the step from row k, k = 0 … n-1
        k = np.arange(len(used))
        at = k - age if algorithm == "jacobi" else k + 1 - max(age - 1, 0)
        assert np.array_equal(used, r[true][np.maximum(at, 0)]), (seen, used[:5], r[true][:5])
    assert np.ptp(r["robot.y"]) > 0.1
