"""Our master against fmpy on FMUs written in C, in the style of the Modelica Reference
FMUs (tests/c-fmus, built here with `cc`, see c_fmus.py): VanDerPol (continuous states
with declared derivatives), BouncingBall (events; ends itself by fmi2Discard +
fmi2Terminated between communication points) and Feedthrough (every type).

Each FMU runs through `tunnel-cosim simulate` and through `fmpy.simulate_fmu` with the
same start, stop, step and start values, and every column is compared bit for bit.
That is possible because both masters compute their communication points as
`start + k·h` (fmpy's simulateCS: `start_time + n_steps * output_interval`) and
record after each step, and because the C FMUs step on their own fixed solver grid, so
the last bits of the step size a master passes cannot change their results. Where the
two masters differ by design it is aligned and said at the comparison: fmpy's
`simulate_ssp` accumulates `t += h`, starts every connection at 0 and stamps each row
with the time before its step. Beside the cross-check, each model is also held against
an independent computation (a Python RK4, the closed-form bounce times, the inputs
themselves), so an error both masters share would still show.

Strings: our master sets String parameters and inputs but neither records nor connects
String variables (crates/master/src/master/signals.rs), and fmpy's recorder keeps no Strings either;
the Feedthrough makes them observable through Integer outputs (the UTF-8 lengths)."""
import csv
import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Discard,
                       fmi2Error, fmi2LastSuccessfulTime, fmi2Terminated)
from fmpy.ssp.simulation import simulate_ssp
from fmpy.validation import validate_fmu

import c_fmus
from conftest import _slave, cosim_binary
from fmpy_ssp import ssp_parameter_set
from test_master import write_ssd

H = 0.01

# FMI 2.0 §2.1 and §4.2: the common and the co-simulation functions, 25 + 9.
FMI2_CS_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("c-fmus")
    return {model: c_fmus.build(model, out) for model in c_fmus.MODELS}


def cosim(*args):
    return subprocess.run([str(cosim_binary()), *map(str, args)], capture_output=True, text=True)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: values[:, j] for j, name in enumerate(header)}


def as_param(value):
    """A value as `--param` reads it: Booleans as true/false, Reals in Python's shortest
    round-trip form (which Rust parses back to the same f64)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def ours(fmu, tmp_path, stop, columns, start_values=None):
    """Our master on one FMU (a system of one, its component named after the file)."""
    out = tmp_path / f"{fmu.stem}.csv"
    args = ["simulate", fmu, "--stop-time", stop, "--step", H, "--output", out,
            "--columns", ",".join(f"{fmu.stem}.{c}" for c in columns)]
    for name, value in (start_values or {}).items():
        args += ["--param", f"{fmu.stem}.{name}={as_param(value)}"]
    done = cosim(*args)
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    return {name.removeprefix(f"{fmu.stem}."): r[name] for name in r}, done


def fmpy_run(fmu, stop, columns, start_values=None):
    # For co-simulation, fmpy's communication step is the output interval.
    return simulate_fmu(str(fmu), start_time=0.0, stop_time=stop, output_interval=H, output=columns,
                        start_values=start_values or {})


def assert_identical(mine, theirs, columns):
    """Every row and column of our CSV equals fmpy's result bit for bit."""
    assert len(mine["time"]) == len(theirs), (len(mine["time"]), len(theirs))
    for name in ["time", *columns]:
        a, b = mine[name], theirs[name].astype(float)
        unequal = np.flatnonzero(a != b)
        assert unequal.size == 0, (f"{name}: ours != fmpy's in {unequal.size} rows, first at t = {mine['time'][unequal[0]]}: "
                                   f"{a[unequal[0]]!r} vs {b[unequal[0]]!r}")


def test_the_layer_exports_exactly_the_fmi2_co_simulation_api(fmus):
    for model, fmu in fmus.items():
        folder, suffix = c_fmus.fmi2_platform()
        library = fmu.parent / f"{model}.build" / f"{model}{suffix}"
        assert c_fmus.exported_symbols(library) == FMI2_CS_FUNCTIONS, model
        with zipfile.ZipFile(fmu) as z:
            assert f"binaries/{folder}/{model}{suffix}" in z.namelist()


