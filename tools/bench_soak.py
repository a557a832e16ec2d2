#!/usr/bin/env python3
"""Soak of the Python package (issue 24), for tools/bench: many `tunnel_cosim.simulate`
calls in one process with its resident memory, open file descriptors and the master's
temporary folders sampled, then four threads simulating at once against the same runs
made one after another. Writes a Markdown section (target/bench/soak.md) and exits 1
when a threaded result differs from its sequential twin.

    .venv/bin/python tools/bench_soak.py [--calls 10000] [--out target/bench/soak.md]
"""

import argparse
import atexit
import os
import shutil
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

# A temporary folder of this process's own, set before the master is loaded: what the
# master leaves in it is ours alone, whatever else runs on the machine.
PRIVATE_TMP = tempfile.mkdtemp(prefix="bench-soak-")
os.environ["TMPDIR"] = PRIVATE_TMP
tempfile.tempdir = PRIVATE_TMP
REPORT = []  # the Markdown file, once written


def left_at_exit():
    """Registered before the package, so it runs after the package's own clean-up."""
    left = os.listdir(PRIVATE_TMP)
    if REPORT:
        with open(REPORT[0], "a") as f:
            f.write(f"Temporary folders left when the interpreter exited: {len(left)}.\n")
    print(f"temporary folders left when the interpreter exited: {len(left)} {left}")
    shutil.rmtree(PRIVATE_TMP, ignore_errors=True)


atexit.register(left_at_exit)

import tunnel_cosim  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


def resident_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def open_fds():
    return len(os.listdir("/proc/self/fd")) - 1  # the listing's own


def master_temp_folders():
    """The folders the master unpacked into in this process's temporary folder."""
    return len(os.listdir(PRIVATE_TMP))


def calls_soak(calls, stop_time):
    """`calls` simulate calls of straight.ssp (default cache=True), sampled every tenth."""
    system = SCENARIOS / "straight.ssp"
    before = (resident_kib(), open_fds(), master_temp_folders())
    samples = []
    every = max(calls // 10, 1)
    rows = 0
    t0 = time.perf_counter()
    for i in range(1, calls + 1):
        rows += len(tunnel_cosim.simulate(system, stop_time=stop_time))
        if i % every == 0:
            samples.append((i, resident_kib(), open_fds(), master_temp_folders()))
    wall = time.perf_counter() - t0
    return before, samples, wall, rows


# Four different runs: each thread has its own system or parameters.
RUNS = [
    ("keypoints.ssp", {}),
    ("keypoints.ssp", {"controller.fnn_enabled": False}),
    ("curve.ssp", {}),
    ("straight.ssp", {}),
]


def run(job, stop_time):
    name, parameters = job
    return tunnel_cosim.simulate(SCENARIOS / name, stop_time=stop_time, parameters=parameters)


def threads_against_sequential(stop_time):
    # Loading is cached per process: a first pass loads every system, so neither timed
    # pass below pays for unpacking.
    for job in RUNS:
        run(job, 0.1)
    t0 = time.perf_counter()
    sequential = [run(job, stop_time) for job in RUNS]
    t_sequential = time.perf_counter() - t0
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=len(RUNS)) as pool:
        threaded = list(pool.map(lambda job: run(job, stop_time), RUNS))
    t_threaded = time.perf_counter() - t0
    same = [a.dtype == b.dtype and a.tobytes() == b.tobytes() for a, b in zip(sequential, threaded)]
    rows = [len(a) for a in sequential]
    return same, rows, t_sequential, t_threaded


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=10_000)
    parser.add_argument("--call-stop-time", type=float, default=0.1,
                        help="stop time [s] of each of the many calls (10 ms steps)")
    parser.add_argument("--thread-stop-time", type=float, default=300.0,
                        help="stop time [s] of each of the four threaded runs")
    parser.add_argument("--out", type=Path, default=ROOT / "target" / "bench" / "soak.md")
    args = parser.parse_args()

    before, samples, wall, rows = calls_soak(args.calls, args.call_stop_time)
    first, last = samples[0], samples[-1]
    rss = [s[1] for s in samples]
    fds = [s[2] for s in samples]
    folders = [s[3] for s in samples]
    out = []
    out.append(f"### 11. Soak of the Python package: {args.calls} `tunnel_cosim.simulate` calls of "
               f"straight.ssp (stop_time {args.call_stop_time} s, default cache=True) in one process, "
               "sampled every tenth of the calls\n")
    out.append("| calls | rows returned | wall | ms/call | RSS before | RSS at the first tenth | RSS at the end "
               "| RSS min–max | growth first tenth → end | open fds (before; min–max) "
               "| tunnel-cosim temp folders (before; min–max) |")
    out.append("|" + "---|" * 11)
    out.append(f"| {args.calls} | {rows} | {wall:.1f} s | {wall / args.calls * 1e3:.2f} "
               f"| {before[0] / 1024:.1f} MiB | {first[1] / 1024:.1f} MiB | {last[1] / 1024:.1f} MiB "
               f"| {min(rss) / 1024:.1f}–{max(rss) / 1024:.1f} MiB | {last[1] - first[1]:+d} KiB "
               f"| {before[1]}; {min(fds)}–{max(fds)} | {before[2]}; {min(folders)}–{max(folders)} |")
    out.append("")
    out.append("Samples (calls: RSS KiB, fds, temp folders): "
               + "; ".join(f"{i}: {r}, {f}, {d}" for i, r, f, d in samples))
    out.append("")

    same, run_rows, t_seq, t_thr = threads_against_sequential(args.thread_stop_time)
    out.append(f"### 12. Four threads simulating at once in one Python process against the same four "
               f"runs one after another (stop_time {args.thread_stop_time} s, 10 ms)\n")
    out.append("| run | rows | threaded result = sequential, bit for bit |")
    out.append("|---|---|---|")
    for (name, parameters), n, ok in zip(RUNS, run_rows, same):
        label = name + "".join(f", {k}={v}" for k, v in parameters.items())
        out.append(f"| {label} | {n} | {'yes' if ok else 'NO'} |")
    out.append("")
    out.append(f"Wall: sequential {t_seq:.2f} s, four threads {t_thr:.2f} s ({t_seq / t_thr:.2f}x), "
               f"on {os.cpu_count()} cores.")
    out.append("")
    text = "\n".join(out)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text + "\n")
    REPORT.append(args.out)
    if not all(same):
        print("!! a threaded result differs from its sequential run", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
