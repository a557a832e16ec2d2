import pathlib
import sys

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]
# tools/fmpy_ssp.py is shared with the benchmark's fmpy side.
sys.path.insert(0, str(ROOT / "tools"))
DIST = ROOT / "dist"
COSIM = ROOT / "target" / "release" / "tunnel-cosim"


def fmu_path(name: str) -> str:
    path = DIST / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    return str(path)


def cosim_binary() -> pathlib.Path:
    if not COSIM.is_file():
        pytest.fail(f"{COSIM} is missing: run `cargo build --release` (tools/test builds it)")
    return COSIM


def _slave(fmu, name):
    """An FMU2Slave on a fresh extraction of `fmu`, the value references by name, and the
    extraction folder (the caller removes it)."""
    md = read_model_description(fmu)
    unzipdir = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return slave, vrs, unzipdir


@pytest.fixture
def robot_fmu() -> str:
    return fmu_path("TrackedRobot")
