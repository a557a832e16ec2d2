"""One libcosim scenario file in libcosim (libcosimpy's `load_scenario`) and in our master
(`simulate --scenario`), on our straight system (issue 22): the same answer.

The file uses libcosim's format and nothing of ours (defaults, override, bias, reset,
`end`): an override of a tunable parameter of the robot, a bias on the controller's
command into the robot and on the sensors' heading input (connected inputs), a reset, a
second parameter override, everything released at `end`. After every one of 4,000 steps
the robot's pose, the controller's commands and the two parameters equal our master's
within 1e-9 (they agree bit for bit), and the scenario changed the run (without it the
path differs by more than a millimetre, a million times the tolerance), so the
comparison cannot pass by ignoring the file.

tools/toolchain installs libcosimpy (tests/python/requirements-peers.txt); where that
failed, the test is skipped with the reason it gave, as test_peers.py is.
"""
import json
import pathlib

from conftest import ROOT, peers_or_skip
from test_peers import _largest_difference, _ours, _peer

SCENARIO = pathlib.Path(__file__).parent / "scenario_files" / "libcosim_straight.json"
RECORD = ["robot.x", "robot.y", "robot.theta", "controller.u_left", "controller.u_right",
          "robot.drive_gain_left", "robot.motor_time_constant"]


def test_a_libcosim_scenario_gives_libcosims_answer_in_our_master(tmp_path):
    peers_or_skip()
    text = SCENARIO.read_text()
    assert "ramp" not in text and "duration" not in text, "the file is libcosim's format only"
    assert json.loads(text)["end"] == 30.0
    ssp = ROOT / "scenarios" / "straight.ssp"
    theirs, printed = _peer("libcosim", ssp, tmp_path, 40.0, RECORD, scenario=SCENARIO)
    ours = _ours(ssp, tmp_path, 40.0, RECORD, scenario=SCENARIO)
    worst = _largest_difference(ours, theirs["series"])
    assert worst <= 1e-9, f"libcosim and ours with {SCENARIO.name}: largest difference {worst} over 40 s\n{printed}"
    # The events happened in both: the gain overridden from the step at 5 s (libcosim's
    # series starts after the first step), released at end, 30 s.
    gain = theirs["series"]["robot.drive_gain_left"]
    assert (gain[499], gain[500], gain[2999], gain[3000]) == (1.0, 0.7, 0.7, 1.0), (gain[498:502], gain[2998:3002])
    plain = _ours(ssp, tmp_path, 40.0, ["robot.x", "robot.y"])
    moved = max(abs(a - b) for name in plain for a, b in zip(plain[name], ours[name]))
    assert moved > 1e-3, f"the scenario changed the run by only {moved} m"
