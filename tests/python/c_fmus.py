"""Builds the C test FMUs of tests/c-fmus with the system C compiler into a folder the
caller owns, so no binary is ever committed: the shared layer slave.c and one
<Model>/model.c into binaries/<platform>/<Model>.<ext>, zipped with the model's
modelDescription.xml into <Model>.fmu.

The platform folder and library suffix are computed (FMI 2.0 §2.3 names linux64,
darwin64, win64 and their 32-bit forms), so the helper extends to other hosts; only the
compiler flags assume a GCC-compatible `cc`."""
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import zipfile

SOURCES = pathlib.Path(__file__).resolve().parents[1] / "c-fmus"
MODELS = ("VanDerPol", "BouncingBall", "Feedthrough", "LinearGain", "Mass", "Sampler", "StepGain")
# FMI 3.0 test FMUs (tests/c-fmus/fmi3, on the shared layer slave3.c).
SOURCES3 = SOURCES / "fmi3"
MODELS3 = ("Oscillator", "BouncingBall", "Feedthrough")


def fmi2_platform() -> tuple[str, str]:
    """(binaries folder, shared-library suffix) of this host, as FMI 2.0 names them."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    system = platform.system()
    if system == "Linux":
        return f"linux{bits}", ".so"
    if system == "Darwin":
        return f"darwin{bits}", ".dylib"
    if system == "Windows":
        return f"win{bits}", ".dll"
    raise RuntimeError(f"no FMI 2.0 platform folder for {system}")


def fmi3_platform() -> tuple[str, str]:
    """(binaries folder, shared-library suffix) of this host as FMI 3.0 names them
    (§2.5.1.1: `<arch>-<sys>`)."""
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}.get(machine, machine)
    system = platform.system()
    if system == "Linux":
        return f"{arch}-linux", ".so"
    if system == "Darwin":
        return f"{arch}-darwin", ".dylib"
    if system == "Windows":
        return f"{arch}-windows", ".dll"
    raise RuntimeError(f"no FMI 3.0 platform folder for {system}")


def compiler() -> str:
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise RuntimeError(f"no C compiler {cc!r} on PATH: the C test FMUs need one (Debian: apt-get install gcc)")
    return cc


# Models that implement the FMI functions themselves instead of on the shared layer:
# Faulty must be able to misbehave in any function, fmi2Instantiate included.
STANDALONE = {"Faulty": "faulty.c"}


def build(model: str, out_dir: pathlib.Path, model_description: str | None = None, defines=(), name=None) -> pathlib.Path:
    """Compiles `model` and packs out_dir/<name or model>.fmu. `model_description`
    replaces the model's own modelDescription.xml (for deliberately broken variants);
    `defines` are preprocessor symbols (-D)."""
    folder, suffix = fmi2_platform()
    work = out_dir / f"{name or model}.build"
    work.mkdir(parents=True, exist_ok=True)
    library = work / f"{model}{suffix}"
    sources = [SOURCES / model / STANDALONE[model]] if model in STANDALONE else [SOURCES / "slave.c", SOURCES / model / "model.c"]
    # -ffp-contract=off: no fused multiply-add, so the FMU computes the same bits on every
    # host; -fvisibility=hidden: only the FMI functions (FMI2_EXPORT) are exported.
    command = [compiler(), "-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-ffp-contract=off",
               "-Wall", "-Wextra", "-Werror", "-I", str(SOURCES), *(f"-D{d}" for d in defines),
               *map(str, sources), "-o", str(library), "-lm"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    description = model_description if model_description is not None else (SOURCES / model / "modelDescription.xml").read_text()
    fmu = out_dir / f"{name or model}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", description)
        z.write(library, f"binaries/{folder}/{model}{suffix}")
        for source in ("fmi2_abi.h", "slave.h", "slave.c") if model not in STANDALONE else ("fmi2_abi.h",):
            z.write(SOURCES / source, f"sources/{source}")
        for source in sources[-1:]:
            z.write(source, f"sources/{source.name}")
    return fmu


def exported_symbols(library: pathlib.Path) -> set[str]:
    """The dynamic symbols a built library defines (nm -D), for the export check."""
    done = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True)
    return {line.split()[-1] for line in done.stdout.splitlines() if line.strip()}


def build3(model: str, out_dir: pathlib.Path, model_description: str | None = None, name=None) -> pathlib.Path:
    """Compiles the FMI 3.0 test FMU `model` (slave3.c + fmi3/<model>/model.c) and packs
    out_dir/<name or model>.fmu with binaries/<arch>-<sys>/<model>.<ext>."""
    folder, suffix = fmi3_platform()
    work = out_dir / f"{name or model}.build3"
    work.mkdir(parents=True, exist_ok=True)
    library = work / f"{model}{suffix}"
    sources = [SOURCES3 / "slave3.c", SOURCES3 / model / "model.c"]
    command = [compiler(), "-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-ffp-contract=off",
               "-Wall", "-Wextra", "-Werror", "-I", str(SOURCES3), *map(str, sources), "-o", str(library), "-lm"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    description = model_description if model_description is not None else (SOURCES3 / model / "modelDescription.xml").read_text()
    fmu = out_dir / f"{name or model}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", description)
        z.write(library, f"binaries/{folder}/{model}{suffix}")
        for source in ("fmi3_abi.h", "slave3.h", "slave3.c"):
            z.write(SOURCES3 / source, f"sources/{source}")
        z.write(sources[-1], "sources/model.c")
    return fmu
