"""Scenarios from Python (issue 22): ``simulate(..., scenario=)`` applies each event at
its communication point, as the CLI's ``--scenario`` does, bit for bit; its notes are
``SimulationWarning``s; a broken scenario raises ``BrokenInput`` with the CLI's message;
``sweep(..., scenario=)`` runs every parameter set under the one scenario."""
import csv
import subprocess
import warnings

import pytest

import tunnel_cosim
from conftest import ROOT, cosim_binary

KEYPOINTS = ROOT / "scenarios" / "keypoints.ssp"
FAULTS = """\
description: faults on the keypoints route
defaults: {model: robot}
events:
  - {time: 1, variable: drive_gain_left, action: override, value: 0.7}
  - {time: 1.5, variable: u_right, action: bias, value: -0.05, duration: 0.5}
  - {time: 2.005, variable: motor_time_constant, action: ramp, value: 0.2, duration: 0.5}
"""
COLUMNS = ["robot.drive_gain_left", "robot.motor_time_constant", "robot.u_right", "controller.u_right", "robot.x"]


@pytest.fixture
def faults(tmp_path):
    path = tmp_path / "faults.yaml"
    path.write_text(FAULTS)
    return path


def test_simulate_applies_each_event_at_its_point_as_the_cli_does(faults, tmp_path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = tunnel_cosim.simulate(KEYPOINTS, stop_time=3.0, columns=COLUMNS, scenario=faults)
    row = {round(t, 6): k for k, t in enumerate(result["time"])}
    at = lambda t, name: result[name][row[t]]
    assert at(1.0, "robot.drive_gain_left") == 1.0 and at(1.01, "robot.drive_gain_left") == 0.7
    assert at(1.5, "robot.u_right") == at(1.49, "controller.u_right")
    assert at(1.51, "robot.u_right") == pytest.approx(at(1.5, "controller.u_right") - 0.05, abs=1e-15)
    assert at(2.01, "robot.u_right") == at(2.0, "controller.u_right")
    assert at(2.01, "robot.motor_time_constant") == 0.1
    assert at(2.02, "robot.motor_time_constant") == 0.1  # set at the point 2.01: the ramp starts there
    assert at(2.03, "robot.motor_time_constant") == pytest.approx(0.1 + 0.1 * 0.01 / 0.5, abs=1e-12)
    assert at(3.0, "robot.motor_time_constant") == pytest.approx(0.2, abs=1e-15)
    notes = [str(w.message) for w in caught if issubclass(w.category, tunnel_cosim.SimulationWarning)]
    assert any("applied at the next one, t = 2.01 s" in n for n in notes), notes

    out = tmp_path / "cli.csv"
    done = subprocess.run([str(cosim_binary()), "simulate", str(KEYPOINTS), "--stop-time", "3", "--columns",
                           ",".join(COLUMNS), "--scenario", str(faults), "--output", str(out), "--quiet"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = list(csv.reader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    for j, name in enumerate(rows[0]):
        assert [float(r[j]) for r in rows[1:]] == list(result[name]), name


def test_a_broken_scenario_raises_broken_input_with_the_clis_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("events: [{time: 1, model: robot, variable: track_gauge, action: override, value: 0.6}]")
    with pytest.raises(tunnel_cosim.BrokenInput, match="fixed parameter cannot change"):
        tunnel_cosim.simulate(KEYPOINTS, stop_time=1.0, scenario=bad)
    with pytest.raises(tunnel_cosim.FileError, match="missing.yaml"):
        tunnel_cosim.simulate(KEYPOINTS, stop_time=1.0, scenario=tmp_path / "missing.yaml")


def test_sweep_runs_every_parameter_set_under_the_scenario(faults):
    frame = tunnel_cosim.sweep(KEYPOINTS, [{"controller.fnn_enabled": True}, {"controller.fnn_enabled": False}],
                               stop_time=2.0, columns=COLUMNS, scenario=faults)
    assert list(frame["status"]) == ["ok", "ok"], list(frame["status"])
    assert list(frame["robot.drive_gain_left"]) == [0.7, 0.7]
    with pytest.warns(tunnel_cosim.SimulationWarning, match="event 3 .* never applied"):
        alone = tunnel_cosim.simulate(KEYPOINTS, stop_time=2.0, columns=COLUMNS, scenario=faults,
                                      parameters={"controller.fnn_enabled": False})
    assert "never applied" in frame["warnings"][1]
    assert frame["robot.x"][1] == alone["robot.x"][-1]
