"""The `tunnel_cosim` Python package (python/, built by `pip install .`) against the
`tunnel-cosim` CLI: the same runs, bit for bit; the same errors, by class and message;
warnings issued, never printed."""
import csv
import os
import pathlib
import subprocess
import sys
import threading
import time
import warnings

import numpy as np
import pandas as pd
import pytest

import tunnel_cosim
from conftest import ROOT, cosim_binary, fmu_path

STRAIGHT = ROOT / "scenarios" / "straight.ssp"
KEYPOINTS = ROOT / "scenarios" / "keypoints.ssp"
THIRDPARTY = pathlib.Path(__file__).parent / "thirdparty"
# The CLI's exit code of each exception class (`tunnel-cosim --help`).
EXIT_CODE = {tunnel_cosim.BrokenInput: 3, tunnel_cosim.SimulationFailed: 4, tunnel_cosim.FileError: 5, tunnel_cosim.Stopped: 6}


def scenario(path):
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    return str(path)


def cli(*args, env=None):
    return subprocess.run([str(cosim_binary()), *map(str, args)], capture_output=True, text=True, env=env)


def cli_csv(tmp_path, system, *args):
    """`tunnel-cosim simulate` into a CSV: the header and each column parsed as f64."""
    out = tmp_path / "cli.csv"
    done = cli("simulate", system, "--output", out, *args)
    assert done.returncode == 0, done.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    # float() of Rust's shortest round-trip text is the exact f64 the master recorded.
    return header, {name: np.array([float(r[j]) for r in body]) for j, name in enumerate(header)}, done.stderr


def assert_bitwise_equal(result, header, columns):
    assert list(result.dtype.names) == header
    for name in header:
        ours = np.ascontiguousarray(result[name], dtype=np.float64)
        assert ours.shape == columns[name].shape, name
        assert np.array_equal(ours.view(np.uint64), columns[name].view(np.uint64)), f"{name} differs from the CLI's CSV"


def test_simulate_equals_the_cli_bit_for_bit_column_by_column(tmp_path):
    header, columns, _ = cli_csv(tmp_path, scenario(STRAIGHT), "--stop-time", 20)
    result = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=20)
    assert len(result) == 2001 and result["time"][-1] == 20.0
    assert_bitwise_equal(result, header, columns)
    # Not a trivial agreement: the robot drove and the terrain acted.
    assert np.ptp(result["robot.x"]) > 5.0 and np.ptp(result["terrain.slip_left"]) > 1e-3


def test_typed_parameters_and_options_equal_their_cli_options(tmp_path):
    """bool, float, int and enumeration-by-name values, Gauss-Seidel, selected columns and
    an output interval: the same run as the CLI's --param text and options."""
    header, columns, _ = cli_csv(
        tmp_path, scenario(STRAIGHT), "--stop-time", 12.5, "--algorithm", "gauss-seidel", "--output-interval", 0.05,
        "--columns", "robot.x,robot.y,controller.finished,controller.kp",
        "--param", "controller.fnn_enabled=false", "--param", "robot.y0=0.3", "--param", "terrain.seed=7",
        "--param", "terrain.interference=intermittent")
    result = tunnel_cosim.simulate(
        scenario(STRAIGHT), stop_time=12.5, algorithm="gauss-seidel", output_interval=0.05,
        columns=["robot.x", "robot.y", "controller.finished", "controller.kp"],
        parameters={"controller.fnn_enabled": False, "robot.y0": 0.3, "terrain.seed": np.int64(7),
                    "terrain.interference": "intermittent"})
    assert_bitwise_equal(result, header, columns)
    assert len(result) == 251 and result["robot.y"][0] == 0.3


def test_the_result_has_fmpys_layout(tmp_path):
    """Field names, order and numpy types as fmpy's simulate_fmu gives them for the same
    FMU, and pandas takes it as it is."""
    from fmpy import simulate_fmu

    robot = fmu_path("TrackedRobot")
    start = {"u_left": 0.5, "u_right": 0.5}
    theirs = simulate_fmu(robot, stop_time=1.0, step_size=0.01, output_interval=0.01, start_values=start)
    ours = tunnel_cosim.simulate(robot, stop_time=1.0, step=0.01, parameters=start)
    assert [n.split(".", 1)[-1] for n in ours.dtype.names] == list(theirs.dtype.names)
    assert [ours.dtype[k] for k in range(len(ours.dtype))] == [theirs.dtype[k] for k in range(len(theirs.dtype))]
    assert np.allclose(ours["TrackedRobot.x"], theirs["x"], rtol=0, atol=1e-12)
    frame = pd.DataFrame(ours)
    assert list(frame.columns) == list(ours.dtype.names) and frame["time"].iloc[-1] == 1.0