def test_the_layer_refuses_what_fmi2_forbids_and_says_why(fmus):
    """The shared C layer's own answers, driven through fmpy's FMU2Slave with a logger
    that keeps the messages: a master under test relies on them."""
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, text: messages.append(text.decode()))
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    # No fmpy.logging.addLoggerProxy: it keeps one process-wide target, which would call
    # this logger after the test. The layer's messages here carry no '%', so the format
    # string is the text.

    def refused(call, text, status=fmi2Error):
        with pytest.raises(FMICallException) as e:
            call()
        assert e.value.status == status and messages and text in messages[-1], (e.value.status, messages[-1:])

    slave, vrs, unzipdir = _slave(str(fmus["BouncingBall"]), "ball")
    try:
        slave.instantiate(callbacks=callbacks)
        refused(lambda: slave.getReal([vrs["h"]]), "fmi2GetReal is not allowed in instantiated")
        slave.setReal([vrs["e"]], [0.5])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        refused(lambda: slave.setReal([vrs["e"]], [0.6]), "e (value reference 6) cannot be set in step mode")
        refused(lambda: slave.setReal([vrs["bounces"]], [1.0]), "no Real variable has value reference 8")
        refused(lambda: slave.getReal([99]), "no Real variable has value reference 99")
        refused(lambda: slave.fmi2GetReal(slave.component, None, 1, None), "fmi2GetReal: vr is NULL with nvr = 1")
        refused(lambda: slave.getFMUstate(), "fmi2GetFMUstate is not supported")
        refused(lambda: slave.doStep(0.5, H), "communication point 0.5, but the last step ended at 0")
        slave.doStep(0.0, H)
        assert slave.getRealStatus(fmi2LastSuccessfulTime) == H and not slave.getBooleanStatus(fmi2Terminated)
        k = 1
        with pytest.raises(FMICallException) as e:
            while k < 1000:
                slave.doStep(k * H, H)
                k += 1
        assert e.value.status == fmi2Discard and slave.getBooleanStatus(fmi2Terminated)
        t_end = slave.getRealStatus(fmi2LastSuccessfulTime)
        times, _ = impacts(e=0.5)
        assert k * H < t_end < (k + 1) * H and abs(t_end - times[-1]) < 1e-12, (k, t_end, times)
        assert slave.getReal([vrs["h"], vrs["v"]]) == [0.0, 0.0] and slave.getInteger([vrs["bounces"]]) == [3]
        refused(lambda: slave.doStep(t_end, H), "the model terminated at t = ")
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    # A GUID other than the binary's: no instance, and the logger says why.
    md = read_model_description(str(fmus["Feedthrough"]))
    unzipdir = extract(str(fmus["Feedthrough"]))
    try:
        wrong = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
        with pytest.raises(Exception, match="Failed to instantiate"):
            wrong.instantiate(callbacks=callbacks)
        assert "does not match this binary" in messages[-1], messages[-1]
        wrong.freeLibrary()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


@pytest.mark.parametrize("model", c_fmus.MODELS)
def test_fmpy_and_our_validate_find_no_problems(fmus, model):
    assert validate_fmu(str(fmus[model])) == []
    done = cosim("validate", fmus[model])
    assert done.returncode == 0 and "no problems" in done.stdout, done.stdout + done.stderr


def test_a_derivative_missing_from_initial_unknowns_is_still_flagged(tmp_path):
    # FMI 2.0 §2.2.8: every state derivative with initial calculated is an InitialUnknown.
    description = (c_fmus.SOURCES / "VanDerPol" / "modelDescription.xml").read_text()
    entry = '      <Unknown index="4" dependencies="1 3 5"/>\n    </InitialUnknowns>'
    assert entry in description
    broken = c_fmus.build("VanDerPol", tmp_path, description.replace(entry, "    </InitialUnknowns>"))
    assert any("InitialUnknowns" in p and "der(x1)" in p for p in validate_fmu(str(broken)))
    done = cosim("validate", broken)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "der(x1)" in done.stdout and "InitialUnknowns" in done.stdout, done.stdout


VDP_COLUMNS = ["x0", "der(x0)", "x1", "der(x1)", "mu"]


