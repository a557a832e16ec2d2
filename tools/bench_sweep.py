"""Sweeps on Dask against the experiments' rayon runner (issue 14's bench rows).

Both run the same runs of scenarios/straight.ssp recording the same columns (the
experiments' COLUMNS), on 2 cores: ``tunnel_cosim.sweep`` on a LocalCluster of 2 worker
processes (one thread each), and ``runner::run_all`` on a rayon pool of 2 threads (called
through the package's ``_native.rayon_sweep``, with the GIL released). Figures:

- per-run overhead: runs of one 10 ms step, where nearly all the time is what surrounds
  the simulation (rayon: the batch's shared system and FMUs, one Simulation::new a run;
  Dask: a task a run, its ``simulate`` on the worker's cached system and FMUs, one
  Simulation::new, the row back to the client), wall time / runs;
- throughput: 200 runs of 20 s simulated (2000 steps) each, runs per wall second;
- the LocalCluster's start and close, which ``client=None`` pays once per call.

Usage: .venv/bin/python tools/bench_sweep.py [--out FILE.md] [--runs 200] [--tiny 200]
"""
import argparse
import os
import pathlib
import statistics
import time

import tunnel_cosim
from dask.distributed import Client, LocalCluster
from tunnel_cosim import _native

ROOT = pathlib.Path(__file__).resolve().parents[1]
STRAIGHT = str(ROOT / "scenarios" / "straight.ssp")
# crates/experiments/src/runner.rs COLUMNS: what the rayon runner records.
COLUMNS = ["robot.x", "robot.y", "robot.theta", "robot.v", "controller.heading_error", "controller.cross_track_error",
           "controller.theta_ref", "controller.kp", "controller.ki", "controller.kd", "controller.progress",
           "controller.finished"]
STEP = 0.01


def runs(n):
    """n distinct runs: seed, interference and FNN on or off vary."""
    return [{"terrain.seed": k + 1, "terrain.interference": ["none", "intermittent", "continuous"][k % 3],
             "controller.fnn_enabled": k % 2 == 0} for k in range(n)]


def as_params(run):
    return [f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in run.items()]


def time_rayon(batch, stop_time, threads=2):
    return _native.rayon_sweep(STRAIGHT, [as_params(r) for r in batch], stop_time=stop_time, step=STEP, threads=threads)


def time_dask(client, batch, stop_time):
    started = time.perf_counter()
    frame = tunnel_cosim.sweep(STRAIGHT, batch, client=client, stop_time=stop_time, step=STEP, columns=COLUMNS)
    wall = time.perf_counter() - started
    assert (frame["status"] == "ok").all(), frame["status"].unique()
    return wall, frame


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--tiny", type=int, default=200)
    ap.add_argument("--repetitions", type=int, default=3)
    a = ap.parse_args()

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    client.wait_for_workers(2)
    cluster_start = time.perf_counter() - started
    try:
        # Warm-up: every worker has imported the package and read the files once.
        time_dask(client, runs(4), STEP)
        time_rayon(runs(4), STEP)

        tiny = runs(a.tiny)
        rayon_tiny = [time_rayon(tiny, STEP) for _ in range(a.repetitions)]
        dask_tiny = [time_dask(client, tiny, STEP)[0] for _ in range(a.repetitions)]
        seq_started = time.perf_counter()
        for r in tiny:
            tunnel_cosim.simulate(STRAIGHT, stop_time=STEP, step=STEP, columns=COLUMNS, parameters=r)
        seq_tiny = time.perf_counter() - seq_started

        full = runs(a.runs)
        rayon_full = [time_rayon(full, 20.0) for _ in range(a.repetitions)]
        dask_results = [time_dask(client, full, 20.0) for _ in range(a.repetitions)]
        dask_full = [w for w, _ in dask_results]
        in_task = statistics.median(dask_results[0][1]["wall_time"])
    finally:
        started = time.perf_counter()
        client.close()
        cluster.close()
        cluster_close = time.perf_counter() - started

    med = statistics.median
    span = lambda xs: f"{min(xs):.3f}–{max(xs):.3f}"
    lines = [
        f"Runs of scenarios/straight.ssp recording the experiments' 12 columns, 2 cores; median of {a.repetitions} (min–max), {os.cpu_count()} CPUs seen.",
        "",
        "| | rayon runner, 2 threads | Dask sweep, LocalCluster 2 processes | Dask ÷ rayon |",
        "|---|---|---|---|",
        f"| {a.tiny} runs of one 10 ms step: wall s | {med(rayon_tiny):.3f} ({span(rayon_tiny)}) | {med(dask_tiny):.3f} ({span(dask_tiny)}) | {med(dask_tiny) / med(rayon_tiny):.1f}x |",
        f"| per-run overhead, ms (wall ÷ runs, 2 at a time) | {1e3 * med(rayon_tiny) / a.tiny:.2f} | {1e3 * med(dask_tiny) / a.tiny:.2f} | |",
        f"| {a.runs} runs of 20 s (2000 steps each): wall s | {med(rayon_full):.3f} ({span(rayon_full)}) | {med(dask_full):.3f} ({span(dask_full)}) | {med(dask_full) / med(rayon_full):.2f}x |",
        f"| throughput, runs/s | {a.runs / med(rayon_full):.1f} | {a.runs / med(dask_full):.1f} | |",
        "",
        f"Around these: one `simulate` of one step in this process (cached system, instantiate, one step, no Dask) "
        f"takes {1e3 * seq_tiny / a.tiny:.2f} ms; a 20 s run inside its Dask task takes {1e3 * in_task:.1f} ms (median); "
        f"the LocalCluster of 2 worker processes starts in {cluster_start:.2f} s and closes in {cluster_close:.2f} s "
        "(`sweep(client=None)` pays both once per call; not in the rows above).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        pathlib.Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
