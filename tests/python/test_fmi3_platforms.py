"""The FMI 3.0 FMUs' foreign binaries, run on this x86-64 Linux machine.

`tests/platforms/fmu_run3.c`, a minimal FMI 3.0 host, is built with gcc, with
aarch64-linux-gnu-gcc and with x86_64-w64-mingw32-gcc. Each FMU's x86_64-linux binary
runs natively, its aarch64-linux binary under Debian's qemu-user
(`qemu-aarch64-static -L /usr/aarch64-linux-gnu`: no binfmt here, so qemu is named as the
runner) and its x86_64-windows DLL under wine, through the same calls, with the same
parameters and inputs off their defaults; the Float64 outputs after each of 100 steps
must be the same bits on all three. The darwin folders have no runner here; their static
checks (thin Mach-O of the right architecture, every FMI function, macOS 11) are in
tools/fmu-pack/tests/platforms.rs.

A platform fmu-pack could not build is named in dist/PLATFORMS.txt: its test is skipped
with that reason. A missing runner (qemu, a cross compiler, wine) skips with the package
to install; tools/test installs them.
"""
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from conftest import DIST, ROOT
from test_platforms import runners  # noqa: F401  (the wine runner and its prefix)
from test_platforms import _skipped

SOURCE = ROOT / "tests" / "platforms"
FMUS = sorted((DIST / "fmi3").glob("*.fmu"))
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"


def _binary(fmu, folder, extension, into):
    skipped = _skipped()
    if folder in skipped:
        pytest.skip(f"{folder} was not built: {skipped[folder]}")
    md = read_model_description(str(fmu))
    name = f"binaries/{folder}/{md.coSimulation.modelIdentifier}.{extension}"
    with zipfile.ZipFile(fmu) as z:
        assert name in z.namelist(), f"{fmu} has no {name}, and dist/PLATFORMS.txt does not say {folder} was skipped"
        z.extractall(into)
    return md, pathlib.Path(into) / name


@pytest.fixture(scope="module")
def runners3(tmp_path_factory, runners):  # noqa: F811
    out = tmp_path_factory.mktemp("fmu_run3")
    source = str(SOURCE / "fmu_run3.c")
    subprocess.run(["gcc", "-O2", "-o", str(out / "fmu_run3"), source, "-ldl"], check=True)
    gcc = runners["windows"][1].replace("fmu_run.exe", "")  # the folder of the fmu_run.exe
    mingw = shutil.which("x86_64-w64-mingw32-gcc")
    subprocess.run([mingw, "-O2", "-o", str(pathlib.Path(gcc) / "fmu_run3.exe"), source], check=True)
    found = {"linux": [str(out / "fmu_run3")],
             "windows": [runners["windows"][0], str(pathlib.Path(gcc) / "fmu_run3.exe")],
             "env": runners["env"], "aarch64": None}
    cross, qemu = shutil.which("aarch64-linux-gnu-gcc"), shutil.which("qemu-aarch64-static")
    if cross and qemu and pathlib.Path(AARCH64_SYSROOT, "lib").is_dir():
        subprocess.run([cross, "-O2", "-o", str(out / "fmu_run3.aarch64"), source, "-ldl"], check=True)
        found["aarch64"] = [qemu, "-L", AARCH64_SYSROOT, str(out / "fmu_run3.aarch64")]
    return found


def _settings(md):
    """Every Float64 input its start + 0.1 * (k + 1), every choice (an Int32 from 1) its
    last item, as test_platforms.py does for FMI 2.0."""
    args = []
    k = 0
    for v in md.modelVariables:
        if v.causality == "input" and v.type == "Float64":
            k += 1
            args.append(f"r{v.valueReference}={float(v.start or 0.0) + 0.1 * k!r}")
        elif v.causality == "parameter" and v.type == "Int32" and v.min == "1" and v.max is not None:
            args.append(f"i{v.valueReference}={v.max}")
    return args