def vdp_rk4(mu, x0, x1, stop, dt=1e-3):
    """The same RK4 on the same 1 ms grid, written again in Python: an independent
    reading of the model, to within rounding."""
    def f(a, b):
        return b, mu * ((1.0 - a * a) * b) - a
    out = [(x0, x1)]
    per_row = round(H / dt)
    for _ in range(round(stop / dt)):
        k1 = f(x0, x1)
        k2 = f(x0 + 0.5 * dt * k1[0], x1 + 0.5 * dt * k1[1])
        k3 = f(x0 + 0.5 * dt * k2[0], x1 + 0.5 * dt * k2[1])
        k4 = f(x0 + dt * k3[0], x1 + dt * k3[1])
        x0 += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        x1 += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        out.append((x0, x1))
    return np.array(out[::per_row])


@pytest.mark.parametrize("start_values", [{}, {"mu": 2.5, "x0": 0.5, "x1": -1.0}], ids=["defaults", "set"])
def test_vanderpol_ours_equals_fmpy_bit_for_bit(fmus, tmp_path, start_values):
    stop = 10.0
    mine, _ = ours(fmus["VanDerPol"], tmp_path, stop, VDP_COLUMNS, start_values)
    theirs = fmpy_run(fmus["VanDerPol"], stop, VDP_COLUMNS, start_values)
    assert len(mine["time"]) == round(stop / H) + 1 and mine["time"][-1] == stop
    assert_identical(mine, theirs, VDP_COLUMNS)
    mu, x0, x1 = (start_values.get(k, d) for k, d in [("mu", 1.0), ("x0", 2.0), ("x1", 0.0)])
    assert np.all(mine["mu"] == mu)
    reference = vdp_rk4(mu, x0, x1, stop)
    assert np.max(np.abs(mine["x0"] - reference[:, 0])) < 1e-12
    assert np.max(np.abs(mine["x1"] - reference[:, 1])) < 1e-12
    # The derivatives are the model's right-hand side at the recorded states.
    assert np.max(np.abs(mine["der(x0)"] - mine["x1"])) == 0.0
    assert np.max(np.abs(mine["der(x1)"] - (mu * ((1 - mine["x0"] ** 2) * mine["x1"]) - mine["x0"]))) < 1e-12
    assert np.ptp(mine["x0"]) > 3.0, "the oscillator oscillated"


@pytest.mark.parametrize("start, stop", [(0.0, 1.005), (0.5, 2.0), (-1.0, 1.0), (0.3, 1.234)])
def test_vanderpol_off_zero_starts_and_short_last_steps_ours_equals_fmpy(fmus, tmp_path, start, stop):
    # Both masters shorten the last step to land on the stop time, and both count their
    # points from the start time, so even these runs agree bit for bit.
    out = tmp_path / "o.csv"
    done = cosim("simulate", fmus["VanDerPol"], f"--start-time={start}", "--stop-time", stop, "--step", H,
                 "--output", out, "--columns", "VanDerPol.x0,VanDerPol.x1")
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    mine = {"time": r["time"], "x0": r["VanDerPol.x0"], "x1": r["VanDerPol.x1"]}
    theirs = simulate_fmu(str(fmus["VanDerPol"]), start_time=start, stop_time=stop, output_interval=H, output=["x0", "x1"])
    assert mine["time"][0] == start and mine["time"][-1] == stop
    assert_identical(mine, theirs, ["x0", "x1"])


BALL_COLUMNS = ["h", "der(h)", "v", "der(v)", "bounces", "impact_speed", "falling"]


def impacts(h0=1.0, g=9.81, e=0.7, n=3):
    """Closed-form impact times and speeds of a ball dropped from h0: the flight after an
    impact at speed v lasts 2·e·v/g and ends at speed e·v."""
    t = math.sqrt(2.0 * h0 / g)
    v = g * t
    times, speeds = [t], [v]
    for _ in range(n - 1):
        v *= e
        t += 2.0 * v / g
        times.append(t)
        speeds.append(v)
    return times, speeds


