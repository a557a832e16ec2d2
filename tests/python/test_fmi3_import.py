"""FMI 3.0 import (issue 20): our master against fmpy 0.3.32 on the FMI 3.0 C test FMUs of
tests/c-fmus/fmi3 (built here with `cc`, c_fmus.build3): Oscillator (continuous states,
RK4 on a 1 ms grid), BouncingBall (state events through event mode and early return,
ends itself with terminateSimulation) and Feedthrough (every FMI 3.0 scalar type), each
compared bit for bit; a system mixing FMI 2.0 and 3.0 components with the conversions SSP
allows and the refusals it does not; `info` and `validate`; and the FMI 3.0 counterparts
of the misuse tests (an FMU answering fmi3Error, fmi3Discard or fmi3Fatal mid-run, never
called again after Fatal; --isolate refused).

fmpy runs with use_event_mode=True and early_return_allowed=True, as our master
instantiates an FMU that declares hasEventMode. Where the two differ by design it is
aligned at the comparison: after an early return fmpy records a row at the event time
and another after event mode (and one more after event mode at a step's end), our
master keeps its grid and records at communication points only (the step is completed
from the event time, as fmpy's next step does); so fmpy's rows are compared at the
grid's times (the last row of each, the one after event handling) and at the final row,
where both stop at the FMU's lastSuccessfulTime."""
import os
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import c_fmus
from conftest import cosim_binary
from test_c_fmus import as_param, read_csv
from test_master import write_ssd

H = 0.01


@pytest.fixture(scope="session")
def fmus3(tmp_path_factory):
    out = tmp_path_factory.mktemp("c-fmus3")
    return {model: c_fmus.build3(model, out) for model in c_fmus.MODELS3}


@pytest.fixture(scope="session")
def fmus2(tmp_path_factory):
    out = tmp_path_factory.mktemp("c-fmus2")
    return {model: c_fmus.build(model, out) for model in ("Feedthrough",)}


def cosim(*args, env=None):
    return subprocess.run([str(cosim_binary()), *map(str, args)], capture_output=True, text=True, env=env)


def ours(fmu, tmp_path, stop, columns, params=None, step=H, env=None):
    out = tmp_path / f"{fmu.stem}.csv"
    args = ["simulate", fmu, "--stop-time", stop, "--step", step, "--output", out,
            "--columns", ",".join(f"{fmu.stem}.{c}" for c in columns)]
    for name, value in (params or {}).items():
        args += ["--param", f"{fmu.stem}.{name}={as_param(value)}"]
    done = cosim(*args, env=env)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    return {name.removeprefix(f"{fmu.stem}."): r[name] for name in r}, done


def fmpy_run(fmu, stop, columns, start_values=None, step=H):
    return simulate_fmu(str(fmu), start_time=0.0, stop_time=stop, output_interval=step, output=columns,
                        start_values=start_values or {}, use_event_mode=True, early_return_allowed=True)


def on_grid(result, step):
    """fmpy's rows at the communication points start + k·step (the last row of each time,
    after any event handling) and its final row."""
    times = result["time"]
    k = np.round(times / step)
    keep = [i for i in range(len(times))
            if (times[i] == k[i] * step and (i + 1 == len(times) or times[i + 1] != times[i])) or i + 1 == len(times)]
    return result[keep]


def assert_identical(mine, theirs, columns):
    assert len(mine["time"]) == len(theirs), (len(mine["time"]), len(theirs))
    for name in ["time", *columns]:
        a, b = mine[name], theirs[name].astype(float)
        unequal = np.flatnonzero(a != b)
        assert unequal.size == 0, (f"{name}: ours != fmpy's in {unequal.size} rows, first at t = {mine['time'][unequal[0]]}: "
                                   f"{a[unequal[0]]!r} vs {b[unequal[0]]!r}")


FMI3_FUNCTIONS = 75  # every function fmpy's FMU3Slave resolves (FMI 3.0 §2.3, ME, CS, SE)


@pytest.mark.parametrize("model", c_fmus.MODELS3)
def test_fmpy_and_our_validate_find_no_problems(fmus3, model):
    assert validate_fmu(str(fmus3[model])) == []
    done = cosim("validate", fmus3[model])
    assert done.returncode == 0 and "no problems" in done.stdout, done.stdout + done.stderr
    folder, suffix = c_fmus.fmi3_platform()
    library = fmus3[model].parent / f"{model}.build3" / f"{model}{suffix}"
    assert len([s for s in c_fmus.exported_symbols(library) if s.startswith("fmi3")]) == FMI3_FUNCTIONS


