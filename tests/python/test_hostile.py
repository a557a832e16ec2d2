"""The master against a misbehaving FMU and odd files (issue 13): tests/c-fmus/Faulty
crashes, hangs or answers fmi2Fatal where TEST_FMU_FAULT says, and writes every call it
receives to TEST_FMU_TRACE, so a test sees what reached it. Each run gets its own TMPDIR,
so "no temporary folder left behind" is checked too."""
import os
import pathlib
import signal
import subprocess
import time

import pytest

from c_fmus import SOURCES, build
from conftest import cosim_binary, fmu_path


def faulty(out_dir, description="Faulty test FMU", defines=(), name=None):
    md = (SOURCES / "Faulty" / "modelDescription.xml").read_text().replace("@DESCRIPTION@", description)
    return build("Faulty", out_dir, md, defines, name)


class Run:
    """One master process with its own TMPDIR and call trace."""

    def __init__(self, tmp_path):
        self.dir = tmp_path
        self.tmp = tmp_path / "tmp"
        self.tmp.mkdir(exist_ok=True)
        self.trace = tmp_path / "trace"

    def env(self, fault=None):
        env = dict(os.environ, TMPDIR=str(self.tmp), TEST_FMU_TRACE=str(self.trace))
        env.pop("TEST_FMU_FAULT", None)
        if fault:
            env["TEST_FMU_FAULT"] = fault
        return env

    def __call__(self, *args, fault=None, timeout=60):
        return subprocess.run([str(cosim_binary()), *map(str, args)], capture_output=True, text=True,
                              env=self.env(fault), timeout=timeout)

    def calls(self):
        return self.trace.read_text().splitlines() if self.trace.exists() else []

    def leftovers(self):
        return sorted(p.name for p in self.tmp.iterdir())


@pytest.fixture
def run(tmp_path):
    return Run(tmp_path)


@pytest.fixture(scope="session")
def faulty_fmu(tmp_path_factory):
    return faulty(tmp_path_factory.mktemp("faulty"))


def two_instances_ssd(folder, fmu):
    """A system of two components of one FMU (a and b), from the .fmu beside it."""
    target = folder / "Faulty.fmu"
    if not target.exists():
        target.write_bytes(fmu.read_bytes())
    comps = "".join(f'<ssd:Component name="{n}" type="application/x-fmu-sharedlibrary" source="Faulty.fmu"/>' for n in "ab")
    ssd = folder / "two.ssd"
    ssd.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>'
        '<ssd:SystemStructureDescription version="1.0" name="two" '
        'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">'
        f'<ssd:System name="two"><ssd:Elements>{comps}</ssd:Elements></ssd:System>'
        '<ssd:DefaultExperiment startTime="0" stopTime="1"/></ssd:SystemStructureDescription>')
    return ssd


def assert_nothing_after(calls, last):
    assert calls and calls[-1].endswith(last), calls[-5:]
    assert not any(c.endswith("fmi2FreeInstance") for c in calls), calls[-5:]


def test_a_fatal_from_terminate_ends_the_run_and_reaches_no_other_instance(run, faulty_fmu, tmp_path):
    ssd = two_instances_ssd(tmp_path, faulty_fmu)
    out = tmp_path / "out.csv"
    done = run("simulate", ssd, "--output", out, "--stop-time", "0.1", "--step", "0.01", fault="fmi2Terminate:fatal")
    assert done.returncode == 4, done.stderr
    assert "fmi2Terminate returned fmi2Fatal" in done.stderr
    calls = run.calls()
    assert sum(c.endswith("fmi2Terminate") for c in calls) == 1, "the other instance's fmi2Terminate must not be called"
    assert_nothing_after(calls, "fmi2Terminate")
    assert not out.exists()
    assert run.leftovers() == [], "the fatal FMU's unpacked folder is removed at exit"


