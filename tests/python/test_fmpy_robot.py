"""TrackedRobot.fmu in fmpy: validation, simulation against the analytic steady state,
and the FMU-state round trip through FMU2Slave."""
import shutil

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import DIST, _slave


def test_every_fmu_in_dist_validates():
    fmus = sorted(DIST.glob("*.fmu"))
    assert fmus, "no FMU in dist/"
    for fmu in fmus:
        problems = validate_fmu(str(fmu))
        assert problems == [], f"{fmu.name}: {problems}"


def test_constant_command_reaches_the_analytic_speed(robot_fmu):
    u = 0.5
    result = simulate_fmu(robot_fmu, stop_time=5.0, output_interval=0.01,
                          start_values={"u_left": u, "u_right": u})
    v_steady = 1.5 * u  # max_speed * u
    assert abs(result["v"][-1] - v_steady) < 1e-9
    # First-order drive lag from rest: x(t) = v (t - T_m (1 - exp(-t/T_m))), T_m = 0.1 s.
    t = result["time"][-1]
    x_expected = v_steady * (t - 0.1 * (1 - np.exp(-t / 0.1)))
    assert abs(result["x"][-1] - x_expected) < 1e-9
    assert np.all(result["y"] == 0.0)


def _steps(slave, vrs, t0, n, h=0.01):
    out = []
    for k in range(n):
        t = t0 + k * h
        slave.setReal([vrs["u_left"], vrs["u_right"]], [0.3 + 0.2 * np.sin(t), 0.6])
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        out.append(slave.getReal([vrs["x"], vrs["y"], vrs["theta"]]))
    return out


def test_fmu_state_serialize_round_trip_continues_identically(robot_fmu):
    slave, vrs, unzipdir = _slave(robot_fmu, "a")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        _steps(slave, vrs, 0.0, 100)
        state = slave.getFMUstate()
        serialized = slave.serializeFMUstate(state)
        first = _steps(slave, vrs, 1.0, 100)
        restored = slave.deSerializeFMUstate(serialized)
        slave.setFMUstate(restored)
        again = _steps(slave, vrs, 1.0, 100)
        assert first == again
        slave.freeFMUstate(state)
        slave.freeFMUstate(restored)
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def test_reset_reuses_one_instance_like_a_parameter_sweep(robot_fmu):
    slave, vrs, unzipdir = _slave(robot_fmu, "sweep")
    try:
        slave.instantiate()
        runs = []
        for gauge in (0.55, 0.8, 0.55):
            slave.setReal([vrs["track_gauge"]], [gauge])
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            runs.append(_steps(slave, vrs, 0.0, 200))
            slave.terminate()
            slave.reset()
        assert runs[0] == runs[2]
        assert runs[0] != runs[1]
        slave.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