def test_info_names_the_fmi3_types_and_capabilities(fmus3):
    done = cosim("info", fmus3["Feedthrough"])
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "FMI Version        3.0" in out and ("x86_64-linux" in out or "aarch64-linux" in out), out
    for t in ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
              "Boolean", "String", "Binary", "Mode"):
        assert f" {t} " in out, (t, out)
    assert "-5000000000" in out and "0102ff" in out, out
    ball = cosim("info", fmus3["BouncingBall"]).stdout
    assert "Event mode         yes" in ball and "Early return       yes" in ball, ball


def rk4_oscillator(stop, k=4.0, c=0.3, m=1.0, x=1.0, v=0.0, h=1e-3):
    """The Oscillator's own arithmetic, in Python floats (IEEE doubles, no fused
    multiply-add): x and v at every 10 ms."""
    def rhs(x, v):
        return v, (0.0 - c * v - k * x) / m
    rows = [(x, v)]
    for n in range(1, int(round(stop / h)) + 1):
        k1 = rhs(x, v)
        k2 = rhs(x + 0.5 * h * k1[0], v + 0.5 * h * k1[1])
        k3 = rhs(x + 0.5 * h * k2[0], v + 0.5 * h * k2[1])
        k4 = rhs(x + h * k3[0], v + h * k3[1])
        x += h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        v += h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        if n % 10 == 0:
            rows.append((x, v))
    return np.array(rows)


def test_the_oscillator_equals_fmpy_and_an_independent_rk4(fmus3, tmp_path):
    columns = ["x", "v", "x_f32"]
    mine, _ = ours(fmus3["Oscillator"], tmp_path, 5.0, columns)
    theirs = fmpy_run(fmus3["Oscillator"], 5.0, columns)
    assert theirs["x_f32"].dtype == np.float32
    assert_identical(mine, theirs, columns)
    reference = rk4_oscillator(5.0)
    assert np.array_equal(mine["x"], reference[:, 0]) and np.array_equal(mine["v"], reference[:, 1])
    # Float32 out: the f32 of x, widened exactly.
    assert np.array_equal(mine["x_f32"], mine["x"].astype(np.float32).astype(float))


def impact_times(h=1.0, g=9.81, e=0.7, bounces=3):
    """The ball's impacts in closed form, as the FMU computes them (a root per flight)."""
    times, t, v = [], 0.0, 0.0
    for _ in range(bounces):
        tau = (v + np.sqrt(v * v + 2.0 * g * h)) / g
        t, v_hit = t + tau, v - g * tau
        times.append(t)
        h, v = 0.0, -e * v_hit
    return times


def test_the_bouncing_ball_equals_fmpy_with_events_and_early_return(fmus3, tmp_path):
    columns = ["h", "v", "bounces", "impact_speed", "falling"]
    mine, done = ours(fmus3["BouncingBall"], tmp_path, 3.0, columns)
    theirs = fmpy_run(fmus3["BouncingBall"], 3.0, columns)
    # fmpy recorded the event rows (before and after each bounce) that our grid has not.
    assert len(theirs) > len(on_grid(theirs, H))
    assert_identical(mine, on_grid(theirs, H), columns)
    t_end = impact_times()[-1]
    assert abs(mine["time"][-1] - t_end) < 1e-12 and mine["bounces"][-1] == 3, mine["time"][-3:]
    assert mine["h"][-1] == 0.0 and mine["v"][-1] == 0.0
    assert "ended the simulation: fmi3 terminateSimulation" in done.stderr, done.stderr
    # Both bounces came through event mode: the rows right after each impact fly upwards.
    for t in impact_times()[:2]:
        after = np.flatnonzero(mine["time"] > t)[0]
        assert mine["v"][after] > 0 and mine["falling"][after] == 0


FEED = {"f32": 0.1, "f64": -1.0e300, "i8": -128, "u8": 255, "i16": -32768, "u16": 65535, "i32": -2147483648,
        "u32": 2147483647, "i64": -2147483648, "u64": 2147483647, "bool": True}


