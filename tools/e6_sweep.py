"""E6, the robustness Monte Carlo (crates/experiments/src/e6.rs), as Dask sweeps: E6's run list
through ``tunnel_cosim.sweep`` on a LocalCluster (the default) or the workers of a
scheduler (``--scheduler ADDRESS``), giving the same per-run figures and the same summary
as the rayon runner of ``tunnel-cosim experiments``.

Nothing of E6 is written here; it is the Rust library's, through ``tunnel_cosim._native``:
the run list (read from an ``e6_runs.csv``, or made by ``e6::runs`` with ``--best``), each
run's scenario, parameters, stop time, step, recorded columns and its end a second after
the route is finished (``E6Run::spec``, ``RunSpec::options``), each run's figures
(``e6::measure``, evaluated on the worker), and the distributions, the verdict, the CSVs,
the box plots and the summary tables (``e6::assemble``, ``e6::write_figures``,
``e6_tables``). This script groups the runs by scenario and stop time, runs one sweep per
group, and hands the figures back. ``--rayon`` runs the same list with the built-in
rayon runner instead (``e6::run_list``, what ``tunnel-cosim experiments`` runs), and
``--compare FILE`` sets the per-run figures against another run's ``e6_figures.csv``:
the same FMUs and the same master give the same bits, so every difference should be 0.

Usage (from the repository root, the package installed into .venv; tools/test does it):

  .venv/bin/python tools/e6_sweep.py --runs results/e6_runs.csv --compare results/e6_figures.csv
  .venv/bin/python tools/e6_sweep.py --best 0.5,1.3,0.3 --plants 2        # a run list of its own
  .venv/bin/python tools/e6_sweep.py --scheduler tcp://host:8786 --ship   # on a cluster

Writes into ``--results`` (default results/e6_sweep): ``e6_figures.csv`` (one row per
run), ``e6_distributions.csv``, the box plots ``e6_robustness.png``/``.svg`` and, with
``--best``, the ``e6_runs.csv`` it made. Exit status 1 when a run failed or a compared
figure differs.
"""
import argparse
import math
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
FIGURES = ["peak_steering_deg", "cross_track_rms_cm", "key_position_miss_cm"]
IDENTITY = ["plant", "route", "scene", "interference", "seed", "controller"]


def figures(result, route):
    """One run's figures on the worker: e6::measure of the recorded columns (through the
    binding; nothing is computed here). The import is inside, so the function travels by
    value and needs only the installed package on the worker."""
    from tunnel_cosim import _native

    return _native.e6_figures(route, result)


def groups(specs):
    """The runs by what one sweep shares: scenario, stop time, step, columns, end."""
    by = {}
    for s in specs:
        key = (s["scenario"], s["route"], s["stop_time"], s["step"], tuple(s["columns"]), s["end_after"])
        by.setdefault(key, []).append(s)
    return by


def run_sweeps(specs, client, ship):
    """Every run through tunnel_cosim.sweep, one sweep per group; returns the figures in
    the order of ``specs`` and the failed runs (run id, label, status)."""
    import functools

    import tunnel_cosim

    figures_of, failed = {}, []
    for (scenario, route, stop_time, step, columns, end_after), members in groups(specs).items():
        started = time.perf_counter()
        frame = tunnel_cosim.sweep(scenario, [s["parameters"] for s in members], client=client, stop_time=stop_time,
                                   step=step, columns=list(columns), end_after=end_after, ship=ship,
                                   metrics={"figures": functools.partial(figures, route=route)})
        print(f"  {len(members)} {route} runs of {os.path.basename(scenario)} (stop time {stop_time} s): "
              f"{time.perf_counter() - started:.1f} s wall, {frame['wall_time'].sum():.1f} s in the workers' runs",
              file=sys.stderr)
        for s, (_, row) in zip(members, frame.iterrows()):
            if row["status"] == "ok":
                figures_of[s["run"]] = row["figures"]
            else:
                failed.append((s["run"], s["label"], row["status"]))
    return [(s["run"], *figures_of[s["run"]]) for s in specs if s["run"] in figures_of], failed