@pytest.mark.parametrize("h0, e, max_bounces", [(1.0, 0.7, 3), (0.3, 0.9, 6), (1e-6, 0.7, 1)],
                         ids=["defaults", "six-bounces", "within-the-first-step"])
def test_the_ball_ends_itself_between_steps_and_both_masters_record_its_last_state(fmus, tmp_path, h0, e, max_bounces):
    stop, g = 3.0, 9.81
    params = {"h": h0, "e": e, "max_bounces": max_bounces}
    mine, done = ours(fmus["BouncingBall"], tmp_path, stop, BALL_COLUMNS, params)
    theirs = fmpy_run(fmus["BouncingBall"], stop, BALL_COLUMNS, params)
    assert "ended the simulation" in done.stderr, done.stderr
    times, speeds = impacts(h0, g, e, max_bounces)
    t_end = theirs["time"][-1]
    # fmpy's last row is at the FMU's fmi2LastSuccessfulTime: the last impact, which
    # lies off the communication grid.
    assert abs(t_end - times[-1]) < 1e-12, (t_end, times[-1])
    assert abs(t_end / H - round(t_end / H)) > 0.01
    n_steps = math.floor(t_end / H)
    assert len(theirs) == n_steps + 2  # start, every complete step, the end
    check_flight(theirs, times, speeds, h0, g, e)
    # Ours ends there too (issue 10, item 5), with the caught ball as its last row.
    assert mine["time"][-1] == t_end, f"our last row is at t = {mine['time'][-1]!r}, the FMU ended at {t_end!r}"
    assert_identical(mine, theirs, BALL_COLUMNS)
    assert (mine["h"][-1], mine["v"][-1], mine["bounces"][-1]) == (0.0, 0.0, max_bounces)
    assert abs(mine["impact_speed"][-1] - speeds[-1]) < 1e-12


def test_an_output_interval_keeps_the_last_row_of_a_run_the_fmu_ended(fmus, tmp_path):
    # fmpy's output interval is its communication step: ours records every fifth of
    # the same steps, which must be fmpy's rows 0, 5, 10, ..., and the end row.
    out = tmp_path / "ball.csv"
    done = cosim("simulate", fmus["BouncingBall"], "--step", H, "--output-interval", 5 * H, "--stop-time", 3.0,
                 "--output", out, "--columns", ",".join(f"BouncingBall.{c}" for c in BALL_COLUMNS))
    assert done.returncode == 0, done.stderr
    r = read_csv(out)
    mine = {name.removeprefix("BouncingBall."): r[name] for name in r}
    theirs = fmpy_run(fmus["BouncingBall"], 3.0, BALL_COLUMNS)
    rows = [*range(0, len(theirs) - 1, 5), len(theirs) - 1]
    assert_identical(mine, theirs[rows], BALL_COLUMNS)


def test_with_log_the_fmus_debug_messages_reach_the_user(fmus, tmp_path):
    # loggingOn travels to the FMU (fmi2Instantiate) and the varargs logger hands its
    # messages on; without --log only the discard, which is always logged, shows.
    ball = fmus["BouncingBall"]
    quiet = cosim("simulate", ball, "--step", H, "--stop-time", 3.0, "--output", tmp_path / "q.csv")
    loud = cosim("simulate", ball, "--step", H, "--stop-time", 3.0, "--output", tmp_path / "l.csv", "--log")
    assert quiet.returncode == 0 and loud.returncode == 0, quiet.stderr + loud.stderr
    assert "impact" not in quiet.stderr and "the model ended itself" in quiet.stderr, quiet.stderr
    logged = [line.split("impact ", 1)[1] for line in loud.stderr.splitlines() if "logEvents: impact" in line]
    times, _ = impacts()
    assert [int(m.split()[0]) for m in logged] == [1, 2, 3], loud.stderr
    for message, t in zip(logged, times):
        assert abs(float(message.split("t = ")[1].split(",")[0].split(":")[0]) - t) < 1e-12, message