def test_every_scalar_type_passes_through_bit_for_bit_as_in_fmpy(fmus3, tmp_path):
    columns = [f"y_{t}" for t in FEED] + ["y_enum", "string_length", "binary_size", "binary_sum"]
    inputs = {f"u_{t}": v for t, v in FEED.items()} | {"u_enum": 3, "u_string": "h\u00e9llo"}
    # 0.5 = 5 · 0.1 exactly (our last point is the stop time, fmpy's start + n·h).
    mine, _ = ours(fmus3["Feedthrough"], tmp_path, 0.5, columns, inputs | {"u_binary": "deadbeef"}, step=0.1)
    theirs = fmpy_run(fmus3["Feedthrough"], 0.5, columns, inputs | {"u_binary": "deadbeef"}, step=0.1)
    assert_identical(mine, theirs, columns)
    assert theirs["y_u8"].dtype == np.uint8 and theirs["y_i64"].dtype == np.int64
    row = {c: mine[c][-1] for c in columns}
    assert row["y_f32"] == float(np.float32(0.1)) and row["y_f64"] == -1.0e300
    assert [row[f"y_{t}"] for t in ("i8", "u8", "i16", "u16", "i32")] == [-128, 255, -32768, 65535, -2147483648]
    assert row["y_enum"] == 3 and row["string_length"] == 6  # é is two bytes of UTF-8
    assert (row["binary_size"], row["binary_sum"]) == (4, 0xDE + 0xAD + 0xBE + 0xEF)
    # An enumeration by its item's name, as for FMI 2.0.
    named, _ = ours(fmus3["Feedthrough"], tmp_path, 0.1, ["y_enum"], {"u_enum": "off", "u_i64": 0}, step=0.1)
    assert list(named["y_enum"]) == [1, 1]


def test_values_the_masters_integer_or_the_fmus_type_cannot_hold_are_named(fmus3, tmp_path):
    fmu = fmus3["Feedthrough"]
    # The FMU's own start of u_i64 (-5e9) reaches y_i64: beyond SSP 1.0's 32-bit Integer.
    done = cosim("simulate", fmu, "--stop-time", 0.1, "--step", 0.1, "--output", tmp_path / "r.csv")
    assert done.returncode == 3, done.stderr
    assert "y_i64 = -5000000000 (FMI 3.0 Int64) is outside the master's 32-bit Integer" in done.stderr, done.stderr
    # 300 into a UInt8 is refused, never wrapped.
    done = cosim("simulate", fmu, "--stop-time", 0.1, "--step", 0.1, "--output", tmp_path / "r.csv",
                 "--param", "u_u8=300", "--param", "u_i64=0")
    assert done.returncode == 3 and "300 does not fit u_u8, an FMI 3.0 UInt8" in done.stderr, done.stderr
    assert not (tmp_path / "r.csv").exists()


def mixed_system(folder, fmus2, fmus3, extra=()):
    for name, fmu in (("Ft2.fmu", fmus2["Feedthrough"]), ("Ft3.fmu", fmus3["Feedthrough"]),
                      ("Osc.fmu", fmus3["Oscillator"])):
        (folder / name).write_bytes(fmu.read_bytes())
    connections = [("osc", "x", "ft2", "real_continuous_in"), ("ft2", "real_continuous_out", "ft3", "u_f32"),
                   ("ft2", "real_continuous_out", "ft3", "u_f64"), ("ft2", "integer_out", "ft3", "u_i8"),
                   ("ft2", "boolean_out", "ft3", "u_bool"), ("ft3", "y_u16", "ft2", "integer_in"), *extra]
    return write_ssd(folder / "mixed.ssd", {"osc": ("Osc.fmu", []), "ft2": ("Ft2.fmu", []), "ft3": ("Ft3.fmu", [])},
                     connections, [("ft3.u_i64", "Integer", 0), ("ft3.u_u16", "Integer", 77),
                                   ("ft2.boolean_in", "Boolean", "true")])


