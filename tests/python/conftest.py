import os
import pathlib
import sys
import tempfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]

# The whole suite, and every process it starts, writes its temporary files into a folder
# of its own, so that pytest_sessionfinish can tell whether anything of ours was left
# behind (issue 24) without counting other work on the machine.
SUITE_TEMP = tempfile.mkdtemp(prefix="suite-temp-")
os.chmod(SUITE_TEMP, 0o1777)  # as /tmp: test_hostile runs the CLI as an unprivileged user
os.environ["TMPDIR"] = SUITE_TEMP
tempfile.tempdir = SUITE_TEMP


def _ours_left():
    return sorted(n for n in os.listdir(SUITE_TEMP) if n.startswith("tunnel-cosim"))


def pytest_sessionfinish(session, exitstatus):
    import shutil

    try:
        import tunnel_cosim
    except ImportError:
        tunnel_cosim = None
    if tunnel_cosim is not None:
        tunnel_cosim._native.at_exit()  # what this process's own atexit will do
    left = _ours_left()
    if left:
        print(f"\n!! the suite left {len(left)} temporary folders of ours behind: {left[:10]}")
        session.exitstatus = 1
    else:
        shutil.rmtree(SUITE_TEMP, ignore_errors=True)
        if os.path.exists(SUITE_TEMP):
            # A child process still writing there made the removal fail: once more when
            # this interpreter ends.
            import atexit
            atexit.register(shutil.rmtree, SUITE_TEMP, ignore_errors=True)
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


PEER_MODULES = ("libcosimpy", "ecospy")


def peers_or_skip():
    """Skip the calling test when the peer masters (libcosim, Ecos) are not installed:
    tools/toolchain writes why into .venv/peers-skipped when it could not install them."""
    import importlib.util

    skipped = ROOT / ".venv" / "peers-skipped"
    if skipped.is_file():
        pytest.skip(f"peer masters not installed: {skipped.read_text().strip()}")
    for module in PEER_MODULES:
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not installed in this Python (tools/toolchain installs it)")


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
