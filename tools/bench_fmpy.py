"""The fmpy side of the benchmark (issue 6 item 3), run by tools/bench: the paper's three
FMUs driven from Python, timed the way benches/cosim times our master (setup untimed,
the stepping loop timed, repetitions), written as text lines for the Rust bench to print
next to its own figures.

1. `loop`: an FMU2Slave per component of scenarios/keypoints.ssp, the SSD's parameter
   bindings set, and the same fixed-step Jacobi our master uses: initial outputs
   propagated in initialization mode, then per step
   one fmi2SetReal per FMU of its inputs, three fmi2DoStep, one fmi2GetReal per FMU of
   its connected outputs. That is less than our master does (it reads every output each
   step to record it), so the ratio is on fmpy's side. The final values go into the JSON
   so the Rust bench can check that both runs computed the same thing (they agree bit for
   bit).
2. `simulate_ssp`: fmpy.ssp.simulation.simulate_ssp on scenarios/straight.ssp with the
   bindings passed as its parameter_set, as
   tests/python/test_master.py does; our master runs it with zero initial connectors.

usage: bench_fmpy.py OUT.txt [--stop-loop S] [--stop-ssp S] [--step H] [--repetitions N]
"""
import argparse
import pathlib
import shutil
import statistics
import sys
import tempfile
import time
import zipfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd

from fmpy_ssp import bindings, enum_value, ssp_parameter_set

ROOT = pathlib.Path(__file__).resolve().parents[1]