def test_a_system_mixes_fmi2_and_fmi3_components(fmus2, fmus3, tmp_path):
    ssd = mixed_system(tmp_path, fmus2, fmus3)
    out = tmp_path / "mixed.csv"
    done = cosim("simulate", ssd, "--step", H, "--algorithm", "gauss-seidel", "--output", out)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    alone, _ = ours(fmus3["Oscillator"], tmp_path, 1.0, ["x"])
    # The FMI 3.0 oscillator in the system is the oscillator alone, bit for bit; its x
    # crosses an FMI 2.0 Real into an FMI 3.0 Float32 (rounded to f32) and Float64 (exact).
    assert np.array_equal(r["osc.x"], alone["x"])
    assert np.array_equal(r["ft3.y_f64"], r["osc.x"])
    assert np.array_equal(r["ft3.y_f32"], r["osc.x"].astype(np.float32).astype(float))
    # UInt16 out of FMI 3.0 into an FMI 2.0 Integer, back as an Int8, and a Boolean.
    assert set(r["ft2.integer_out"]) == {77} and set(r["ft3.y_i8"]) == {77} and set(r["ft3.y_bool"]) == {1}
    jacobi = cosim("simulate", ssd, "--step", H, "--output", tmp_path / "jacobi.csv")
    assert jacobi.returncode == 0, jacobi.stderr
    # Jacobi steps every component from the last point's outputs, then hands them
    # through the two feedthrough FMUs at the new point (issue 21): the Float64 copy is
    # the oscillator of the same row, as with Gauss-Seidel (ft2 and ft3 feed each other,
    # but no output depends on itself: no loop to solve).
    j = read_csv(tmp_path / "jacobi.csv")
    assert np.array_equal(j["osc.x"], alone["x"]) and np.array_equal(j["ft3.y_f64"], j["osc.x"])
    checked = cosim("validate", ssd)
    assert checked.returncode == 0 and "no problems" in checked.stdout, checked.stdout + checked.stderr


@pytest.mark.parametrize("extra, message", [
    (("ft2", "real_discrete_out", "ft3", "u_i32"), "type mismatch, Real → Integer (FMI 3.0 Int32)"),
    (("ft3", "y_bool", "ft2", "real_discrete_in"), "type mismatch, Boolean → Real"),
    (("ft2", "string_out", "ft3", "u_string"), "String connections are not supported"),
    (("ft3", "y_binary", "ft3", "u_binary"), "Binary connections are not supported"),
])
def test_connections_ssp_does_not_allow_are_refused_by_name(fmus2, fmus3, tmp_path, extra, message):
    ssd = mixed_system(tmp_path, fmus2, fmus3, extra=[extra])
    done = cosim("simulate", ssd, "--step", H, "--output", tmp_path / "r.csv")
    assert done.returncode == 3 and message in done.stderr, done.stderr


def test_an_integer_too_wide_for_an_fmi3_input_is_refused_not_wrapped(fmus2, fmus3, tmp_path):
    ssd = mixed_system(tmp_path, fmus2, fmus3)
    text = ssd.read_text().replace('<ssv:Parameter name="ft3.u_u16"><ssv:Integer value="77"/>',
                                   '<ssv:Parameter name="ft3.u_u16"><ssv:Integer value="1000"/>')
    ssd.write_text(text)
    done = cosim("simulate", ssd, "--step", H, "--output", tmp_path / "r.csv")
    assert done.returncode != 0 and "1000 does not fit u_i8, an FMI 3.0 Int8" in done.stderr, done.stderr


def fault_env(tmp_path, fault):
    trace = tmp_path / "trace"
    env = dict(os.environ, TEST_FMU_TRACE=str(trace), TEST_FMU3_FAULT=fault, TMPDIR=str(tmp_path))
    return env, trace


def two_oscillators(tmp_path, fmus3):
    (tmp_path / "Osc.fmu").write_bytes(fmus3["Oscillator"].read_bytes())
    return write_ssd(tmp_path / "two.ssd", {"a": ("Osc.fmu", []), "b": ("Osc.fmu", [])}, [])


def test_after_fmi3_fatal_no_call_reaches_any_instance_of_the_fmu(fmus3, tmp_path):
    env, trace = fault_env(tmp_path, "fmi3DoStep:fatal:0.5")
    done = cosim("simulate", two_oscillators(tmp_path, fmus3), "--step", H, "--output", tmp_path / "r.csv", env=env)
    assert done.returncode == 4, done.stderr
    assert "fmi3DoStep returned fmi3Fatal" in done.stderr and "TEST_FMU3_FAULT" in done.stderr, done.stderr
    calls = trace.read_text().splitlines()
    assert calls[-1] == "a fmi3DoStep", calls[-4:]
    assert not any(c.endswith(("fmi3FreeInstance", "fmi3Terminate")) for c in calls), calls[-4:]
    assert calls.count("b fmi3DoStep") == 50, calls.count("b fmi3DoStep")  # b's steps before t = 0.5 only
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("fault, status", [("error", "fmi3Error"), ("discard", "fmi3Discard")])
def test_an_fmi3_error_or_discard_mid_run_fails_it_and_frees_the_instances(fmus3, tmp_path, fault, status):
    env, trace = fault_env(tmp_path, f"fmi3DoStep:{fault}:0.5")
    done = cosim("simulate", fmus3["Oscillator"], "--stop-time", 1, "--step", H, "--output", tmp_path / "r.csv",
                 env=env)
    assert done.returncode == 4, done.stderr
    assert f"fmi3DoStep returned {status}" in done.stderr and "in the step from t = 0.5" in done.stderr, done.stderr
    if fault == "discard":
        assert "without terminateSimulation" in done.stderr, done.stderr
    calls = trace.read_text().splitlines()
    assert calls[-1].endswith("fmi3FreeInstance"), calls[-3:]
    assert not any(p.name.startswith("tunnel-cosim") for p in tmp_path.iterdir()), list(tmp_path.iterdir())