def _run(command, env, library, md, resources):
    outputs = ",".join(str(v.valueReference) for v in md.modelVariables
                       if v.causality == "output" and v.type == "Float64")
    h = md.defaultExperiment.stepSize if md.defaultExperiment and md.defaultExperiment.stepSize else 0.01
    r = subprocess.run(command + [library, md.instantiationToken, resources, "100", repr(float(h)), outputs]
                       + _settings(md), env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{' '.join(command)} failed ({r.returncode}): {r.stderr[-2000:]}"
    lines = [line.rstrip("\r") for line in r.stdout.splitlines()]
    assert len(lines) == 101 and lines[-1] == "done", lines[-3:]
    rows = [line.split()[1:] for line in lines[:-1]]
    assert any(row != rows[0] for row in rows), "the outputs never change: the comparison would prove nothing"
    return lines


def _compare(reference, other, what):
    for k, (a, b) in enumerate(zip(reference, other)):
        assert a == b, f"step {k + 1}: x86_64-linux {a} != {what} {b}"


def test_every_fmi3_fmu_is_tested():
    assert FMUS, "no FMU in dist/fmi3/: run `cargo run --release -p fmu-pack` (tools/test does)"


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_aarch64_linux_under_qemu_equals_x86_64_linux_bit_for_bit(fmu, tmp_path, runners3):
    md, so = _binary(fmu, "x86_64-linux", "so", tmp_path)
    _, arm = _binary(fmu, "aarch64-linux", "so", tmp_path)
    if runners3["aarch64"] is None:
        pytest.skip("qemu-user or the aarch64 cross compiler is missing (Debian: apt-get install "
                    "qemu-user qemu-user-static gcc-aarch64-linux-gnu libc6-arm64-cross; tools/test does)")
    resources = f"{tmp_path / 'resources'}/"
    native = _run(runners3["linux"], runners3["env"], str(so), md, resources)
    emulated = _run(runners3["aarch64"], runners3["env"], str(arm), md, resources)
    _compare(native, emulated, "aarch64-linux")


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_x86_64_windows_under_wine_equals_x86_64_linux_bit_for_bit(fmu, tmp_path, runners3):
    md, so = _binary(fmu, "x86_64-linux", "so", tmp_path)
    _, dll = _binary(fmu, "x86_64-windows", "dll", tmp_path)
    native = _run(runners3["linux"], runners3["env"], str(so), md, f"{tmp_path / 'resources'}/")
    windows = _run(runners3["windows"], runners3["env"], "Z:" + str(dll).replace("/", "\\"), md,
                   "Z:" + str(tmp_path / "resources").replace("/", "\\") + "\\")
    _compare(native, windows, "x86_64-windows")


FMI2_FUNCTIONS, FMI3_FUNCTIONS = 34, 75  # fmi2Functions.h (co-simulation), fmi3Functions.h v3.0.2


@pytest.mark.parametrize("folder,objdump", [("x86_64-linux", "objdump"), ("aarch64-linux", "aarch64-linux-gnu-objdump")])
@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_linux_binaries_need_glibc_2_17_and_export_both_versions(fmu, tmp_path, folder, objdump):
    """Read with binutils, independently of fmu-pack's `object`-based checks."""
    _, so = _binary(fmu, folder, "so", tmp_path)
    tool = shutil.which(objdump)
    if tool is None:
        pytest.skip(f"{objdump} is missing (Debian: binutils / gcc-aarch64-linux-gnu; tools/test installs them)")
    symbols = subprocess.run([tool, "-T", str(so)], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9]+(?:\.[0-9]+)+)", symbols)}
    assert versions and max(versions) <= (2, 17), sorted(versions)[-3:]
    fmi2 = set(re.findall(r"\bDF \.text\s+\S+\s+\S+\s+(fmi2\w+)$", symbols, re.M))
    fmi3 = set(re.findall(r"\bDF \.text\s+\S+\s+\S+\s+(fmi3\w+)$", symbols, re.M))
    assert (len(fmi2), len(fmi3)) == (FMI2_FUNCTIONS, FMI3_FUNCTIONS), (sorted(fmi2), sorted(fmi3))
