#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (fuzz/seeds/TARGET/) from the repository's own
files: our modelDescription.xml files and the C test FMUs', the shipped .ssd systems,
small FMU and SSP archives built here, request streams of the isolation protocol and
FMI call programs for the fmi_* targets. Deterministic: running it again gives the same
files (named by their content's SHA-1, so equal seeds are one file).

    python3 fuzz/make_seeds.py      # from anywhere; rewrites fuzz/seeds/
"""

import hashlib
import io
import shutil
import struct
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SEEDS = ROOT / "fuzz" / "seeds"


def put(target, data):
    folder = SEEDS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / hashlib.sha1(data).hexdigest()).write_bytes(data)


# A small FMI 2.0 co-simulation description with one variable of each type, and its
# FMI 3.0 counterpart: the archives' modelDescription.xml and extra description seeds.
SMALL2 = b"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Small" guid="{0}" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Small" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Mode"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="parameter" variability="fixed"><Integer start="2" min="0" max="9"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="0" causality="parameter" variability="tunable"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="0" causality="parameter" variability="fixed"><String start="t"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1" dependencies="2" dependenciesKind="dependent"/></Outputs><InitialUnknowns><Unknown index="1" dependencies=""/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"""

SMALL3 = b"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Small" instantiationToken="{0}">
  <CoSimulation modelIdentifier="Small" canHandleVariableCommunicationStepSize="true" hasEventMode="false"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="u" valueReference="2" causality="input" variability="continuous" start="1"/>
    <Int32 name="n" valueReference="3" causality="parameter" variability="fixed" start="2"/>
    <UInt8 name="k" valueReference="4" causality="parameter" variability="fixed" start="7"/>
    <Boolean name="on" valueReference="5" causality="parameter" variability="tunable" start="true"/>
    <String name="s" valueReference="6" causality="parameter" variability="fixed"><Start value="t"/></String>
    <Binary name="b" valueReference="7" causality="parameter" variability="fixed"><Start value="0a0B"/></Binary>
  </ModelVariables>
  <ModelStructure><Output valueReference="1" dependencies="2"/><InitialUnknown valueReference="1" dependencies=""/></ModelStructure>
</fmiModelDescription>
"""


def descriptions():
    files = sorted((ROOT / "modelDescription").glob("**/*.xml"))
    files += sorted((ROOT / "tests" / "c-fmus").glob("**/modelDescription.xml"))
    for f in files:
        put("model_description", f.read_bytes())
    put("model_description", SMALL2)
    put("model_description", SMALL3)


SSV = b"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p">
  <ssv:Parameters>
    <ssv:Parameter name="a.n"><ssv:Integer value="3"/></ssv:Parameter>
    <ssv:Parameter name="a.u"><ssv:Real value="0.5" unit="m"/></ssv:Parameter>
    <ssv:Parameter name="a.on"><ssv:Boolean value="false"/></ssv:Parameter>
    <ssv:Parameter name="a.s"><ssv:String value="v"/></ssv:Parameter>
    <ssv:Parameter name="a.mode"><ssv:Enumeration value="b"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""

SMALL_SSD = b"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="small"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="small">
    <ssd:Elements>
      <ssd:Component name="a" type="application/x-fmu-sharedlibrary" source="a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real unit="m"/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="b" source="resources/Terrain.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="x" endElement="a" endConnector="u">
        <ssc:LinearTransformation factor="2" offset="1"/>
      </ssd:Connection>
    </ssd:Connections>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="p.ssv"/>
    </ssd:ParameterBindings>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2">
    <ssd:Annotations>
      <ssc:Annotation type="org.tunnel-cosim.master"><FixedStepMaster stepSize="0.01" algorithm="gauss-seidel"/></ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def systems():
    for f in sorted((ROOT / "scenarios").glob("*.ssd")):
        put("system_description", f.read_bytes())
    put("system_description", SMALL_SSD + b"\0" + SSV + b"\0a.n=4")
    put("system_description", SMALL_SSD + b"\0" + SSV + b"\0b.interference=continuous")


def zipped(entries, method=zipfile.ZIP_DEFLATED):
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", method) as z:
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=(2024, 1, 1, 0, 0, 0))
            info.compress_type = method
            z.writestr(info, data)
    return out.getvalue()


def archives():
    md2 = SMALL2.replace(b"{0}", b"{8c4e810f-3df3-4a00-8276-176fa3c9f000}")
    md3 = SMALL3.replace(b"{0}", b"{8c4e810f-3df3-4a00-8276-176fa3c9f003}")
    fmu2 = zipped([("modelDescription.xml", md2), ("binaries/linux64/Small.so", b"\x7fELF"),
                   ("binaries/win64/Small.dll", b"MZ"), ("resources/data.txt", b"1 2 3\n")])
    fmu3 = zipped([("modelDescription.xml", md3), ("binaries/x86_64-linux/Small.so", b"\x7fELF")],
                  zipfile.ZIP_STORED)
    put("archive", fmu2)
    put("archive", fmu3)
    ssd = SMALL_SSD.replace(b'source="a.fmu"', b'source="resources/a.fmu"').replace(
        b'source="resources/Terrain.fmu"', b'source="resources/b.fmu"')
    put("archive", zipped([("SystemStructure.ssd", ssd), ("resources/a.fmu", fmu2),
                           ("resources/b.fmu", fmu3), ("p.ssv", SSV)]))


def varint(n):
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def text(s):
    b = s.encode()
    return varint(len(b)) + b


def f64(x):
    return struct.pack("<d", x)


def frame(body):
    return struct.pack("<I", len(body)) + body


def u32s(values):
    return varint(len(values)) + b"".join(varint(v) for v in values)


# The protocol's Request variants, in declaration order (crates/master/src/fmi2/isolated).
(INSTANTIATE, SET_DEBUG_LOGGING, SETUP_EXPERIMENT, ENTER_INIT, EXIT_INIT, TERMINATE, RESET,
 GET_REAL, GET_INTEGER, GET_BOOLEAN, GET_STRING, SET_REAL, SET_INTEGER, SET_BOOLEAN,
 SET_STRING, DO_STEP, GET_REAL_STATUS, GET_BOOLEAN_STATUS, FREE_INSTANCE) = range(19)


def frames():
    # The target puts the TrackedRobot's GUID in place of this (same length).
    guid = "{00000000-0000-0000-0000-000000000000}"
    instantiate = frame(varint(INSTANTIATE) + text("robot") + text(guid) + b"\x00" + b"\x01")
    setup = frame(varint(SETUP_EXPERIMENT) + b"\x00" + f64(0.0) + b"\x01" + f64(10.0))
    start = instantiate + setup + frame(varint(ENTER_INIT)) + frame(varint(EXIT_INIT))
    steps = b""
    for k in range(3):
        steps += frame(varint(SET_REAL) + u32s([0, 1]) + varint(2) + f64(0.5) + f64(0.5))
        steps += frame(varint(DO_STEP) + f64(k * 0.01) + f64(0.01))
        steps += frame(varint(GET_REAL) + u32s(list(range(8))))
    end = frame(varint(TERMINATE)) + frame(varint(FREE_INSTANCE))
    put("isolation_frames", start + steps + end)
    put("isolation_frames", start + frame(varint(GET_INTEGER) + u32s([0, 1]))
        + frame(varint(GET_BOOLEAN) + u32s([0])) + frame(varint(GET_STRING) + u32s([0]))
        + frame(varint(SET_INTEGER) + u32s([0]) + varint(1) + varint(4))
        + frame(varint(SET_BOOLEAN) + u32s([0]) + varint(1) + b"\x01")
        + frame(varint(SET_STRING) + u32s([0]) + varint(1) + text("x"))
        + frame(varint(SET_DEBUG_LOGGING) + b"\x01" + varint(1) + text("logAll"))
        + frame(varint(GET_REAL_STATUS) + varint(2)) + frame(varint(GET_BOOLEAN_STATUS) + varint(3))
        + frame(varint(RESET)) + end)
    # Requests before any instance, and a cut frame.
    put("isolation_frames", setup + frame(varint(DO_STEP) + f64(0.0) + f64(0.01)) + instantiate[:9])


def calls():
    """Programs for tunnel_cosim_fuzz::calls::run: instantiate, set up, step, read.

    Each op byte: op % 16 = 0 instantiates (bit 0x10: FMI 3.0), 2.. are calls; the
    bytes after it are the call's arguments as calls.rs reads them."""
    happy2 = bytes([
        0x00, 0x01, 0x00,                      # instantiate FMI 2.0, right GUID, logger
        0x02, 0x00, 0x00, 0x01, 0x01, 0x0a,    # fmi2SetupExperiment
        0x03, 0x04,                            # enter, exit initialization
    ]) + bytes([0x0b, 0x01, 0x01, 0x00]) * 4 + bytes([  # fmi2DoStep at the model's time, 0.01
        0x07, 0x00, 0x03, 0x02, 0x00, 0x02, 0x04, 0x02, 0x03, 0x03,  # fmi2GetReal
        0x0c, 0x00, 0x0c, 0x03, 0x01, 0x03,    # FMU state: get, size and serialize
        0x05,                                  # terminate
    ])
    happy3 = bytes([
        0x10, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x01,  # instantiate FMI 3.0
        0x02, 0x00, 0x00, 0x01, 0x01, 0x0a,    # fmi3EnterInitializationMode
        0x04,                                  # exit
    ]) + bytes([0x0b, 0x01, 0x01, 0x00]) * 4 + bytes([
        0x07, 0x00, 0x03, 0x02, 0x00, 0x02, 0x04, 0x02, 0x03, 0x03, 0x03,
        0x0c, 0x00, 0x05,
    ])
    for target in ("fmi_robot", "fmi_controller", "fmi_terrain", "fmi_sensors"):
        put(target, happy2)
        put(target, happy3)
        put(target, happy2 + happy3)


def main():
    shutil.rmtree(SEEDS, ignore_errors=True)
    descriptions()
    systems()
    archives()
    frames()
    calls()
    for folder in sorted(SEEDS.iterdir()):
        files = list(folder.iterdir())
        print(f"{folder.name}: {len(files)} seeds, {sum(f.stat().st_size for f in files)} bytes")


if __name__ == "__main__":
    main()