def check_flight(r, times, speeds, h0, g, e):
    """Before the end, the states follow the closed-form flight and the counter the impacts."""
    t = r["time"][:-1]
    bounces = np.searchsorted(times, t, side="right")
    assert np.array_equal(r["bounces"][:-1], bounces)
    began = np.concatenate([[0.0], times])[bounces]
    h_began = np.where(bounces == 0, h0, 0.0)
    v_began = np.concatenate([[0.0], e * np.array(speeds)])[bounces]
    tau = t - began
    assert np.max(np.abs(r["h"][:-1] - (h_began + v_began * tau - 0.5 * g * tau**2))) < 1e-12
    assert np.max(np.abs(r["v"][:-1] - (v_began - g * tau))) < 1e-12
    assert np.array_equal(r["falling"][:-1].astype(float), (r["v"][:-1] < 0).astype(float))
    assert np.max(np.abs(r["impact_speed"][:-1] - np.concatenate([[0.0], speeds])[bounces])) < 1e-12


FEEDTHROUGH_VALUES = {
    "real_continuous_in": 0.1 + 2.0**-40,
    "real_discrete_in": -1.5e-300,
    "integer_in": -(2**31),
    "boolean_in": True,
    "string_in": "tunnel ✓ 100%",
    "real_parameter": math.pi,
    "integer_parameter": 2**31 - 1,
    "boolean_parameter": False,
    "string_parameter": "tunnel-cosim",
}
FEEDTHROUGH_COLUMNS = ["real_continuous_out", "real_discrete_out", "integer_out", "boolean_out", "string_in_length",
                       "string_parameter_length", "real_parameter", "integer_parameter", "boolean_parameter"]


@pytest.mark.parametrize("values", [FEEDTHROUGH_VALUES, {}], ids=["set", "defaults"])
def test_feedthrough_of_every_type_ours_equals_fmpy_and_the_inputs(fmus, tmp_path, values):
    mine, _ = ours(fmus["Feedthrough"], tmp_path, 1.0, FEEDTHROUGH_COLUMNS, values)
    theirs = fmpy_run(fmus["Feedthrough"], 1.0, FEEDTHROUGH_COLUMNS, values)
    assert_identical(mine, theirs, FEEDTHROUGH_COLUMNS)
    given = {**{"real_continuous_in": 0.0, "real_discrete_in": 0.0, "integer_in": 0, "boolean_in": False,
                "string_in": "", "real_parameter": 0.5, "integer_parameter": 7, "boolean_parameter": True,
                "string_parameter": "parameter"}, **values}
    expected = {
        "real_continuous_out": given["real_continuous_in"],
        "real_discrete_out": given["real_discrete_in"],
        "integer_out": given["integer_in"],
        "boolean_out": float(given["boolean_in"]),
        "string_in_length": len(given["string_in"].encode("utf-8")),
        "string_parameter_length": len(given["string_parameter"].encode("utf-8")),
        "real_parameter": given["real_parameter"],
        "integer_parameter": given["integer_parameter"],
        "boolean_parameter": float(given["boolean_parameter"]),
    }
    for name, value in expected.items():
        assert np.all(mine[name] == value), (name, mine[name][:2], value)


# The feedthrough coupled to VanDerPol and to the ball: one connection of each type
# (Real continuous, Real discrete, Integer, Boolean), declared with SSP type elements.
SYSTEM_LINKS = [
    ("vdp", "x0", "Real", "ft", "real_continuous_in"),
    ("ball", "impact_speed", "Real", "ft", "real_discrete_in"),
    ("ball", "bounces", "Integer", "ft", "integer_in"),
    ("ball", "falling", "Boolean", "ft", "boolean_in"),
]
FEEDS = {"ft.real_continuous_out": "vdp.x0", "ft.real_discrete_out": "ball.impact_speed",
         "ft.integer_out": "ball.bounces", "ft.boolean_out": "ball.falling"}
# mu away from its default; 100 bounces keep the ball going past the 2 s stop time
# (it would come to rest at 2.56 s), so fmpy's simulate_ssp, which has no notion of a
# component ending the run, can follow it.
SYSTEM_PARAMETERS = [("vdp.mu", "Real", "1.5"), ("ball.max_bounces", "Integer", "100")]
SYSTEM_STOP = 2.0


