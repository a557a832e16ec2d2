"""An .ssd's own parameter bindings in the form fmpy's SSP master needs them.

`fmpy.ssp.simulation.simulate_ssp` ignores an .ssd's ParameterBindings, at system and at
component level (they must be passed as `parameter_set`, with names prefixed by the
component), reads enumerations with `int()` and Booleans with `value != 0.0`, and cannot
set Strings. Our shipped systems bind on each Component with the FMU's own names and
Real, Integer and Boolean values only (issue 19), which every other master applies.
Shared by tests/python/test_master.py, test_c_fmus.py and tools/bench_fmpy.py.
"""
import pathlib
import tempfile
import zipfile
from dataclasses import dataclass

from fmpy import read_model_description
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd


@dataclass
class Binding:
    component: str
    name: str
    type: str
    value: object


def bindings(ssd):
    """Every binding of the system, component-level first, then system-level (which SSP
    gives precedence, and names `component.variable`)."""
    for component in ssd.system.elements:
        for binding in component.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    yield Binding(component.name, p.name, p.type, p.value)
    for binding in ssd.system.parameterBindings:
        for pset in binding.parameterValues:
            for p in pset.parameters:
                component, name = p.name.split(".", 1)
                yield Binding(component, name, p.type, p.value)


def enum_value(md, variable, item):
    items = next(t for t in md.typeDefinitions if t.name == variable.declaredType.name).items
    return next(int(i.value) for i in items if i.name == item)


def ssp_parameter_set(ssp):
    """The bindings as simulate_ssp needs them (it ignores the SSD's own)."""
    ssd = read_ssd(str(ssp))
    with tempfile.TemporaryDirectory() as tmp:
        with zipfile.ZipFile(ssp) as z:
            z.extractall(tmp)
        mds = {c.name: read_model_description(str(pathlib.Path(tmp) / c.source)) for c in ssd.system.elements}
    parameters = []
    for p in bindings(ssd):
        md = mds[p.component]
        v = next(v for v in md.modelVariables if v.name == p.name)
        if p.type == "Enumeration":
            value = enum_value(md, v, p.value)
        elif p.type == "Boolean":
            value = 1.0 if p.value in ("true", "1", True) else 0.0
        elif p.type == "String":
            raise ValueError(f"simulate_ssp cannot set String {p.component}.{p.name}: use a scenario without one")
        else:
            value = p.value
        parameters.append(Parameter(name=f"{p.component}.{p.name}", type=p.type, value=value))
    return ParameterSet(parameters=parameters)
