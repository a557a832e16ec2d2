"""FnnPidController and Terrain alone in fmpy, and the paper's closed loop (controller +
plant + sensors + terrain) coupled by a Python master on four FMU2Slave instances, compared
with `tunnel-cosim closed-loop` (crates/experiments/src/paper_system.rs, `run`) to the last bit."""
import csv
import math
import shutil
import subprocess
from contextlib import ExitStack

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import _slave, cosim_binary, fmu_path

TERRAIN_OUT = ["slip_left", "slip_right", "side_slip", "icr_expansion", "load_left", "load_right", "slope"]
PLANT_OUT = ["x", "y", "theta", "v_left", "v_right", "v"]
CTRL_OUT = ["u_left", "u_right", "heading_error", "cross_track_error", "kp", "ki", "kd", "progress"]
# The columns of `tunnel-cosim closed-loop`.
COLUMNS = ["time", "x", "y", "theta", "v", "u_left", "u_right", "heading_error", "cross_track_error",
           "kp", "ki", "kd", "progress", "finished"]
INTERFERENCE = {"none": 1, "intermittent": 2, "continuous": 3}
SCENE = {"single": 1, "complex": 2}
ROUTES = {"straight": 1, "curve": 2, "keypoints": 3}


def _finite_outputs(result, names):
    for name in names:
        assert np.all(np.isfinite(result[name])), name


def test_controller_alone_gives_finite_outputs():
    result = simulate_fmu(fmu_path("FnnPidController"), stop_time=2.0, output_interval=0.01,
                          start_values={"route": 1})  # straight
    _finite_outputs(result, CTRL_OUT)
    assert np.all((-1.0 <= result["u_left"]) & (result["u_left"] <= 1.0))
    assert np.all((-1.0 <= result["u_right"]) & (result["u_right"] <= 1.0))
    assert not np.any(result["finished"])


def _terrain(interference, scene=1, seed=5):
    result = simulate_fmu(fmu_path("Terrain"), stop_time=5.0, output_interval=0.01,
                          start_values={"interference": interference, "scene": scene, "seed": seed})
    _finite_outputs(result, TERRAIN_OUT)
    return result


def test_terrain_continuous_interference_varies_over_time():
    result = _terrain(INTERFERENCE["continuous"])
    # The Gauss-Markov noise is on slip, side slip and load; chi and slope are the scene's.
    for name in ["slip_left", "slip_right", "side_slip", "load_left", "load_right"]:
        assert len(np.unique(result[name])) > 100, name
        assert np.std(result[name]) > 1e-3, name
    assert np.all(result["icr_expansion"] == 1.05)
    assert np.all(result["slope"] == 0.0)


@pytest.mark.parametrize("scene, base", [
    ("single", {"slip_left": 0.02, "slip_right": 0.02, "side_slip": 0.0, "icr_expansion": 1.05,
                "load_left": 0.0, "load_right": 0.0, "slope": 0.0}),
    # The robot does not move (inputs x, y at 0): no slope, no cross-road side slip.
    ("complex", {"slip_left": 0.05, "slip_right": 0.05, "side_slip": 0.0, "icr_expansion": 1.2,
                 "load_left": 0.03, "load_right": 0.03, "slope": 0.0}),
])
def test_terrain_without_interference_gives_the_scene_base_values(scene, base):
    result = _terrain(INTERFERENCE["none"], scene=SCENE[scene])
    for name, value in base.items():
        assert np.all(result[name] == value), f"{name}: {np.unique(result[name])} != {value}"