def test_isolate_refuses_fmi3_fmus_with_a_reason(fmus3, tmp_path):
    done = cosim("simulate", fmus3["Oscillator"], "--stop-time", 1, "--step", H, "--isolate",
                 "--output", tmp_path / "r.csv")
    assert done.returncode == 3, done.stderr
    assert "--isolate runs FMI 2.0 FMUs only" in done.stderr, done.stderr


def test_the_python_package_runs_fmi3_fmus_as_the_cli_does(fmus3, tmp_path):
    import tunnel_cosim

    fmu = fmus3["BouncingBall"]
    columns = ["h", "v", "bounces", "falling"]
    cli, _ = ours(fmu, tmp_path, 3.0, columns)
    with pytest.warns(tunnel_cosim.SimulationWarning, match="ended the simulation"):
        r = tunnel_cosim.simulate(str(fmu), stop_time=3.0, step=H, columns=[f"BouncingBall.{c}" for c in columns])
    assert np.array_equal(r["time"], cli["time"])
    for c in columns:
        assert np.array_equal(r[f"BouncingBall.{c}"].astype(float), cli[c]), c
    assert r["BouncingBall.bounces"].dtype == np.int32 and r["BouncingBall.falling"].dtype == np.bool_


def test_a_wrong_instantiation_token_is_refused_with_the_fmus_reason(tmp_path):
    description = (c_fmus.SOURCES3 / "Oscillator" / "modelDescription.xml").read_text()
    token = "{0a3c1f52-7e64-4b18-9d2f-3c5e8a1b6d41}"
    assert token in description
    wrong = c_fmus.build3("Oscillator", tmp_path, description.replace(token, "{00000000-0000-0000-0000-000000000000}"),
                          name="Wrong")
    done = cosim("simulate", wrong, "--stop-time", 1, "--step", H, "--output", tmp_path / "r.csv")
    assert done.returncode == 4, done.stderr
    assert "does not match this binary's" in done.stderr and "Wrong" in done.stderr, done.stderr


def test_a_binary_lacking_an_fmi3_function_is_named(tmp_path):
    # The FMI 3.0 platform folder holding an FMI 2.0 binary: every fmi3 symbol is missing.
    fmu2 = c_fmus.build("Feedthrough", tmp_path / "two")
    folder2, suffix = c_fmus.fmi2_platform()
    folder3, _ = c_fmus.fmi3_platform()
    import zipfile
    broken = tmp_path / "Broken.fmu"
    with zipfile.ZipFile(fmu2) as src, zipfile.ZipFile(broken, "w") as dst:
        dst.writestr("modelDescription.xml", (c_fmus.SOURCES3 / "Feedthrough" / "modelDescription.xml").read_text())
        dst.writestr(f"binaries/{folder3}/Feedthrough{suffix}", src.read(f"binaries/{folder2}/Feedthrough{suffix}"))
    done = cosim("validate", broken)
    assert done.returncode == 1 and "fmi3" in done.stdout and "Feedthrough" in done.stdout, done.stdout + done.stderr


def test_a_fatal_from_fmi3_terminate_fails_a_complete_run_and_reaches_no_other_instance(fmus3, tmp_path):
    env, trace = fault_env(tmp_path, "fmi3Terminate:fatal:0")
    done = cosim("simulate", two_oscillators(tmp_path, fmus3), "--step", H, "--output", tmp_path / "r.csv", env=env)
    assert done.returncode == 4, done.stderr
    assert "fmi3Terminate returned fmi3Fatal" in done.stderr, done.stderr
    calls = trace.read_text().splitlines()
    assert calls[-1] == "a fmi3Terminate" and "b fmi3Terminate" not in calls, calls[-4:]
    assert not any(c.endswith("fmi3FreeInstance") for c in calls), calls[-4:]