def system_ssp(tmp_path, fmus):
    """An .ssp holding SystemStructure.ssd and the three FMUs under resources/."""
    sources = {"vdp": "VanDerPol", "ball": "BouncingBall", "ft": "Feedthrough"}
    connectors = {name: [] for name in sources}
    for a, out, kind, b, inp in SYSTEM_LINKS:
        connectors[a].append((out, "output", kind))
        connectors[b].append((inp, "input", kind))
        # fmpy's simulate_ssp records the connectors only: the feedthrough's outputs too.
        connectors[b].append((inp.replace("_in", "_out"), "output", kind))
    elements = "".join(
        f'<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{model}.fmu"><ssd:Connectors>'
        + "".join(f'<ssd:Connector name="{c}" kind="{k}"><ssc:{t}/></ssd:Connector>' for c, k, t in connectors[name])
        + "</ssd:Connectors></ssd:Component>"
        for name, model in sources.items())
    links = "".join(f'<ssd:Connection startElement="{a}" startConnector="{o}" endElement="{b}" endConnector="{i}"/>'
                    for a, o, _, b, i in SYSTEM_LINKS)
    params = "".join(f'<ssv:Parameter name="{n}"><ssv:{t} value="{v}"/></ssv:Parameter>' for n, t, v in SYSTEM_PARAMETERS)
    ssd = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="cfmus"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="cfmus">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p">
      <ssv:Parameters>{params}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    <ssd:Elements>{elements}</ssd:Elements>
    <ssd:Connections>{links}</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{SYSTEM_STOP}"/>
