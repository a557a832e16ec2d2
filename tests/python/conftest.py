import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"


def fmu_path(name: str) -> str:
    path = DIST / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    return str(path)


@pytest.fixture
def robot_fmu() -> str:
    return fmu_path("TrackedRobot")
