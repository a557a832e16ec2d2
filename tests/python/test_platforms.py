"""The foreign binaries of every shipped FMU, tested on this Linux machine.

win64: `tests/platforms/fmu_run.c`, a minimal FMI host, is built with gcc and with
x86_64-w64-mingw32-gcc; each FMU's linux64 .so runs natively and its win64 .dll under
wine, through the same calls, and the outputs after each of 100 steps must be the same
bits. linux64 and win64 are also read with binutils (objdump), independently of the
`object`-based checks that fmu-pack and tools/fmu-pack/tests/platforms.rs apply: the
glibc versions the .so needs, and the DLLs the .dll imports and the functions it exports.
darwin64 has no runner here; its static checks are in Rust.

A platform that fmu-pack could not build is named with its reason in dist/PLATFORMS.txt:
its tests are skipped with that reason, never passed.
"""
import glob
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from conftest import DIST, ROOT

SOURCE = ROOT / "tests" / "platforms"
FMUS = sorted(glob.glob(str(DIST / "*.fmu")))
FMI2_CS_FUNCTIONS = 34
MAX_GLIBC = (2, 17)
WINDOWS_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "advapi32.dll",
                "bcrypt.dll", "bcryptprimitives.dll", "api-ms-win-core-synch-l1-2-0.dll"}


def _skipped():
    manifest = DIST / "PLATFORMS.txt"
    if not manifest.is_file():
        pytest.fail(f"{manifest} is missing: run `cargo run --release -p fmu-pack` (tools/test does)")
    return dict(line.split(" skipped: ", 1) for line in manifest.read_text().splitlines() if " skipped: " in line)


def _binary(fmu, folder, extension, into):
    """The platform's binary of `fmu`, extracted into `into`; skips the test if fmu-pack
    said it skipped the platform, fails if the binary is missing without that."""
    skipped = _skipped()
    if folder in skipped:
        pytest.skip(f"{folder} was not built: {skipped[folder]}")
    md = read_model_description(fmu)
    name = f"binaries/{folder}/{md.coSimulation.modelIdentifier}.{extension}"
    with zipfile.ZipFile(fmu) as z:
        assert name in z.namelist(), f"{fmu} has no {name}, and dist/PLATFORMS.txt does not say {folder} was skipped"
        z.extractall(into)
    return md, pathlib.Path(into) / name


def test_every_fmu_is_tested():
    assert FMUS, "no FMU in dist/: run `cargo run --release -p fmu-pack` (tools/test does)"


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: pathlib.Path(p).stem)
def test_linux64_needs_glibc_2_17_at_most(fmu, tmp_path):
    _, so = _binary(fmu, "linux64", "so", tmp_path)
    symbols = subprocess.run(["objdump", "-T", str(so)], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9]+(?:\.[0-9]+)+)", symbols)}
    assert versions, "no GLIBC_ versioned symbol: objdump's output is not what this test reads"
    assert max(versions) <= MAX_GLIBC, f"needs GLIBC_{'.'.join(map(str, max(versions)))}: " + ", ".join(
        line.split()[-1] for line in symbols.splitlines() if re.search(r"GLIBC_(2\.(1[89]|[2-9][0-9])|[3-9])", line))
    exported = re.findall(r"\bDF \.text\s+\S+\s+\S+\s+(fmi2\w+)$", symbols, re.M)
    assert len(set(exported)) == FMI2_CS_FUNCTIONS, sorted(exported)


def _mingw_tool(tool):
    path = shutil.which(f"x86_64-w64-mingw32-{tool}")
    if path is None:
        pytest.skip(f"x86_64-w64-mingw32-{tool} is missing (Debian: apt-get install mingw-w64; tools/test does)")
    return path


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: pathlib.Path(p).stem)
def test_win64_imports_only_windows_dlls(fmu, tmp_path):
    _, dll = _binary(fmu, "win64", "dll", tmp_path)
    dump = subprocess.run([_mingw_tool("objdump"), "-p", str(dll)], check=True, capture_output=True, text=True).stdout
    assert "file format pei-x86-64" in dump, "not a PE32+ x86-64 file"
    imports = {d.lower() for d in re.findall(r"DLL Name: (\S+)", dump)}
    assert imports and imports <= WINDOWS_DLLS, f"imports DLLs Windows does not have: {sorted(imports - WINDOWS_DLLS)}"
    exported = set(re.findall(r"^\s*\[\s*\d+\]\s+(?:\+base\[\s*\d+\]\s+\w+\s+)?(fmi2\w+)$", dump, re.M))
    assert len(exported) == FMI2_CS_FUNCTIONS, sorted(exported)