class Loop:
    """The three FMUs of an .ssp as FMU2Slaves, instantiated and initialized."""

    def __init__(self, ssp, stop):
        self.tmp = tempfile.mkdtemp(prefix="bench-fmpy-")
        with zipfile.ZipFile(ssp) as z:
            z.extractall(self.tmp)
        ssd = read_ssd(str(ssp))
        self.names = [c.name for c in ssd.system.elements]
        self.slaves, self.vars, self.mds = {}, {}, {}
        for c in ssd.system.elements:
            fmu = str(pathlib.Path(self.tmp) / c.source)
            md = read_model_description(fmu)
            unzipdir = extract(fmu, unzipdir=str(pathlib.Path(self.tmp) / c.name))
            s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=c.name)
            s.instantiate()
            s.setupExperiment(startTime=0.0, stopTime=stop)
            self.slaves[c.name], self.mds[c.name] = s, md
            self.vars[c.name] = {v.name: v for v in md.modelVariables}
        for p in bindings(ssd):
            s, v = self.slaves[p.component], self.vars[p.component][p.name]
            vr = [v.valueReference]
            if p.type == "Real":
                s.setReal(vr, [float(p.value)])
            elif p.type == "Integer":
                s.setInteger(vr, [int(p.value)])
            elif p.type == "Enumeration":
                s.setInteger(vr, [enum_value(self.mds[component], v, p.value)])
            elif p.type == "Boolean":
                s.setBoolean(vr, [p.value in ("true", "1", True)])
            elif p.type == "String":
                s.setString(vr, [p.value])
            else:
                raise ValueError(f"binding {p.name} of type {p.type}")
        for s in self.slaves.values():
            s.enterInitializationMode()
        # Per component: input vrs, and for each input where its value comes from.
        outputs = {n: [] for n in self.names}
        self.inputs = {n: [] for n in self.names}
        for c in ssd.system.connections:
            out_vr = self.vars[c.startElement][c.startConnector].valueReference
            if out_vr not in outputs[c.startElement]:
                outputs[c.startElement].append(out_vr)
            self.inputs[c.endElement].append(
                (self.vars[c.endElement][c.endConnector].valueReference, c.startElement, outputs[c.startElement].index(out_vr)))
        self.outputs = outputs
        # Initial values in initialization mode, as our master, libcosim and Ecos settle
        # them: sweeps of every connection, one per component, settle the longest chain.
        for _ in self.names:
            self.values = {n: self.slaves[n].getReal(outputs[n]) for n in self.names}
            self._set_inputs()
        for s in self.slaves.values():
            s.exitInitializationMode()
        self.values = {n: self.slaves[n].getReal(outputs[n]) for n in self.names}

    def _set_inputs(self):
        for n in self.names:
            vrs = [vr for vr, _, _ in self.inputs[n]]
            self.slaves[n].setReal(vrs, [self.values[src][i] for _, src, i in self.inputs[n]])

    def run(self, stop, step):
        steps = round(stop / step)
        slaves, names, outputs, values = self.slaves, self.names, self.outputs, self.values
        plan = [(slaves[n], [vr for vr, _, _ in self.inputs[n]], [(src, i) for _, src, i in self.inputs[n]]) for n in names]
        for k in range(steps):
            for s, vrs, sources in plan:
                s.setReal(vrs, [values[src][i] for src, i in sources])
            t = k * step
            for n in names:
                slaves[n].doStep(currentCommunicationPoint=t, communicationStepSize=step)
            for n in names:
                values[n] = slaves[n].getReal(outputs[n])

    def final(self):
        """component.variable → final value of every connected output."""
        out = {}
        for n in self.names:
            by_vr = {v.valueReference: v.name for v in self.vars[n].values() if v.causality == "output" and v.type == "Real"}
            for vr, x in zip(self.outputs[n], self.values[n]):
                out[f"{n}.{by_vr[vr]}"] = x
        return out

    def close(self):
        for s in self.slaves.values():
            s.terminate()
            s.freeInstance()
        shutil.rmtree(self.tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--stop-loop", type=float, default=60.0)
    ap.add_argument("--stop-ssp", type=float, default=20.0)
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--repetitions", type=int, default=3)
    a = ap.parse_args()
    keypoints, straight = ROOT / "scenarios" / "keypoints.ssp", ROOT / "scenarios" / "straight.ssp"

    loop_runs, final = [], None
    for _ in range(a.repetitions):
        loop = Loop(keypoints, a.stop_loop)
        t0 = time.perf_counter()
        loop.run(a.stop_loop, a.step)
        loop_runs.append(time.perf_counter() - t0)
        final = loop.final()
        loop.close()
    print(f"fmpy FMU2Slave loop, keypoints, {a.stop_loop} s at {a.step} s: {statistics.median(loop_runs):.3f} s", file=sys.stderr)

    pset = ssp_parameter_set(straight)
    ssp_runs = []
    for _ in range(a.repetitions):
        t0 = time.perf_counter()
        simulate_ssp(str(straight), stop_time=a.stop_ssp, step_size=a.step, parameter_set=pset)
        ssp_runs.append(time.perf_counter() - t0)
    print(f"fmpy simulate_ssp, straight, {a.stop_ssp} s at {a.step} s: {statistics.median(ssp_runs):.3f} s", file=sys.stderr)

    import fmpy
    # One "key value..." per line: the Rust bench reads it without a JSON dependency;
    # repr() of a float round-trips exactly.
    lines = [
        f"fmpy {fmpy.__version__}",
        f"python {sys.version.split()[0]}",
        f"step {a.step!r}",
        f"loop.scenario keypoints",
        f"loop.stop {a.stop_loop!r}",
        "loop.runs " + " ".join(map(repr, loop_runs)),
        # simulate_ssp offers no way to time its stepping alone: its figure includes its
        # own setup (extraction, instantiation), and the Rust side times Simulation::new
        # plus run for this row.
        f"ssp.scenario straight",
        f"ssp.stop {a.stop_ssp!r}",
        "ssp.runs " + " ".join(map(repr, ssp_runs)),
    ]
    lines += [f"final {name} {x!r}" for name, x in final.items()]
    pathlib.Path(a.out).write_text("\n".join(lines) + "\n")

if __name__ == "__main__":
    main()