@pytest.mark.parametrize("args, kwargs, exception", [
    (["--param", "controller.fnn_enabled=maybe"], {"parameters": {"controller.fnn_enabled": "maybe"}}, tunnel_cosim.BrokenInput),
    (["--param", "terrain.interference=sometimes"], {"parameters": {"terrain.interference": "sometimes"}}, tunnel_cosim.BrokenInput),
    (["--param", "nobody.x=1"], {"parameters": {"nobody.x": 1}}, None),
    (["--columns", "robot.nothing"], {"columns": ["robot.nothing"]}, tunnel_cosim.BrokenInput),
    (["--output-interval", "0.015"], {"output_interval": 0.015}, tunnel_cosim.BrokenInput),
    (["--max-steps", "10"], {"max_steps": 10}, tunnel_cosim.BrokenInput),
    (["--timeout", "0"], {"timeout": 0.0}, tunnel_cosim.Stopped),
])
def test_errors_raise_the_cli_class_with_the_cli_message(tmp_path, args, kwargs, exception):
    done = cli("simulate", scenario(STRAIGHT), "--stop-time", 1, "--output", tmp_path / "o.csv", *args)
    assert done.returncode in (3, 4, 5, 6), done.stderr
    with pytest.raises(tunnel_cosim.Error) as raised:
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, **kwargs)
    assert EXIT_CODE[type(raised.value)] == done.returncode
    if exception is not None:
        assert type(raised.value) is exception
        # The CLI's message, word for word (its --param syntax is the one difference); a
        # stopped CLI run also says where it kept the rows it computed.
        kept = f"; the 1 rows computed are in {tmp_path / 'o.stopped.csv'} (not a complete run; {tmp_path / 'o.csv'} untouched)"
        assert done.stderr.strip() == f"error: {raised.value}" + (kept if exception is tunnel_cosim.Stopped else ""), \
            done.stderr
    else:
        assert "no component \"nobody\"" in str(raised.value) and "no component \"nobody\"" in done.stderr


def test_a_missing_file_is_a_broken_input_as_in_the_cli(tmp_path):
    missing = tmp_path / "nothing.ssp"
    done = cli("simulate", missing, "--output", tmp_path / "o.csv")
    with pytest.raises(tunnel_cosim.BrokenInput) as raised:
        tunnel_cosim.simulate(missing)
    assert done.returncode == 3 and done.stderr.strip() == f"error: {raised.value}"


def test_wrong_python_types_are_type_errors():
    with pytest.raises(TypeError, match="robot.y0"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, parameters={"robot.y0": [0.3]})
    with pytest.raises(ValueError, match="unknown algorithm"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, algorithm="newton")