def test_a_fatal_from_get_boolean_status_after_a_discard_is_a_fatal(run, faulty_fmu, tmp_path):
    done = run("simulate", faulty_fmu, "--output", tmp_path / "out.csv",
               fault="fmi2DoStep:discard:0.5,fmi2GetBooleanStatus:fatal")
    assert done.returncode == 4, done.stderr
    assert "fmi2GetBooleanStatus returned fmi2Fatal" in done.stderr, done.stderr
    assert_nothing_after(run.calls(), "fmi2GetBooleanStatus")
    assert run.leftovers() == []


def test_a_fatal_step_frees_nothing_and_leaves_no_folder(run, faulty_fmu, tmp_path):
    done = run("simulate", faulty_fmu, "--output", tmp_path / "out.csv", fault="fmi2DoStep:fatal:0.3")
    assert done.returncode == 4, done.stderr
    assert_nothing_after(run.calls(), "fmi2DoStep")
    assert run.leftovers() == []


def test_special_output_files_are_never_replaced(run, faulty_fmu, tmp_path):
    previous = tmp_path / "kept.csv"
    previous.write_text("previous result\n")
    # A character device is written into, not replaced by a regular file.
    null = os.stat("/dev/null")
    assert run("simulate", faulty_fmu, "--output", "/dev/null").returncode == 0
    assert os.stat("/dev/null").st_rdev == null.st_rdev and pathlib.Path("/dev/null").is_char_device()
    full = run("simulate", faulty_fmu, "--output", "/dev/full")
    assert full.returncode == 5 and "No space left on device" in full.stderr, full.stderr
    # A symbolic link is written through; the link stays a link.
    target, link = tmp_path / "target.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    link.symlink_to(target.name)
    assert run("simulate", faulty_fmu, "--output", link).returncode == 0
    assert link.is_symlink() and target.read_text().startswith("time,")
    # A FIFO, a directory and the input itself are refused before anything is instantiated.
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for bad, reason in [(fifo, "is a FIFO"), (tmp_path, "is a directory"), (faulty_fmu, "is an input of this run")]:
        run.trace.unlink(missing_ok=True)
        done = run("simulate", faulty_fmu, "--output", bad, timeout=20)
        assert done.returncode == 5 and reason in done.stderr, done.stderr
        assert done.stderr.count(reason) == 1, f"said once: {done.stderr}"
        assert run.calls() == [], "checked before the run"
    assert fifo.exists() and not fifo.is_file()
    assert faulty_fmu.stat().st_size > 0 and previous.read_text() == "previous result\n"
    assert not list(tmp_path.glob(".*.partial"))


