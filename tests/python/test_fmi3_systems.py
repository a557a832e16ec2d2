"""Our systems with FMI 3.0 components (issue 20): each shipped system, its FMUs swapped
for their FMI 3.0 twins (dist/fmi3/), and one that mixes 2.0 and 3.0 components, run in
our master with every recorded output bit-identical to the all-2.0 system.
"""
import subprocess
import zipfile

import pytest

from conftest import ROOT, cosim_binary

MODELS = ["TrackedRobot", "FnnPidController", "Terrain", "Sensors"]


def with_fmi3(ssp, out, models):
    """`ssp` with resources/<Model>.fmu of each of `models` replaced by its FMI 3.0 twin."""
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            model = item.filename.removeprefix("resources/").removesuffix(".fmu")
            if model in models:
                dst.write(ROOT / "dist" / "fmi3" / f"{model}.fmu", item.filename)
            else:
                dst.writestr(item, src.read(item))
    return out


def run(system, out, *options, stop_time=20):
    done = subprocess.run([str(cosim_binary()), "simulate", str(system), "--stop-time", str(stop_time),
                           "--output", str(out), *map(str, options)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return [line for line in out.read_text().splitlines() if not line.startswith("#")], done.stderr


@pytest.mark.parametrize("system", ["straight", "curve", "keypoints"])
@pytest.mark.parametrize("fmi3", [MODELS, ["TrackedRobot", "Terrain"]], ids=["all-3.0", "mixed"])
def test_a_system_with_fmi3_components_equals_the_all_fmi2_one(system, fmi3, tmp_path):
    shipped = ROOT / "scenarios" / f"{system}.ssp"
    if not (ROOT / "dist" / "fmi3" / "TrackedRobot.fmu").is_file():
        pytest.fail("dist/fmi3 is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    reference, _ = run(shipped, tmp_path / "fmi2.csv")
    swapped, _ = run(with_fmi3(shipped, tmp_path / "fmi3.ssp", fmi3), tmp_path / "fmi3.csv")
    assert len(reference) == 1 + 2001 and swapped[0] == reference[0], swapped[0]
    assert swapped == reference, "every row and column, bit for bit (the CSV's round-trip digits)"


def test_fmi3_states_roll_back_as_fmi2_states_do(tmp_path):
    """Step doubling rolls every FMU back once per step (fmi3GetFMUState / fmi3SetFMUState
    against fmi2GetFMUstate / fmi2SetFMUstate): with all four FMUs as 3.0 the controlled
    run, its rejected steps included, equals the all-2.0 one bit for bit."""
    shipped = ROOT / "scenarios" / "keypoints.ssp"
    control = ("--step-control", "--step-error", "step-doubling", "--tolerance", 1e-3, "--min-step", 1e-3,
               "--record-steps")
    reference, said = run(shipped, tmp_path / "fmi2.csv", *control, stop_time=2)
    rejected = int(said.split("steps (")[1].split(" rejected")[0])
    assert rejected > 0, said
    swapped, _ = run(with_fmi3(shipped, tmp_path / "fmi3.ssp", MODELS), tmp_path / "fmi3.csv", *control, stop_time=2)
    assert len(reference) > 1 + 100 and swapped == reference