</ssd:SystemStructureDescription>'''
    ssp = tmp_path / "cfmus.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        for model in sources.values():
            z.write(fmus[model], f"resources/{model}.fmu")
    return ssp


def run_system(ssp, tmp_path, *options):
    out = tmp_path / "system.csv"
    done = cosim("simulate", ssp, "--step", H, "--stop-time", SYSTEM_STOP, "--output", out, *options)
    assert done.returncode == 0, done.stderr
    return read_csv(out)


def test_our_validate_accepts_the_system(fmus, tmp_path):
    done = cosim("validate", system_ssp(tmp_path, fmus))
    assert done.returncode == 0 and "no problems" in done.stdout, done.stdout + done.stderr


def test_gauss_seidel_hands_every_type_on_in_the_same_step(fmus, tmp_path):
    ssp = system_ssp(tmp_path, fmus)
    r = run_system(ssp, tmp_path, "--algorithm", "gauss-seidel")
    assert len(r["time"]) == round(SYSTEM_STOP / H) + 1
    # Gauss-Seidel steps the sources before the feedthrough: its outputs are the
    # sources' outputs of the same row, exactly.
    for out, source in FEEDS.items():
        assert np.array_equal(r[out], r[source]), out
    # The sources inside the system are the same runs as alone in fmpy, bit for bit.
    vdp = fmpy_run(fmus["VanDerPol"], SYSTEM_STOP, ["x0", "x1"], {"mu": 1.5})
    ball = fmpy_run(fmus["BouncingBall"], SYSTEM_STOP, ["h", "v", "bounces", "impact_speed", "falling"], {"max_bounces": 100})
    for name, theirs in [("vdp.x0", vdp["x0"]), ("vdp.x1", vdp["x1"]), ("ball.h", ball["h"]),
                         ("ball.bounces", ball["bounces"]), ("ball.impact_speed", ball["impact_speed"]),
                         ("ball.falling", ball["falling"])]:
        assert np.array_equal(r[name], theirs.astype(float)), name
    # Every type really moved: x0 fell from 2 past 1, the ball bounced four times.
    assert np.ptp(r["ft.real_continuous_out"]) > 1.0 and r["ft.integer_out"][-1] == 4
    assert set(r["ft.boolean_out"]) == {0.0, 1.0} and len(set(r["ft.real_discrete_out"])) == 5


def test_the_system_in_jacobi_matches_fmpy_simulate_ssp(fmus, tmp_path):
    ssp = system_ssp(tmp_path, fmus)
    # Our Jacobi steps every component from the outputs of the last point, then hands
    # the new outputs through the feedthrough FMU at the new point (issue 21): its
    # outputs are the sources' of the same row, as with Gauss-Seidel.
    r = run_system(ssp, tmp_path, "--algorithm", "jacobi")
    for out, source in FEEDS.items():
        assert np.array_equal(r[out], r[source]), out
    # fmpy's simulate_ssp starts every connection at 0 (our --fmpy-compatible), ignores
    # the .ssd's own bindings (given as parameter_set), accumulates t += h and stamps
    # each row with the time before its step, and records only the connectors.
    reference = simulate_ssp(str(ssp), stop_time=SYSTEM_STOP, step_size=H, parameter_set=ssp_parameter_set(ssp))
    mine = run_system(ssp, tmp_path, "--algorithm", "jacobi", "--fmpy-compatible")
    n = len(reference)
    assert n == round(SYSTEM_STOP / H) and len(mine["time"]) == n + 1
    assert np.allclose(reference["time"] + H, mine["time"][1:], rtol=0, atol=1e-12)
    compared = [name for name in reference.dtype.names if name != "time"]
    assert sorted(compared) == sorted({*FEEDS, *FEEDS.values(), "ft.real_continuous_in", "ft.real_discrete_in",
                                       "ft.integer_in", "ft.boolean_in"}), compared
    for name in compared:
        if name in mine:
            theirs = reference[name].astype(float)
            unequal = np.flatnonzero(theirs != mine[name][1:])
            assert unequal.size == 0, f"{name}: first difference at row {unequal[0]}: {theirs[unequal[0]]!r} vs {mine[name][1 + unequal[0]]!r}"
    assert all(name in mine for name in [*FEEDS, *FEEDS.values()])


def two_feedthroughs(tmp_path, fmus, links, parameters=()):
    connectors = {"ft": [], "ft2": []}
    for a, out, b, inp in links:
        connectors[a].append((out, "output"))
        connectors[b].append((inp, "input"))
    ft = fmus["Feedthrough"]
    return write_ssd(tmp_path / "two.ssd", {"ft": (ft, connectors["ft"]), "ft2": (ft, connectors["ft2"])}, links, parameters)


def test_loops_follow_the_declared_dependencies_of_each_output(fmus, tmp_path):
    # Real out of ft into ft2 and back through the same pair: a real algebraic loop, and
    # one of the identity (y = u both ways), which every value solves: refused as such.
    loop = two_feedthroughs(tmp_path, fmus, [("ft", "real_continuous_out", "ft2", "real_continuous_in"),
                                             ("ft2", "real_continuous_out", "ft", "real_continuous_in")])
    done = cosim("simulate", loop, "--step", H, "--output", tmp_path / "loop.csv")
    assert done.returncode == 3 and "algebraic loop" in done.stderr, done.stderr
    assert "no unique solution" in done.stderr, done.stderr
    assert "ft.real_continuous_out → ft2.real_continuous_in → ft2.real_continuous_out → ft.real_continuous_in" in done.stderr
    # Real one way, Integer the other: the components feed each other, but no output
    # depends on itself (ModelStructure says integer_out depends on integer_in only).
    cross = two_feedthroughs(tmp_path, fmus, [("ft", "real_continuous_out", "ft2", "real_continuous_in"),
                                              ("ft2", "integer_out", "ft", "integer_in")],
                             [("ft.real_continuous_in", "Real", 1.25), ("ft2.integer_in", "Integer", 5)])
    for algorithm in ["gauss-seidel", "jacobi"]:
        out = tmp_path / f"{algorithm}.csv"
        done = cosim("simulate", cross, "--algorithm", algorithm, "--step", H, "--stop-time", 0.05, "--output", out,
                     "--columns", "ft.real_continuous_out,ft.integer_out,ft2.real_continuous_out,ft2.integer_out")
        assert done.returncode == 0, done.stderr
        r = read_csv(out)
        # Without a loop, initialization leaves every connection satisfied: each input
        # has its source's initial output before the first step, in both directions.
        assert r["ft2.real_continuous_out"][0] == r["ft.real_continuous_out"][0] == 1.25, algorithm
        assert r["ft.integer_out"][0] == r["ft2.integer_out"][0] == 5, (algorithm, r["ft.integer_out"][0])
        assert np.all(r["ft.integer_out"] == 5) and np.all(r["ft2.real_continuous_out"] == 1.25), algorithm
