"""tools/e6_sweep.py: E6's run list as Dask sweeps gives the rayon runner's per-run figures
bit for bit, and the same summary; what it refuses and how it reports a difference."""
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from dask.distributed import LocalCluster

from conftest import ROOT
from tunnel_cosim import _native

SCRIPT = ROOT / "tools" / "e6_sweep.py"
SCENARIOS = ROOT / "scenarios"
# A fixed PID of E3's grid in place of the grid search's winner: the test compares
# engines on one run list, not controllers (the search is E3's, hundreds of runs).
BEST = (0.5, 1.3, 0.3)
PLANTS = 2
RUNS_PER_PLANT = 15  # (4 straight + 1 keypoints) x 3 controllers


def script(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def run_list(tmp_path_factory):
    if not (SCENARIOS / "keypoints.ssp").is_file():
        pytest.fail(f"{SCENARIOS}/keypoints.ssp is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    path = tmp_path_factory.mktemp("e6") / "e6_runs.csv"
    assert _native.e6_new_runs(str(path), seed=1, plants=PLANTS, best=BEST) == PLANTS * RUNS_PER_PLANT
    return path


@pytest.fixture(scope="module")
def rayon(run_list, tmp_path_factory):
    """The list on the built-in rayon runner (e6::run_list, as `tunnel-cosim experiments`), 2 threads."""
    results = tmp_path_factory.mktemp("rayon")
    started = time.perf_counter()
    report = _native.e6_rayon(str(run_list), str(results), scenarios=str(SCENARIOS), threads=2)
    wall = time.perf_counter() - started
    return results, report, wall


def test_the_sweep_gives_the_rayon_runners_figures_and_summary_bit_for_bit(run_list, rayon, tmp_path):
    rayon_results, rayon_report, rayon_wall = rayon
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        started = time.perf_counter()
        done = script("--runs", run_list, "--results", tmp_path, "--scheduler", cluster.scheduler_address,
                      "--compare", rayon_results / "e6_figures.csv")
        dask_wall = time.perf_counter() - started
    assert done.returncode == 0, done.stdout + done.stderr
    n = PLANTS * RUNS_PER_PLANT
    assert f"all {n} runs bit-identical" in done.stdout
    assert f"{n} runs on Dask, 2 workers at {cluster.scheduler_address}" in done.stdout
    assert rayon_report["summary"] in done.stdout, "the same tables, from the same figures"

    ours, theirs = pd.read_csv(tmp_path / "e6_figures.csv"), pd.read_csv(rayon_results / "e6_figures.csv")
    assert list(ours["run"]) == list(range(n))
    pd.testing.assert_frame_equal(ours, theirs, check_exact=True)
    # Figures that say something: each route's own on every run, the controllers apart.
    straight, keypoints = ours[ours["route"] == "straight"], ours[ours["route"] == "keypoints"]
    assert (len(straight), len(keypoints)) == (PLANTS * 12, PLANTS * 3)
    assert straight["peak_steering_deg"].gt(0).all() and straight["cross_track_rms_cm"].gt(0).all()
    assert straight["key_position_miss_cm"].isna().all() and keypoints["peak_steering_deg"].isna().all()
    assert keypoints["key_position_miss_cm"].gt(0).all()
    assert straight.groupby("controller")["peak_steering_deg"].sum().nunique() == 3
    assert (tmp_path / "e6_robustness.png").is_file() and (tmp_path / "e6_distributions.csv").read_text() == \
        (rayon_results / "e6_distributions.csv").read_text()
    print(f"\n{n} E6 runs: rayon runner 2 threads {rayon_wall:.1f} s; the script on a LocalCluster of 2 workers "
          f"{dask_wall:.1f} s (its start, the package's import and the report included)")


def test_a_run_list_made_with_best_is_the_experiments_list_of_those_plants(run_list, rayon, tmp_path):
    rayon_results, _, _ = rayon
    done = script("--best", ",".join(map(str, BEST)), "--plants", 1, "--rayon", "--threads", 2, "--results", tmp_path,
                  "--compare", rayon_results / "e6_figures.csv")
    assert done.returncode == 0, done.stdout + done.stderr
    made = (tmp_path / "e6_runs.csv").read_text().splitlines()
    assert made == run_list.read_text().splitlines()[:1 + RUNS_PER_PLANT], "the first plant's runs, line for line"
    assert f"compared with {rayon_results / 'e6_figures.csv'}: {RUNS_PER_PLANT} runs in both" in done.stdout
    assert f"all {RUNS_PER_PLANT} runs bit-identical" in done.stdout


def test_a_failed_run_fails_the_script_with_the_masters_message(run_list, tmp_path):
    lines = run_list.read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index("max_speed")] = "-1"
    broken = tmp_path / "e6_runs.csv"
    broken.write_text("\n".join([lines[0], ",".join(row)] + lines[2:]) + "\n")
    done = script("--runs", broken, "--plants", 1, "--workers", 2, "--results", tmp_path / "out")
    assert done.returncode == 1
    # The master refuses the value outside its declared range (the input's fault); its
    # message comes back as the run's status.
    assert "!! run 0 (E6 plant 0 straight single continuous fnn_pid): BrokenInput: system " in done.stdout
    assert "parameter robot.max_speed = -1: below the variable's minimum" in done.stdout
    assert done.stdout.count("!! run ") == 1 and f"1 of {RUNS_PER_PLANT} runs failed; no figures written" in done.stderr
    assert not (tmp_path / "out" / "e6_figures.csv").exists()


def test_compare_reports_a_difference_of_one_ulp_and_a_missing_figure(rayon, tmp_path):
    import e6_sweep  # tools/, on the path through conftest

    rayon_results, _, _ = rayon
    original = rayon_results / "e6_figures.csv"
    assert e6_sweep.compare(original, original) == 0
    frame = pd.read_csv(original)
    frame.loc[3, "peak_steering_deg"] = np.nextafter(frame.loc[3, "peak_steering_deg"], np.inf)
    frame.loc[5, "cross_track_rms_cm"] = np.nan
    doctored = tmp_path / "doctored.csv"
    frame.to_csv(doctored, index=False)
    assert e6_sweep.compare(original, doctored) == 2
    frame["run"] += 1000
    frame.to_csv(doctored, index=False)
    assert e6_sweep.compare(original, doctored) == -1, "no run in common"
