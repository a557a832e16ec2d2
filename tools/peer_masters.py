"""Runs an .ssp in another SSP master, libcosim (libcosimpy) or Ecos (ecospy), and writes
what it computed as JSON: the recorded variables after every communication step, the
values of chosen variables after initialization, and what the peer printed.

usage: peer_masters.py {libcosim,ecos} SYSTEM.ssp --stop S --step H
                       --record comp.var,... [--read comp.var,...] [--parameter-set NAME]
                       [--scenario FILE] --out OUT.json

Each run is its own process: libcosim aborts the process on some inputs (an
ssv:Enumeration binding: "Internal error", std::terminate), and the two wheels bundle
their own native libraries. Only load, step and read are used, and Ecos's own way to
pick a parameter set (init(parameter_set=...)); libcosim applies the first set of each
component by itself. tests/python/test_peers.py compares the result with our master.

libcosim counts time in integer nanoseconds (step_size=10_000_000 for 10 ms); its first
step also initializes, so the values read "after initialization" are read after that
first step (a parameter does not change in a step). Ecos initializes in init(), and its
values after init() are those of t0.

`--scenario FILE` (libcosim only): a libcosim scenario file, loaded with libcosimpy's
scenario manager (`load_scenario`) before the first step, so its times count from t0.
"""
import argparse
import json
import math
import sys

NS = 1_000_000_000


def split(names):
    return [tuple(n.split(".", 1)) for n in names.split(",") if n] if names else []


def run_libcosim(ssp, stop, step, record, read, scenario=None):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * NS)))
    if scenario is not None:
        manager = CosimManipulator.create_scenario_manager()
        if not ex.add_manipulator(manager) or not ex.load_scenario(manager, str(scenario)):
            raise SystemExit(f"libcosim: cannot load the scenario {scenario}")
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    getters = {
        CosimVariableType.REAL: observer.last_real_values,
        CosimVariableType.INTEGER: observer.last_integer_values,
        CosimVariableType.BOOLEAN: observer.last_boolean_values,
        CosimVariableType.STRING: observer.last_string_values,
    }

    def locate(component, variable):
        index = ex.slave_index_from_instance_name(component)
        if index is None:
            raise SystemExit(f"libcosim: no component {component!r}")
        for v in ex.slave_variables(index):
            if v.name.decode() == variable:
                return index, v.reference, getters[CosimVariableType(v.type)]
        raise SystemExit(f"libcosim: {component} has no variable {variable!r} (it drops Enumeration variables)")

    def value(where):
        index, vr, get = where
        x = get(index, [vr])[0]
        return x.decode() if isinstance(x, bytes) else x

    recorded = [locate(*n) for n in record]
    looked_up = [locate(*n) for n in read]
    series = [[] for _ in record]
    after_init = None
    for _ in range(int(round(stop / step))):
        if not ex.step():
            raise SystemExit(f"libcosim: the step to t = {ex.status().current_time / NS} failed")
        if after_init is None:
            after_init = [value(w) for w in looked_up]
        for s, w in zip(series, recorded):
            s.append(value(w))
    return series, after_init or []


def run_ecos(ssp, stop, step, record, read, parameter_set):
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("warn")
    with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
        if not sim.init(parameter_set=parameter_set):
            raise SystemExit(f"ecos: init failed: {EcosLib.get_last_error()}")

        def value(component, variable):
            name = f"{component}::{variable}"
            for get in (sim.get_real, sim.get_integer, sim.get_bool, sim.get_string):
                try:
                    return get(name)
                except Exception:
                    continue
            raise SystemExit(f"ecos: no variable {name}")

        after_init = [value(*n) for n in read]
        series = [[] for _ in record]
        for _ in range(int(round(stop / step))):
            sim.step(1)
            for s, n in zip(series, record):
                s.append(value(*n))
        sim.terminate()
    return series, after_init


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("peer", choices=["libcosim", "ecos"])
    ap.add_argument("ssp")
    ap.add_argument("--stop", type=float, required=True)
    ap.add_argument("--step", type=float, required=True)
    ap.add_argument("--record", required=True, help="comp.var,... read after every step")
    ap.add_argument("--read", default="", help="comp.var,... read after initialization")
    ap.add_argument("--parameter-set", default=None, help="Ecos: the parameter set to apply")
    ap.add_argument("--scenario", default=None, help="libcosim: a scenario file, loaded before the first step")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    record, read = split(a.record), split(a.read)
    if a.peer == "libcosim":
        series, after_init = run_libcosim(a.ssp, a.stop, a.step, record, read, a.scenario)
    elif a.scenario is not None:
        ap.error("--scenario is for libcosim only")
    else:
        series, after_init = run_ecos(a.ssp, a.stop, a.step, record, read, a.parameter_set)
    finite = all(math.isfinite(x) for s in series for x in s if isinstance(x, float))
    with open(a.out, "w") as f:
        json.dump({
            "series": {".".join(n): s for n, s in zip(record, series)},
            "after_init": {".".join(n): v for n, v in zip(read, after_init)},
            "finite": finite,
        }, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
