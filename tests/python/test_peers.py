"""Our FMUs and our shipped systems in two other SSP masters, libcosim (libcosimpy) and
Ecos (ecospy), compared with our master (issue 19).

Each shipped .ssp runs unchanged in the peer (load, step, read; Ecos is told the
parameter set by name, its own way to pick one): every component-level binding is read
back from the peer after initialization, and the robot's pose and the controller's
commands after every one of 6,000 steps equal our master's within 1e-9 (they agree bit
for bit). Each FMU alone, in a system of one, runs 10 s at 10 ms in both peers with the
outputs of our master's run of the same FMU.

tools/toolchain installs the peers (tests/python/requirements-peers.txt and Debian's
libtbb12); where that failed, these tests are skipped with the reason it gave.
"""
import csv
import json
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import read_model_description

from conftest import DIST, ROOT, cosim_binary, fmu_path, peers_or_skip

PEERS = ["libcosim", "ecos"]
STEP = 0.01
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
MODELS = ["TrackedRobot", "FnnPidController", "Terrain", "Sensors"]


def _peer(peer, ssp, tmp_path, stop, record, read=(), parameter_set=None, scenario=None):
    out = tmp_path / f"{peer}-{pathlib.Path(ssp).stem}.json"
    args = [sys.executable, str(ROOT / "tools" / "peer_masters.py"), peer, str(ssp),
            "--stop", repr(stop), "--step", repr(STEP), "--record", ",".join(record),
            "--read", ",".join(read), "--out", str(out)]
    if parameter_set:
        args += ["--parameter-set", parameter_set]
    if scenario:
        args += ["--scenario", str(scenario)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{peer} on {ssp}: exit {r.returncode}\n{r.stdout[-2000:]}{r.stderr[-3000:]}"
    return json.loads(out.read_text()), r.stdout + r.stderr


def _ours(system, tmp_path, stop, columns, scenario=None):
    out = tmp_path / f"ours-{pathlib.Path(system).stem}{'-scenario' if scenario else ''}.csv"
    extra = ["--scenario", str(scenario)] if scenario else []
    r = subprocess.run([str(cosim_binary()), "simulate", str(system), "--stop-time", repr(stop),
                        "--step", repr(STEP), "--columns", ",".join(columns), "--output", str(out), *extra],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    header = rows[0]
    return {name: [float(row[header.index(name)]) for row in rows[1:]] for name in columns}


def _component_bindings(ssp):
    """(component.variable, type, value) of every component-level binding, and the set
    names."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    bindings, sets = [], set()
    for component in root.iter(SSD + "Component"):
        for pset in component.iter(SSV + "ParameterSet"):
            sets.add(pset.get("name"))
            for p in pset.iter(SSV + "Parameter"):
                value = next(iter(p))
                bindings.append((f"{component.get('name')}.{p.get('name')}", value.tag[len(SSV):], value.get("value")))
    return bindings, sets


def _typed(kind, text):
    return {"Real": float, "Integer": int, "Boolean": lambda t: t in ("true", "1")}[kind](text)


def _largest_difference(ours, theirs):
    worst = 0.0
    for name, series in theirs.items():
        assert len(series) == len(ours[name]) - 1, name
        worst = max(worst, max(abs(a - b) for a, b in zip(ours[name][1:], series)))
    return worst


@pytest.mark.parametrize("peer", PEERS)
@pytest.mark.parametrize("system", ["straight", "curve", "keypoints"])
def test_shipped_system_runs_unchanged_with_our_answer(peer, system, tmp_path):
    peers_or_skip()
    ssp = ROOT / "scenarios" / f"{system}.ssp"
    bindings, sets = _component_bindings(ssp)
    assert bindings and sets == {system}, "every component binds in one set named after the system"
    assert all(kind in ("Real", "Integer", "Boolean") for _, kind, _ in bindings), bindings
    record = ["robot.x", "robot.y", "robot.theta", "controller.u_left", "controller.u_right"]
    theirs, printed = _peer(peer, ssp, tmp_path, 60.0, record, [name for name, _, _ in bindings],
                            parameter_set=system)
    for name, kind, text in bindings:
        assert theirs["after_init"][name] == _typed(kind, text), f"{peer} did not apply {name}: {printed}"
    ours = _ours(ssp, tmp_path, 60.0, record)
    worst = _largest_difference(ours, theirs["series"])
    assert worst <= 1e-9, f"{peer} on {system}: largest difference {worst} over 60 s"
    assert "Enumeration variable type not supported" not in printed, printed


def _system_of_one(model, folder):
    """An .ssp holding one FMU and no connection, for a peer to run the FMU alone."""
    md = read_model_description(fmu_path(model))
    connectors = "".join(
        f'<ssd:Connector name="{v.name}" kind="{v.causality}"><ssc:{v.type}/></ssd:Connector>'
        for v in md.modelVariables if v.causality in ("input", "output"))
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="{model}"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="{model}"><ssd:Elements>
    <ssd:Component name="alone" type="application/x-fmu-sharedlibrary" source="resources/{model}.fmu">
      <ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
  </ssd:Elements></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="10"><ssd:Annotations>
    <ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{STEP}"/></osp:Algorithm></ssc:Annotation>
  </ssd:Annotations></ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""
    ssp = folder / f"{model}.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(DIST / f"{model}.fmu", f"resources/{model}.fmu")
    outputs = [f"alone.{v.name}" for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return ssp, outputs


@pytest.mark.parametrize("peer", PEERS)
@pytest.mark.parametrize("model", MODELS)
def test_each_fmu_alone_runs_ten_seconds(peer, model, tmp_path):
    peers_or_skip()
    ssp, outputs = _system_of_one(model, tmp_path)
    theirs, printed = _peer(peer, ssp, tmp_path, 10.0, outputs)
    assert theirs["finite"], printed
    worst = _largest_difference(_ours(ssp, tmp_path, 10.0, outputs), theirs["series"])
    assert worst <= 1e-9, f"{peer}, {model} alone: largest difference {worst} over 10 s"