def _python_closed_loop(route, interference, scene, seed, amplitude, fnn_enabled, stop, h, start):
    """`paper_system::run` re-done by an fmpy master: same call order, same Jacobi coupling."""
    x0, y0, theta0 = start
    with ExitStack() as stack:
        def open_(name, instance):
            slave, vrs, unzipdir = _slave(fmu_path(name), instance)
            stack.callback(shutil.rmtree, unzipdir, ignore_errors=True)
            slave.instantiate()
            stack.callback(slave.freeInstance)
            return slave, vrs

        c, cv = open_("FnnPidController", "controller")
        p, pv = open_("TrackedRobot", "plant")
        t, tv = open_("Terrain", "terrain")
        m, mv = open_("Sensors", "sensors")
        for s in (c, p, m, t):
            s.setupExperiment(startTime=0.0, stopTime=stop)
        if route in ROUTES:
            c.setInteger([cv["route"]], [ROUTES[route]])
        else:
            c.setString([cv["route_file"]], [route])
        c.setBoolean([cv["fnn_enabled"]], [fnn_enabled])
        p.setReal([pv["x0"], pv["y0"], pv["theta0"]], [x0, y0, theta0])
        t.setInteger([tv["interference"], tv["scene"], tv["seed"]], [interference, scene, seed])
        t.setReal([tv["amplitude"]], [amplitude])
        m.setInteger([mv["seed"]], [seed])  # the Sensors' declared noise, seeded like the terrain
        for s in (c, p, m, t):
            s.enterInitializationMode()

        plant_out = [pv[n] for n in PLANT_OUT]
        terrain_out = [tv[n] for n in TERRAIN_OUT]
        plant_terrain_in = [pv[n] for n in TERRAIN_OUT]
        ctrl_out = [cv[n] for n in CTRL_OUT]
        ctrl_in = [cv[n] for n in ["x", "y", "theta", "v_left", "v_right"]]
        terrain_in = [tv[n] for n in ["x", "y", "v"]]
        sensors_in = [mv[n] for n in ["x", "y", "theta", "v_left", "v_right"]]
        sensors_out = [mv[n + "_measured"] for n in ["x", "y", "theta", "v_left", "v_right"]]
        plant_u = [pv["u_left"], pv["u_right"]]
        finished_vr = [cv["finished"]]

        def couple(po, to, mo, co):
            c.setReal(ctrl_in, mo)
            m.setReal(sensors_in, po[:5])
            t.setReal(terrain_in, [po[0], po[1], po[5]])
            p.setReal(plant_u, co[:2])
            p.setReal(plant_terrain_in, to)

        # Initial values in initialization mode, as the master settles them: three sweeps
        # settle the chain robot -> sensors -> controller -> robot.
        for _ in range(3):
            couple(p.getReal(plant_out), t.getReal(terrain_out), m.getReal(sensors_out), c.getReal(ctrl_out))
        for s in (c, p, m, t):
            s.exitInitializationMode()

        steps = int(math.floor(stop / h + 0.5))  # Rust's f64::round for positive values
        rows = []
        for k in range(steps + 1):
            time = k * h
            po = p.getReal(plant_out)
            to = t.getReal(terrain_out)
            mo = m.getReal(sensors_out)
            co = c.getReal(ctrl_out)
            finished = bool(c.getBoolean(finished_vr)[0])
            rows.append([time, po[0], po[1], po[2], po[5], *co, float(finished)])
            if finished or k == steps:
                break
            couple(po, to, mo, co)
            for s in (c, p, m, t):
                s.doStep(currentCommunicationPoint=time, communicationStepSize=h)
        for s in (c, p, m, t):
            s.terminate()
    return np.array(rows)


def _rust_closed_loop(tmp_path, route, interference, scene, seed, fnn_enabled, stop, h, start):
    output = tmp_path / "rust.csv"
    args = [str(cosim_binary()), "closed-loop", "--route", route, "--interference", interference,
            "--scene", scene, "--seed", str(seed), "--stop-time", repr(stop), "--step", repr(h),
            "--start", ",".join(repr(v) for v in start), "--output", str(output)]
    if not fnn_enabled:
        args.append("--fixed-pid")
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, f"{' '.join(args)} failed:\n{done.stderr}"
    with open(output, newline="") as f:
        reader = csv.reader(f)
        assert next(reader) == COLUMNS
        return np.array([[float(v) for v in row] for row in reader])


@pytest.mark.parametrize("interference, scene, seed, fnn_enabled, stop, start", [
    ("continuous", "complex", 3, True, 20.0, (0.0, 0.3, 0.2)),
    ("continuous", "complex", 3, False, 20.0, (0.0, 0.3, 0.2)),
    # On the route, facing along it: drives through bursts and the complex scene's slopes
    # to the end of the 30 m route (finished at about 60 s, before stop_time).
    ("intermittent", "complex", 7, True, 90.0, (0.0, 0.0, 0.0)),
], ids=["continuous-fnn", "continuous-fixed-pid", "intermittent-fnn-to-the-end"])
def test_fmpy_master_reproduces_the_rust_closed_loop(tmp_path, interference, scene, seed, fnn_enabled, stop, start):
    h = 0.01
    rust = _rust_closed_loop(tmp_path, "straight", interference, scene, seed, fnn_enabled, stop, h, start)
    py = _python_closed_loop("straight", INTERFERENCE[interference], SCENE[scene], seed, 1.0, fnn_enabled,
                             stop, h, start)
    assert py.shape == rust.shape, f"python {py.shape[0]} rows, rust {rust.shape[0]} rows"
    assert np.all(np.isfinite(py))
    if stop == 90.0:
        assert py[-1, COLUMNS.index("finished")] == 1.0 and py[-1, 0] < stop
    diff = np.abs(py - rust)
    bad = np.flatnonzero(diff.max(axis=1) > 1e-12)
    where = ""
    if bad.size:
        k = bad[0]
        cols = [COLUMNS[j] for j in np.flatnonzero(diff[k] > 1e-12)]
        where = (f"; first differing row {k} (t = {rust[k, 0]}): columns {cols}, "
                 f"python {py[k].tolist()} rust {rust[k].tolist()} (tunnel-cosim loads "
                 f"target/release/lib*_fmu.so, fmpy dist/*.fmu: are they from the same build?)")
    for j, name in enumerate(COLUMNS):
        assert diff[:, j].max() <= 1e-12, f"column {name}: max |python - rust| = {diff[:, j].max():.3e}{where}"
    # They are in fact the same binaries with the same calls: bit-identical.
    assert np.array_equal(py, rust)