def _wine():
    for candidate in ("wine", "wine64", "/usr/lib/wine/wine64"):
        path = shutil.which(candidate)
        if path:
            return path
    pytest.skip("wine is missing (Debian: apt-get install wine wine64; tools/test does)")


@pytest.fixture(scope="module")
def runners(tmp_path_factory):
    """fmu_run for Linux and for Windows, the Windows one beside the bcryptprimitives.dll
    stand-in when this wine lacks that DLL, and a wine prefix of the test's own."""
    wine = _wine()
    gcc = _mingw_tool("gcc")
    out = tmp_path_factory.mktemp("fmu_run")
    subprocess.run(["gcc", "-O2", "-o", str(out / "fmu_run"), str(SOURCE / "fmu_run.c"), "-ldl"], check=True)
    subprocess.run([gcc, "-O2", "-o", str(out / "fmu_run.exe"), str(SOURCE / "fmu_run.c")], check=True)
    wine_dlls = [d for d in ("/usr/lib/x86_64-linux-gnu/wine", "/usr/lib/wine", "/usr/lib64/wine", "/usr/local/lib/wine")
                 if os.path.isfile(f"{d}/x86_64-windows/bcryptprimitives.dll")]
    if not wine_dlls:
        subprocess.run([gcc, "-O2", "-shared", "-o", str(out / "bcryptprimitives.dll"),
                        str(SOURCE / "bcryptprimitives_stub.c"), "-ladvapi32"], check=True)
    env = dict(os.environ, WINEPREFIX=str(out / "prefix"), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    return {"linux": [str(out / "fmu_run")], "windows": [wine, str(out / "fmu_run.exe")], "env": env}


def _settings(md):
    """Inputs and parameters that take each model off its defaults: every Real input its
    start + 0.1 * (k + 1), every choice parameter (an Integer from 1 to its max) its last
    item, so the controller reads route keypoints from resources/."""
    args = []
    k = 0
    for v in md.modelVariables:
        if v.causality == "input" and v.type == "Real":
            k += 1
            args.append(f"r{v.valueReference}={float(v.start or 0.0) + 0.1 * k!r}")
        elif v.causality == "parameter" and v.type == "Integer" and v.min == "1" and v.max is not None:
            args.append(f"i{v.valueReference}={v.max}")  # a choice: route keypoints, rk4, ...
    return args


def _run(command, env, library, md, resources):
    outputs = ",".join(str(v.valueReference) for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    h = md.defaultExperiment.stepSize if md.defaultExperiment and md.defaultExperiment.stepSize else 0.01
    r = subprocess.run(command + [library, md.guid, resources, "100", repr(float(h)), outputs] + _settings(md),
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{' '.join(command)} failed ({r.returncode}): {r.stderr[-2000:]}"
    return [line.rstrip("\r") for line in r.stdout.splitlines()]


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: pathlib.Path(p).stem)
def test_win64_under_wine_equals_linux64_bit_for_bit(fmu, tmp_path, runners):
    md, dll = _binary(fmu, "win64", "dll", tmp_path)
    _, so = _binary(fmu, "linux64", "so", tmp_path)
    resources = tmp_path / "resources"
    linux = _run(runners["linux"], runners["env"], str(so), md, resources.as_uri())
    windows = _run(runners["windows"], runners["env"], "Z:" + str(dll).replace("/", "\\"), md,
                   "file:///Z:" + resources.as_posix())
    assert len(linux) == 101 and linux[-1] == "done", linux[-3:]
    rows = [line.split()[1:] for line in linux[:-1]]
    assert any(row != rows[0] for row in rows), "the outputs never change: the comparison would prove nothing"
    for k, (a, b) in enumerate(zip(linux, windows)):
        assert a == b, f"step {k + 1}: linux64 {a} != win64 {b}"
    assert len(windows) == len(linux), windows[-3:]