def test_runs_are_bounded_by_steps_time_and_signals(run, faulty_fmu, tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("previous result\n")
    huge = run("simulate", faulty_fmu, "--output", out, "--stop-time", "1e300", timeout=20)
    assert huge.returncode == 3 and "--max-steps" in huge.stderr, huge.stderr
    started = time.monotonic()
    timed = run("simulate", faulty_fmu, "--output", out, "--stop-time", "1e6", "--max-steps", "1000000000",
                "--timeout", "0.5", timeout=30)
    assert timed.returncode == 6 and "--timeout" in timed.stderr, timed.stderr
    assert time.monotonic() - started < 10
    process = subprocess.Popen([str(cosim_binary()), "simulate", str(faulty_fmu), "--output", str(out), "--stop-time", "1e6",
                                "--max-steps", "1000000000"], env=run.env(), stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    stderr = process.communicate(timeout=30)[1]
    assert process.returncode == 6 and "interrupted" in stderr, stderr
    assert out.read_text() == "previous result\n"
    assert not list(tmp_path.glob(".*.partial")) and run.leftovers() == []


def test_a_closed_pipe_ends_info_quietly(faulty_fmu):
    process = subprocess.Popen([str(cosim_binary()), "info", str(faulty_fmu)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    stderr = process.communicate(timeout=30)[1].decode()
    assert process.returncode == 0 and "panicked" not in stderr, stderr


def test_control_characters_never_reach_the_terminal(run, tmp_path):
    hostile = faulty(tmp_path, description="\x1b]0;retitled\x07\x1b[2Jcleared", name="Hostile")
    done = run("info", hostile)
    assert done.returncode == 0, done.stderr
    assert "\x1b" not in done.stdout and "\x07" not in done.stdout
    assert "\\u{1b}]0;retitled" in done.stdout


def zip_with(path, entries):
    """A zip archive of (name, bytes, or None for a folder entry), in this order, names
    as given (zipfile warns about a duplicate and writes it anyway)."""
    import warnings
    import zipfile
    with zipfile.ZipFile(path, "w") as z, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, data in entries:
            info = zipfile.ZipInfo()
            info.filename = name
            if data is None:
                info.external_attr = 0o40755 << 16 | 0x10
            z.writestr(info, data or b"")
    return path


@pytest.mark.parametrize("entries, reason", [
    ([("modelDescription.xml", b"<a/>"), ("modelDescription.xml/x", b"y")], "is a file where entry"),
    ([("binaries", b"x"), ("binaries/linux64/", None)], "is a file where entry"),
    ([(".", b"x")], "names no file"),
    ([("", b"x")], "names no file"),
    ([("modelDescription.xml", b"<a/>"), ("modelDescription.xml", b"<b/>")], "two entries name the same file"),
    # Names a file system refuses (ENAMETOOLONG) are the archive's fault: 3, not 5.
    ([("d/" * 2500, None)], "an entry name is 5000 bytes long"),
    ([("resources/" + "n" * 300, b"x")], "a name of 300 bytes"),
])
def test_archives_that_cannot_unpack_name_the_archive_and_the_entry(run, tmp_path, entries, reason):
    archive = zip_with(tmp_path / "bad.fmu", entries)
    done = run("simulate", archive, "--output", tmp_path / "out.csv")
    assert done.returncode == 3, done.stderr
    assert "bad.fmu" in done.stderr and reason in done.stderr, done.stderr
    assert run.leftovers() == []


def test_inputs_that_are_no_regular_files_are_refused_at_once(run, faulty_fmu, tmp_path):
    fifo = tmp_path / "system.ssp"
    os.mkfifo(fifo)
    for what in [fifo, tmp_path / "fifo.fmu"]:
        if not what.exists():
            os.mkfifo(what)
        done = run("simulate", what, "--output", tmp_path / "out.csv", timeout=20)
        assert done.returncode == 3 and "is a FIFO, not a regular file" in done.stderr, done.stderr
    # A parameter file that never ends (/dev/zero) is refused, not read until memory runs out.
    ssd = tmp_path / "zero.ssd"
    (tmp_path / "Faulty.fmu").write_bytes(faulty_fmu.read_bytes())
    ssd.write_text(
        '<?xml version="1.0" encoding="UTF-8"?><ssd:SystemStructureDescription version="1.0" name="z" '
        'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"><ssd:System name="z">'
        '<ssd:ParameterBindings><ssd:ParameterBinding source="/dev/zero"/></ssd:ParameterBindings>'
        '<ssd:Elements><ssd:Component name="f" source="Faulty.fmu"/></ssd:Elements></ssd:System></ssd:SystemStructureDescription>')
    done = run("simulate", ssd, "--output", tmp_path / "out.csv", timeout=20)
    assert done.returncode == 3, done.stderr
    assert "/dev/zero" in done.stderr, done.stderr


@pytest.mark.skipif(os.geteuid() != 0 or not pathlib.Path("/usr/bin/setpriv").exists(), reason="needs root and setpriv to read as another user")
def test_an_unreadable_input_is_a_file_error(tmp_path, faulty_fmu):
    """Mode 000 stops every user but root, so the master runs as nobody here (in a folder
    nobody can reach: pytest's own are private to root)."""
    import tempfile
    folder = pathlib.Path(tempfile.mkdtemp(prefix="tunnel-cosim-test-"))
    os.chmod(folder, 0o755)
    locked = folder / "locked.fmu"
    locked.write_bytes(faulty_fmu.read_bytes())
    os.chmod(locked, 0)
    binary = cosim_binary()
    done = subprocess.run(["/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", str(binary), "info", str(locked)],
                          capture_output=True, text=True, timeout=30)
    if "Permission denied" in done.stderr and "tunnel-cosim" in done.stderr and done.returncode == 126:
        pytest.skip(f"nobody cannot run {binary}")
    locked.unlink()
    folder.rmdir()
    assert done.returncode == 5 and "Permission denied" in done.stderr, done.stderr


def test_a_binary_with_an_unresolved_symbol_is_refused_when_loaded(run, tmp_path):
    """Bound lazily it loads and passes validate, and dies with "symbol lookup error" the
    moment code that needs the symbol runs."""
    unresolved = faulty(tmp_path, defines=("UNRESOLVED",), name="Unresolved")
    checked = run("validate", unresolved)
    assert checked.returncode == 1 and "tunnel_cosim_test_symbol_nobody_defines" in checked.stdout, checked.stdout + checked.stderr
    out = tmp_path / "out.csv"
    done = run("simulate", unresolved, "--output", out)
    assert done.returncode == 3 and "undefined symbol" in done.stderr, done.stderr
    assert not out.exists() and not list(tmp_path.glob(".*.partial")) and run.leftovers() == []


def test_validate_isolate_survives_a_binary_that_crashes_when_loaded(run, tmp_path):
    """A constructor that segfaults at dlopen takes an in-process validate down; with
    --isolate the crash is a problem reported (exit 1) naming the signal (issue 24)."""
    crashing = faulty(tmp_path, defines=("CRASH_ON_LOAD",), name="CrashOnLoad")
    inside = run("validate", crashing)
    assert inside.returncode < 0 or inside.returncode > 128, (inside.returncode, inside.stderr)
    crashed = run.leftovers()  # a crashed process cannot remove its unpacked folder
    assert len(crashed) == 1 and "CrashOnLoad" in crashed[0], crashed
    isolated = run("validate", crashing, "--isolate")
    assert isolated.returncode == 1, (isolated.returncode, isolated.stdout, isolated.stderr)
    assert "SIGSEGV" in isolated.stdout and "CrashOnLoad" in isolated.stdout, isolated.stdout
    fine = run("validate", faulty(tmp_path, name="Fine"), "--isolate")
    assert fine.returncode == 0 and "no problems found" in fine.stdout, fine.stdout + fine.stderr
    assert run.leftovers() == crashed, "the isolated validations left nothing"


def test_the_whole_run_is_capped_on_unpacked_bytes(run, faulty_fmu, tmp_path):
    """Four small archives that each unpack to 40 MiB: each is within any per-archive
    cap, together they are over a run's cap of 100 MiB, refused before one is unpacked."""
    import zipfile
    padding = bytes(40 << 20)
    names = []
    for k in range(4):
        name = f"Faulty{k}.fmu"
        with zipfile.ZipFile(faulty_fmu) as src, zipfile.ZipFile(tmp_path / name, "w", zipfile.ZIP_DEFLATED) as dst:
            for item in src.infolist():
                dst.writestr(item, src.read(item))
            dst.writestr("resources/padding.bin", padding)
        names.append(name)
    comps = "".join(f'<ssd:Component name="f{k}" source="{n}"/>' for k, n in enumerate(names))
    ssd = tmp_path / "four.ssd"
    ssd.write_text('<?xml version="1.0" encoding="UTF-8"?><ssd:SystemStructureDescription version="1.0" name="four" '
                   'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"><ssd:System name="four">'
                   f'<ssd:Elements>{comps}</ssd:Elements></ssd:System></ssd:SystemStructureDescription>')
    done = run("simulate", ssd, "--output", tmp_path / "out.csv", "--max-unpacked-mib", "100")
    assert done.returncode == 3 and "would unpack 160 MiB" in done.stderr, done.stderr
    assert run.calls() == [] and run.leftovers() == []
    one = run("simulate", tmp_path / names[0], "--output", tmp_path / "out.csv", "--max-unpacked-mib", "100")
    assert one.returncode == 0, one.stderr


@pytest.mark.parametrize("once_per_process", [True, False])
def test_an_fmu_unpacked_once_per_component_counts_once_per_component(run, faulty_fmu, tmp_path, once_per_process):
    """One 40 MiB archive in four components: shared, it unpacks once (40 MiB, within a
    100 MiB cap); canBeInstantiatedOnlyOncePerProcess, once per component (160 MiB),
    refused before anything is unpacked."""
    import zipfile
    fmu = tmp_path / "Once.fmu"
    with zipfile.ZipFile(faulty_fmu) as src, zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml" and once_per_process:
                data = data.replace(b'canBeInstantiatedOnlyOncePerProcess="false"',
                                    b'canBeInstantiatedOnlyOncePerProcess="true"')
                assert b'OncePerProcess="true"' in data
            dst.writestr(item, data)
        dst.writestr("resources/padding.bin", bytes(40 << 20))
    comps = "".join(f'<ssd:Component name="f{k}" source="Once.fmu"/>' for k in range(4))
    ssd = tmp_path / "four.ssd"
    ssd.write_text('<?xml version="1.0" encoding="UTF-8"?><ssd:SystemStructureDescription version="1.0" name="four" '
                   'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"><ssd:System name="four">'
                   f'<ssd:Elements>{comps}</ssd:Elements></ssd:System></ssd:SystemStructureDescription>')
    done = run("simulate", ssd, "--output", tmp_path / "out.csv", "--max-unpacked-mib", "100", "--stop-time", "1")
    if once_per_process:
        assert done.returncode == 3 and "would unpack 160 MiB" in done.stderr, done.stderr
        assert run.calls() == []
    else:
        assert done.returncode == 0, done.stderr
    assert run.leftovers() == []


ISOLATED_FAULTS = [
    ("fmi2Instantiate:segv", "fmi2Instantiate", "SIGSEGV"),
    ("fmi2DoStep:segv:0.3", "fmi2DoStep", "SIGSEGV"),
    ("fmi2DoStep:abort:0.3", "fmi2DoStep", "SIGABRT"),
    ("fmi2DoStep:exit:0.3", "fmi2DoStep", "exited with status 0"),
    ("fmi2DoStep:overflow:0.3", "fmi2DoStep", "SIG"),
    ("fmi2DoStep:hang:0.3", "fmi2DoStep", "call timeout"),
    ("fmi2DoStep:heap:0.3", "fmi2DoStep", "SIG"),
    ("fmi2FreeInstance:segv", "fmi2FreeInstance", "SIGSEGV"),
]


@pytest.mark.parametrize("isolate", ["--isolate", "--isolate=together"])
@pytest.mark.parametrize("fault, call, how", ISOLATED_FAULTS, ids=[f[0] for f in ISOLATED_FAULTS])
def test_isolated_faults_end_the_run_cleanly(run, faulty_fmu, tmp_path, fault, call, how, isolate):
    """With --isolate a crash, an exit or a hang of the FMU's own code is exit 4 with the
    FMU, the call and the signal named, the previous result intact, no folder left; in a
    host process of its own or in the one the system's FMUs share."""
    out = tmp_path / "out.csv"
    out.write_text("previous result\n")
    done = run("simulate", faulty_fmu, isolate, "--call-timeout", "2", "--output", out, fault=fault, timeout=60)
    assert done.returncode == 4, done.stderr
    assert call in done.stderr and how in done.stderr and "Faulty" in done.stderr, done.stderr
    if call == "fmi2FreeInstance":
        # Every step succeeded: the complete results are kept, and the error says so.
        assert f"the complete results are in {out}" in done.stderr, done.stderr
        rows = [line for line in out.read_text().splitlines() if not line.startswith("#")]
        assert rows[0].startswith("time,") and float(rows[-1].split(",")[0]) == 1.0, rows[-3:]
    else:
        assert out.read_text() == "previous result\n"
    assert not list(tmp_path.glob(".*.partial")) and run.leftovers() == []


@pytest.mark.parametrize("isolate", ["--isolate", "--isolate=together"])
def test_isolated_runs_equal_in_process_runs(run, tmp_path, isolate):
    system = pathlib.Path(fmu_path("TrackedRobot")).parents[1] / "scenarios" / "straight.ssp"
    inside, outside = tmp_path / "in.csv", tmp_path / "out.csv"
    assert run("simulate", system, "--stop-time", "10", "--output", inside).returncode == 0
    isolated = run("simulate", system, "--stop-time", "10", isolate, "--output", outside)
    assert isolated.returncode == 0, isolated.stderr
    assert inside.read_bytes() == outside.read_bytes()
    assert run.leftovers() == []


def test_a_missing_binary_is_named_inside_the_fmu_not_in_a_gone_folder(run, faulty_fmu, tmp_path):
    import zipfile
    stripped = tmp_path / "NoBinary.fmu"
    with zipfile.ZipFile(faulty_fmu) as src, zipfile.ZipFile(stripped, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item))
    done = run("simulate", stripped, "--output", tmp_path / "out.csv")
    assert done.returncode == 3, done.stderr
    assert "binaries/linux64/Faulty.so inside" in done.stderr and "NoBinary.fmu" in done.stderr, done.stderr
    assert str(run.tmp) not in done.stderr, "the unpacked folder is gone: it must not be named"


@pytest.mark.parametrize("order", ["good first", "faulty first"])
def test_together_names_the_fmu_that_crashed_not_the_others_in_its_host(run, faulty_fmu, tmp_path, order):
    """--isolate=together: the system's FMUs share one host process, so one FMU's crash
    ends them all; the run still exits 4 naming the FMU whose call crashed (and the call
    and signal), whichever order they step in, and the other FMU is not blamed."""
    folder = tmp_path / "system"
    folder.mkdir()
    (folder / "Faulty.fmu").write_bytes(faulty_fmu.read_bytes())
    build("VanDerPol", folder)
    components = [("good", "VanDerPol.fmu"), ("bad", "Faulty.fmu")]
    if order == "faulty first":
        components.reverse()
    comps = "".join(f'<ssd:Component name="{n}" source="{s}"/>' for n, s in components)
    ssd = folder / "mixed.ssd"
    ssd.write_text('<?xml version="1.0" encoding="UTF-8"?><ssd:SystemStructureDescription version="1.0" name="mixed" '
                   'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"><ssd:System name="mixed">'
                   f'<ssd:Elements>{comps}</ssd:Elements></ssd:System>'
                   '<ssd:DefaultExperiment startTime="0" stopTime="1"/></ssd:SystemStructureDescription>')
    out = tmp_path / "out.csv"
    done = run("simulate", ssd, "--isolate=together", "--output", out, fault="fmi2DoStep:segv:0.3")
    assert done.returncode == 4, done.stderr
    crash = [line for line in done.stderr.splitlines() if "SIGSEGV" in line]
    assert crash and all("bad" in line and "fmi2DoStep" in line for line in crash), done.stderr
    assert not any(line.lstrip().startswith("good") and "ended during fmi2DoStep" in line
                   for line in done.stderr.splitlines()), done.stderr
    assert not out.exists() and run.leftovers() == []


def test_a_set_the_fmu_refuses_fails_the_run_alike_in_process_and_isolated(run, tmp_path):
    """Isolated sets get no reply of their own: a set the FMU refuses (Faulty refuses
    every value reference but u's) is said in the instance's next reply and fails that
    call, so the run ends as it does in-process, the set named."""
    md = (SOURCES / "Faulty" / "modelDescription.xml").read_text().replace("@DESCRIPTION@", "refuses k")
    md = md.replace('<ScalarVariable name="y2"', '<ScalarVariable name="k" valueReference="7" causality="parameter" '
                    'variability="fixed"><Real start="1"/></ScalarVariable><ScalarVariable name="y2"')
    md = md.replace('index="3"', 'index="4"')
    fmu = build("Faulty", tmp_path / "fmus", md)
    codes = {}
    for mode in ([], ["--isolate"], ["--isolate=together"]):
        done = run("simulate", fmu, *mode, "--param", "k=2", "--output", tmp_path / "out.csv")
        assert "fmi2SetReal" in done.stderr and "fmi2Error" in done.stderr, (mode, done.stderr)
        codes[" ".join(mode)] = done.returncode
    assert set(codes.values()) == {codes[""]} and codes[""] != 0, codes
    assert not (tmp_path / "out.csv").exists() and run.leftovers() == []
