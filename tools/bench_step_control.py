#!/usr/bin/env python3
"""Step-size control against fixed step on the two-mass oscillator (issue 21): for each
tolerance, the controlled run's error against the exact monolithic solution and its FMU
steps (accepted and rejected, both FMUs), and the fewest fixed steps that reach the same
error (found by bisection on the number of steps). Prints a Markdown table and writes it
to the file given. Counts steps, not seconds, so load on the machine does not matter.

    .venv/bin/python tools/bench_step_control.py target/bench/step_control.md
"""
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "python"), str(ROOT / "tools")]

import c_fmus  # noqa: E402
from test_master import read_csv, write_ssd  # noqa: E402
from test_step_control import STOP, error, oscillator  # noqa: E402

COSIM = ROOT / "target" / "release" / "tunnel-cosim"


def run(ssd, out, *options):
    done = subprocess.run([str(COSIM), "simulate", str(ssd), "--stop-time", str(STOP), "--output", str(out),
                           *map(str, options)], capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(done.stderr)
    return read_csv(out), done.stderr


def fixed_error(ssd, folder, steps):
    r, _ = run(ssd, folder / f"fixed{steps}.csv", "--step", STOP / steps)
    return error(r)


# The oscillator of tests/python/test_step_control.py (lightly damped: its fast mode
# rings through the whole run) and a damped one (the same masses and springs, dampers
# five to ten times stronger: a transient that dies out), where a variable step has
# something to gain.
DAMPED = ({"d": 2.0, "d_c": 8.0}, {"d": 3.0, "d_c": 8.0})


def table(folder, ssd, estimator):
    rows = []
    for tolerance in (1e-2, 1e-3, 1e-4):
        r, said = run(ssd, folder / "controlled.csv", "--step", 0.01, "--output-interval", 1, "--step-control",
                      "--tolerance", tolerance, "--record-steps", "--step-error", estimator)
        accepted = int(said.split(": ")[1].split(" steps")[0])
        rejected = int(said.split("steps (")[1].split(" rejected")[0])
        tried = int(said.split("rolled back, ")[1].split(" tried")[0])
        target = error(r)
        # The fewest fixed steps with an error at most the controlled run's: the error
        # falls with the step (first order), so bisect on the count (to 0.5 %).
        low, high = 1, 1000
        while fixed_error(ssd, folder, high) > target:
            low, high = high, high * 2
        while high - low > max(1, low // 200):
            middle = (low + high) // 2
            if fixed_error(ssd, folder, middle) <= target:
                high = middle
            else:
                low = middle
        rows.append((tolerance, target, accepted, rejected, 2 * tried, 2 * high, high / tried))
    return rows


def main(out_file):
    import test_step_control as system
    lines = ["| oscillator | estimate | tolerance | max error [m] | accepted | rejected | FMU steps, controlled | FMU steps, fixed step at that error | fixed / controlled |",
             "|---|---|---|---|---|---|---|---|---|"]
    for label, changes in (("lightly damped (the test's)", ({}, {})), ("damped", DAMPED)):
        system.M1.update(changes[0])
        system.M2.update(changes[1])
        for estimator in ("input-change", "step-doubling"):
            with tempfile.TemporaryDirectory() as tmp:
                folder = pathlib.Path(tmp)
                ssd = oscillator(folder, c_fmus.build("Mass", folder))
                for t, e, a, r, c, f, q in table(folder, ssd, estimator):
                    lines.append(f"| {label} | {estimator} | {t:g} | {e:.3e} | {a} | {r} | {c} | {f} | {q:.1f}x |")
    text = "\n".join(lines) + "\n"
    print(text)
    pathlib.Path(out_file).write_text(text)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "target/bench/step_control.md")
