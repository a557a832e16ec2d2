"""tunnel_cosim.sweep on a Dask LocalCluster of 2 worker processes: the same numbers as
sequential simulate calls, a killed worker's run redone, a failing run one row."""
import functools
import os
import signal
import subprocess
import sys

import cloudpickle
import numpy as np
import pandas as pd
import pytest
from dask.distributed import Client, LocalCluster

import tunnel_cosim
from conftest import ROOT, cosim_binary

# The metrics below are defined here: the workers cannot import this test module, so
# they travel by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])

STRAIGHT = str(ROOT / "scenarios" / "straight.ssp")
STOP = 20.0
RUNS = [{"controller.fnn_enabled": k % 2 == 0, "terrain.seed": k + 1,
         "terrain.interference": ["none", "intermittent", "continuous"][k % 3], "robot.y0": 0.05 * k}
        for k in range(8)]


def max_cross_track(result):
    return np.abs(result["controller.cross_track_error"]).max()


METRICS = {"max_cross_track": max_cross_track, "samples": len}


@pytest.fixture(scope="module")
def client():
    if not os.path.isfile(STRAIGHT):
        pytest.fail(f"{STRAIGHT} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def sequential():
    return [tunnel_cosim.simulate(STRAIGHT, stop_time=STOP, parameters=p) for p in RUNS]


def assert_rows_equal_sequential(frame, sequential, runs=RUNS):
    assert list(frame["run"]) == list(range(len(runs)))
    for k, (params, result) in enumerate(zip(runs, sequential)):
        row = frame.iloc[k]
        assert row["status"] == "ok", row["status"]
        for name, value in params.items():
            assert row[name] == value
        for name in result.dtype.names[1:]:
            assert row[name] == result[name][-1], (k, name)
        assert row["max_cross_track"] == max_cross_track(result) and row["samples"] == len(result)
        assert row["wall_time"] > 0


def test_a_sweep_equals_sequential_simulate_calls_and_writes_one_parquet_dataset(client, sequential, tmp_path):
    frame = tunnel_cosim.sweep(STRAIGHT, RUNS, client=client, stop_time=STOP, metrics=METRICS, results=tmp_path / "series")
    assert len(frame) == 8
    assert_rows_equal_sequential(frame, sequential)
    # The runs differ, so equality above is not one run repeated.
    assert frame["robot.x"].nunique() == 8
    series = pd.read_parquet(tmp_path / "series")
    assert sorted(series["run"].unique()) == list(range(8))
    for k, result in enumerate(sequential):
        rows = series[series["run"] == k].sort_values("time")
        for name in result.dtype.names:
            assert np.array_equal(rows[name].to_numpy(), result[name]), (k, name)
        for name, value in RUNS[k].items():
            assert (rows[name] == value).all(), (k, name)


def killer(result, marker):
    """Kills its worker process (SIGKILL, mid-task) the first time any run gets here; the
    marker file says who died."""
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return 0
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    # A process killed with SIGKILL cannot remove its temporary folders: free them first,
    # so that the suite's check for folders left behind (conftest.py) stays meaningful.
    tunnel_cosim.clear_cache()
    os.kill(os.getpid(), signal.SIGKILL)


def test_a_killed_worker_has_its_run_redone(client, sequential, tmp_path):
    marker = tmp_path / "killed"
    before = set(client.run(os.getpid).values())
    # A DataFrame of runs, one a row.
    frame = tunnel_cosim.sweep(STRAIGHT, pd.DataFrame(RUNS), client=client, stop_time=STOP,
                               metrics={**METRICS, "killer": functools.partial(killer, marker=str(marker))})
    killed = int(marker.read_text())
    assert killed in before, "the marker names one of the workers"
    client.wait_for_workers(2, timeout=60)
    assert killed not in set(client.run(os.getpid).values()), "that worker process is gone"
    assert_rows_equal_sequential(frame, sequential)
    assert (frame["killer"] == 0).all()


def test_a_run_with_a_bad_parameter_is_one_failed_row_with_the_masters_message(client, sequential, tmp_path):
    runs = [dict(p) for p in RUNS]
    runs[3]["controller.fnn_enabled"] = "maybe"
    frame = tunnel_cosim.sweep(STRAIGHT, runs, client=client, stop_time=STOP, metrics=METRICS)
    done = subprocess.run([str(cosim_binary()), "simulate", STRAIGHT, "--stop-time", str(STOP), "--output", tmp_path / "o.csv",
                           "--param", "controller.fnn_enabled=maybe"], capture_output=True, text=True)
    assert done.returncode == 3
    assert frame.loc[3, "status"] == "BrokenInput: " + done.stderr.strip().removeprefix("error: ")
    assert np.isnan(frame.loc[3, "robot.x"])
    ok = frame.drop(index=3)
    assert (ok["status"] == "ok").all()
    assert_rows_equal_sequential(ok.reset_index(drop=True).assign(run=range(7)),
                                 sequential[:3] + sequential[4:], RUNS[:3] + RUNS[4:])


def test_a_sweep_in_which_every_run_fails_raises_naming_the_first_failure(client):
    runs = [{"controller.fnn_enable": True, "terrain.seed": k} for k in range(3)]  # misspelled: every run fails
    with pytest.raises(tunnel_cosim.SweepFailed) as raised:
        tunnel_cosim.sweep(STRAIGHT, runs, client=client, stop_time=1.0,
                           metrics={"max_ct": lambda r: np.abs(r["controller.cross_track_error"]).max()})
    message = str(raised.value)
    assert message.startswith("all 3 runs failed; the first, run 0 {'controller.fnn_enable': True, 'terrain.seed': 0}: "
                              "BrokenInput: "), message
    assert 'has no variable "fnn_enable" (did you mean "fnn_enabled"?)' in message, message
    assert isinstance(raised.value, tunnel_cosim.Error)
    frame = raised.value.frame
    assert list(frame["run"]) == [0, 1, 2] and frame["status"].str.startswith("BrokenInput: ").all()
    # One good run among failures: the frame comes back, the failures in their rows.
    runs.append({"controller.fnn_enabled": True, "terrain.seed": 3})
    frame = tunnel_cosim.sweep(STRAIGHT, runs, client=client, stop_time=1.0)
    assert list(frame["status"] == "ok") == [False, False, False, True]


def test_the_readme_sweep_example_runs_as_a_script(tmp_path):
    """The README's example, run as a file with `python` (a LocalCluster's workers import
    the main module again: the example's `__main__` guard keeps them from starting one each),
    on 4 runs of 2 s instead of 100 of 20 s."""
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## From Python"):]
    example = section[section.index("```python\n") + len("```python\n"):]
    example = example[:example.index("```")]
    assert 'if __name__ == "__main__":' in example
    example = example.replace("range(1, 51)", "range(1, 3)").replace("stop_time=20", "stop_time=2")
    script = tmp_path / "example.py"
    script.write_text(example)
    (tmp_path / "scenarios").symlink_to(ROOT / "scenarios")  # its paths are the repository's; series/ goes here
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "max_ct" not in done.stderr and "Nanny failed" not in done.stderr, done.stderr
    assert "count" in done.stdout and "True" in done.stdout, done.stdout


def test_without_a_client_a_local_cluster_runs_the_sweep(sequential):
    frame = tunnel_cosim.sweep(STRAIGHT, RUNS[:2], stop_time=STOP, metrics=METRICS)
    assert_rows_equal_sequential(frame, sequential[:2], RUNS[:2])


def test_a_shipped_system_runs_from_each_workers_own_copy(client, sequential, tmp_path):
    import shutil
    system = tmp_path / "shipped.ssp"
    shutil.copyfile(STRAIGHT, system)
    runs = [dict(p) for p in RUNS[:3]] + [{"controller.fnn_enabled": "maybe"}]
    frame = tunnel_cosim.sweep(system, runs, client=client, stop_time=STOP, metrics=METRICS, ship=True)
    assert_rows_equal_sequential(frame.iloc[:3], sequential[:3], RUNS[:3])
    # The failed run's message names the copy the worker ran, not the client's file.
    assert "tunnel-cosim-shipped-" in frame.loc[3, "status"] and str(tmp_path) not in frame.loc[3, "status"]
    with pytest.raises(ValueError, match="one .ssp or .fmu"):
        tunnel_cosim.sweep(ROOT / "scenarios" / "straight.ssd", runs, client=client, ship=True)


def test_a_cluster_started_with_the_dask_cli_runs_a_shipped_sweep(tmp_path, sequential):
    """What the README says for a cluster: `dask scheduler`, `dask worker ADDRESS`, and a
    Client of that address; the system shipped, not read from a shared path."""
    import json
    import shutil
    import time

    tool = os.path.join(os.path.dirname(sys.executable), "dask")
    system = tmp_path / "straight.ssp"
    shutil.copyfile(STRAIGHT, system)
    scheduler_file = tmp_path / "scheduler.json"
    # The daemons run in their own folder: the workers see neither this test's files nor its cwd.
    elsewhere = tmp_path / "cluster"
    elsewhere.mkdir()
    scheduler = subprocess.Popen([tool, "scheduler", "--port", "0", "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                                 cwd=elsewhere, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        worker = subprocess.Popen([tool, "worker", address, "--nthreads", "1", "--nworkers", "2", "--no-dashboard"],
                                  cwd=elsewhere, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with Client(address) as c:
            c.wait_for_workers(2, timeout=60)
            frame = tunnel_cosim.sweep(system, RUNS[:4], client=c, stop_time=STOP, metrics=METRICS, ship=True)
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.terminate()
                p.wait(timeout=30)
    assert_rows_equal_sequential(frame, sequential[:4], RUNS[:4])


def picky(result):
    if result["robot.y"][0] > 0.1:
        raise ValueError("picky metric refuses this run")
    return 1


def test_a_failing_metric_is_its_runs_row_and_warnings_are_kept_per_run(client):
    runs = [{"robot.y0": 0.0}, {"robot.y0": 0.2}, {"robot.y0": 0.05}]
    # fmpy_compatible: every connection starts at 0, which the robot clamps with a warning.
    frame = tunnel_cosim.sweep(STRAIGHT, runs, client=client, stop_time=1.0, metrics={"picky": picky}, retries=0,
                               fmpy_compatible=True)
    assert list(frame["status"]) == ["ok", "ValueError: picky metric refuses this run", "ok"]
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        tunnel_cosim.simulate(STRAIGHT, stop_time=1.0, parameters=runs[0], fmpy_compatible=True)
    expected = "\n".join(str(w.message) for w in caught if w.category is tunnel_cosim.SimulationWarning)
    assert expected and frame.loc[0, "warnings"] == expected and frame.loc[2, "warnings"] == expected