def compare(ours, theirs):
    """Per-run figures of two e6_figures.csv files, matched by run id: the largest
    |difference| of each figure (NaN in both is equal, NaN in one is a difference), and
    the runs that differ at all. Returns the number of differing runs (-1: nothing matched)."""
    import numpy as np
    import pandas as pd

    a, b = pd.read_csv(ours), pd.read_csv(theirs)
    both = a.merge(b, on="run", suffixes=("", "_other"))
    print(f"compared with {theirs}: {len(both)} runs in both ({len(a)} here, {len(b)} there)")
    if both.empty:
        print("!! no run in common")
        return -1
    differ = np.zeros(len(both), dtype=bool)
    for c in IDENTITY + ["finished"]:
        mismatch = both[c].astype(str) != both[f"{c}_other"].astype(str)
        if mismatch.any():
            print(f"!! {c} differs in {mismatch.sum()} runs: not the same run list")
        differ |= mismatch.to_numpy()
    for c in FIGURES:
        x, y = both[c].to_numpy(float), both[f"{c}_other"].to_numpy(float)
        nan_x, nan_y = np.isnan(x), np.isnan(y)
        equal = (x == y) | (nan_x & nan_y)
        finite = ~(nan_x | nan_y)
        largest = np.abs(x[finite] - y[finite]).max(initial=0.0)
        largest = math.inf if (nan_x != nan_y).any() else largest
        print(f"  {c}: max |difference| {largest:.3g} over {finite.sum()} runs with a value; "
              f"{(~equal).sum()} runs not bit-identical")
        differ |= ~equal
    if differ.any():
        print(f"!! {differ.sum()} of {len(both)} runs differ: runs {list(both['run'][differ])[:20]}")
    else:
        print(f"  all {len(both)} runs bit-identical")
    return int(differ.sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default=str(ROOT / "results" / "e6_runs.csv"),
                    help="the run list, as `tunnel-cosim experiments` writes it (default results/e6_runs.csv)")
    ap.add_argument("--best", metavar="KP,KI,KD",
                    help="make the run list instead (e6::runs, the experiments' seed and plants) with this best fixed "
                         "PID, written to RESULTS/e6_runs.csv; --plants plants are sampled (default 200)")
    ap.add_argument("--seed", type=int, default=1, help="with --best: the experiments' --seed (default 1)")
    ap.add_argument("--plants", type=int, help="only the runs of the first N plants (with --best: sample N)")
    ap.add_argument("--results", default=str(ROOT / "results" / "e6_sweep"), help="output folder (default results/e6_sweep)")
    ap.add_argument("--scenarios", default=str(ROOT / "scenarios"), help="folder of straight.ssp and keypoints.ssp")
    ap.add_argument("--step", type=float, default=0.01, help="communication step, as `experiments --step` (default 0.01)")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:8786); default a LocalCluster "
                                                           "of one single-threaded worker process per core")
    ap.add_argument("--workers", type=int, help="LocalCluster worker processes (default one per core)")
    ap.add_argument("--ship", action="store_true", help="send the .ssp files to the workers (no shared file system)")
    ap.add_argument("--rayon", action="store_true", help="run the list with the built-in rayon runner instead of Dask")
    ap.add_argument("--threads", type=int, default=0, help="with --rayon: threads (default 0, every core)")
    ap.add_argument("--compare", metavar="FILE", help="another run's e6_figures.csv to set the per-run figures against")
    a = ap.parse_args()

    from tunnel_cosim import _native

    results = pathlib.Path(a.results).resolve()
    results.mkdir(parents=True, exist_ok=True)
    runs = pathlib.Path(a.runs).resolve()
    if a.best:
        kp, ki, kd = (float(x) for x in a.best.split(","))
        runs = results / "e6_runs.csv"
        n = _native.e6_new_runs(str(runs), seed=a.seed, plants=a.plants if a.plants is not None else _native.E6_PLANTS,
                                best=(kp, ki, kd))
        print(f"run list: {n} runs made (seed {a.seed}, best fixed PID {kp} / {ki} / {kd}) into {runs}")
    elif not runs.is_file():
        sys.exit(f"{runs} is missing: run `tunnel-cosim experiments` (tools/run does), or give --best KP,KI,KD")
    specs = _native.e6_specs(str(runs), scenarios=str(pathlib.Path(a.scenarios).resolve()), step=a.step, plants=a.plants)
    subset = "" if a.plants is None else f" (those of its first {a.plants} plant{'s' if a.plants != 1 else ''})"
    print(f"{len(specs)} runs of {runs}{subset}")

    started = time.perf_counter()
    if a.rayon:
        engine = f"the rayon runner, {a.threads or os.cpu_count()} threads"
        report = _native.e6_rayon(str(runs), str(results), scenarios=str(pathlib.Path(a.scenarios).resolve()), step=a.step,
                                  plants=a.plants, threads=a.threads)
    else:
        from dask.distributed import Client, LocalCluster

        cluster = None
        if a.scheduler:
            client = Client(a.scheduler)
        else:
            cluster = LocalCluster(n_workers=a.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        try:
            workers = len(client.scheduler_info()["workers"])
            engine = f"Dask, {workers} workers at {client.scheduler.address}"
            print(f"sweeping on {engine}", file=sys.stderr)
            measured, failed = run_sweeps(specs, client, a.ship)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        if failed:
            for run, label, status in failed:
                print(f"!! run {run} ({label}): {status}")
            sys.exit(f"{len(failed)} of {len(specs)} runs failed; no figures written")
        report = _native.e6_report(str(runs), measured, str(results), plants=a.plants)
    wall = time.perf_counter() - started
    print(f"\nE6: {report['plants']} plants, {len(specs)} runs on {engine}: {wall:.1f} s wall. Runs that did not "
          f"finish their route (counted as infinitely bad): {report['unfinished'][0]} FNN-PID, {report['unfinished'][1]} "
          f"fixed at the base gains, {report['unfinished'][2]} best fixed.\n")
    print(report["summary"])
    print("wrote:\n" + "\n".join(f"  {f}" for f in report["files"]))
    if a.compare:
        differing = compare(results / "e6_figures.csv", a.compare)
        if differing != 0:
            sys.exit(1)


if __name__ == "__main__":
    main()
