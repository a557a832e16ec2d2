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


def run(system, out):
    done = subprocess.run([str(cosim_binary()), "simulate", str(system), "--stop-time", "20",
                           "--output", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return [line for line in out.read_text().splitlines() if not line.startswith("#")]


@pytest.mark.parametrize("system", ["straight", "curve", "keypoints"])
@pytest.mark.parametrize("fmi3", [MODELS, ["TrackedRobot", "Terrain"]], ids=["all-3.0", "mixed"])
def test_a_system_with_fmi3_components_equals_the_all_fmi2_one(system, fmi3, tmp_path):
    shipped = ROOT / "scenarios" / f"{system}.ssp"
    if not (ROOT / "dist" / "fmi3" / "TrackedRobot.fmu").is_file():
        pytest.fail("dist/fmi3 is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    reference = run(shipped, tmp_path / "fmi2.csv")
    swapped = run(with_fmi3(shipped, tmp_path / "fmi3.ssp", fmi3), tmp_path / "fmi3.csv")
    assert len(reference) == 1 + 2001 and swapped[0] == reference[0], swapped[0]
    assert swapped == reference, "every row and column, bit for bit (the CSV's round-trip digits)"