@pytest.fixture(scope="module")
def pythonfmus(tmp_path_factory):
    """Faulty and Quitter as pythonfmu FMUs: they load in this process, which has libpython."""
    out = tmp_path_factory.mktemp("pythonfmu")
    tool = pathlib.Path(sys.executable).with_name("pythonfmu")
    for name in ["Faulty", "Quitter"]:
        done = subprocess.run([str(tool), "build", "-f", str(THIRDPARTY / f"{name}.py"), "-d", str(out)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    return out


def libpython_env():
    import sysconfig
    env = dict(os.environ)
    env["LD_PRELOAD"] = str(pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME"))
    return env


def test_an_fmu_error_is_simulation_failed_with_its_logged_reason(tmp_path, pythonfmus):
    faulty = pythonfmus / "Faulty.fmu"
    done = cli("simulate", faulty, "--step", 0.01, "--stop-time", 1, "--output", tmp_path / "o.csv", env=libpython_env())
    with pytest.raises(tunnel_cosim.SimulationFailed) as raised:
        tunnel_cosim.simulate(faulty, step=0.01, stop_time=1)
    assert done.returncode == 4 and done.stderr.strip() == f"error: {raised.value}"
    # log=True is --log: pythonfmu's exception reaches the error.
    with pytest.raises(tunnel_cosim.SimulationFailed, match="Faulty model gave up at t >= 0.5"):
        tunnel_cosim.simulate(faulty, step=0.01, stop_time=1, log=True)


def test_warnings_are_issued_not_printed(tmp_path, pythonfmus, capfd):
    quitter = pythonfmus / "Quitter.fmu"
    done = cli("simulate", quitter, "--step", 0.1, "--stop-time", 1, "--output", tmp_path / "o.csv", env=libpython_env())
    assert done.returncode == 0
    capfd.readouterr()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = tunnel_cosim.simulate(quitter, step=0.1, stop_time=1)
    assert result["time"][-1] == 0.5 and len(result) == 6
    lines = [str(w.message) for w in caught if w.category is tunnel_cosim.SimulationWarning]
    # The line the CLI prints, before its own summary line.
    assert lines and lines == done.stderr.splitlines()[:len(lines)], (lines, done.stderr)
    assert "ended the simulation" in lines[0]
    printed = capfd.readouterr()
    assert printed.out == "" and printed.err == "", printed


def test_the_gil_is_released_while_the_master_runs():
    """A Python thread keeps running during a long simulate call: with the GIL held it
    could not tick at all until the call returned."""
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    started = time.perf_counter()
    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        # 1 ms steps: long enough (about a second here) that the ticks can tell.
        tunnel_cosim.simulate(scenario(KEYPOINTS), stop_time=200, step=0.001, columns=["robot.x"])
        ended = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if started + 0.05 < t < ended - 0.05]
    assert ended - started > 0.2, "the run is too short to tell"
    assert len(during) >= 20, f"{len(during)} ticks in {ended - started:.2f} s of simulate"


def test_the_cache_reuses_a_loaded_system_and_reloads_a_changed_file(tmp_path):
    import shutil
    system = tmp_path / "system.ssp"
    shutil.copyfile(scenario(STRAIGHT), system)
    fresh = tunnel_cosim.simulate(system, stop_time=5, cache=False)
    first = tunnel_cosim.simulate(system, stop_time=5)
    again = tunnel_cosim.simulate(system, stop_time=5, parameters={"controller.fnn_enabled": False})
    cached = tunnel_cosim.simulate(system, stop_time=5)
    for r in (first, cached):
        assert all(np.array_equal(r[n], fresh[n]) for n in fresh.dtype.names)
    # A parameter of one call does not stay in the cached system.
    assert not np.array_equal(again["robot.y"], fresh["robot.y"])
    # The file rebuilt as another system (another size and time): that one runs.
    shutil.copyfile(scenario(KEYPOINTS), system)
    other = tunnel_cosim.simulate(system, stop_time=5)
    expected = tunnel_cosim.simulate(scenario(KEYPOINTS), stop_time=5, cache=False)
    assert all(np.array_equal(other[n], expected[n]) for n in expected.dtype.names)
    assert not np.array_equal(other["robot.x"], fresh["robot.x"])


def test_ctrl_c_interrupts_a_long_run():
    """SIGINT during simulate: the master stops at its next step and KeyboardInterrupt is
    raised at once, not after the run."""
    import signal
    # Python's own handler, whatever this process inherited: a shell starts background
    # jobs with SIGINT ignored, and Python then keeps it ignored.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, signal.raise_signal, args=(signal.SIGINT,))
    started = time.perf_counter()
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            # 900 s at 1 ms: several seconds of work.
            tunnel_cosim.simulate(scenario(KEYPOINTS), stop_time=900, step=0.001, columns=["robot.x"])
        elapsed = time.perf_counter() - started
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert elapsed < 1.5, f"{elapsed:.2f} s: the run was not cut short"
    # The package still works afterwards.
    assert len(tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1)) == 101


def test_end_after_ends_a_run_a_given_time_after_a_column_first_reads_true():
    parameters = {"controller.straight_length": 10.0}
    full = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=60, parameters=parameters)
    finished = np.flatnonzero(full["controller.finished"])
    assert len(finished) > 100, "the 10 m route finishes well within 60 s"
    since = full["time"][finished[0]]
    last = next(k for k in finished if since + 1.0 <= full["time"][k])
    ended = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=60, parameters=parameters,
                                  end_after=("controller.finished", 1.0))
    assert np.array_equal(ended, full[:last + 1]), "the full run's rows, up to the first a second after the finish"
    with pytest.raises(tunnel_cosim.BrokenInput, match="not a recorded column"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=60, columns=["robot.x"], end_after=("controller.finished", 1.0))


def test_isolated_simulate_equals_in_process_and_survives_a_crashing_fmu(tmp_path, monkeypatch):
    """isolate= runs every instance in a tunnel-cosim fmu-host process: the same results
    bit for bit, and an FMU that segfaults in fmi2DoStep raises SimulationFailed naming the
    call and the signal, where in-process it would take this Python process down."""
    from conftest import cosim_binary
    from test_hostile import faulty
    host = str(cosim_binary())
    crashing = faulty(tmp_path / "fmus")
    inside = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=5, cache=False)
    outside = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=5, cache=False, isolate=host)
    assert inside.dtype == outside.dtype and len(inside) == 501
    together = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=5, cache=False, isolate=host,
                                     isolate_together=True)
    for name in inside.dtype.names:
        assert inside[name].tobytes() == outside[name].tobytes(), name
        assert inside[name].tobytes() == together[name].tobytes(), name
    # isolate=True finds the host through TUNNEL_COSIM_HOST (or PATH).
    monkeypatch.setenv("TUNNEL_COSIM_HOST", host)
    found = tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, cache=False, isolate=True)
    assert found["robot.x"].tobytes() == inside["robot.x"][:101].tobytes()
    monkeypatch.delenv("TUNNEL_COSIM_HOST")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(tunnel_cosim.FileError, match="tunnel-cosim executable"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, isolate=True)
    with pytest.raises(ValueError, match="call_timeout needs isolate"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, call_timeout=1.0)
    with pytest.raises(ValueError, match="isolate_together needs isolate"):
        tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1, isolate_together=True)

    monkeypatch.setenv("TEST_FMU_FAULT", "fmi2DoStep:segv:0.3")
    monkeypatch.setenv("TEST_FMU_TRACE", str(tmp_path / "trace.txt"))
    with pytest.raises(tunnel_cosim.SimulationFailed, match="fmi2DoStep") as failed:
        tunnel_cosim.simulate(crashing, stop_time=1, cache=False, isolate=host, call_timeout=5)
    assert "SIGSEGV" in str(failed.value), failed.value
    # This process is still here and still simulates.
    assert len(tunnel_cosim.simulate(scenario(STRAIGHT), stop_time=1)) == 101
