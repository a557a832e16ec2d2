"""The C side of the master-overhead bench (issue 15): builds the C test FMUs VanDerPol
and Feedthrough (tests/c-fmus, with the tests' own builder), a system of the two
(vdp.x0, vdp.x1 -> ft.real_continuous_in, ft.real_discrete_in) as vdp_ft.ssd beside
them, and the bare C loop tools/c_loop/c_loop.c, then times the loop. Writes `key
value...` lines for benches/cosim (--c-loop FILE), which times our master on the same
system in the same bench run.

    python tools/bench_c_loop.py OUT.txt [--steps 15000] [--step 0.01] [--repetitions 5]
"""
import argparse
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from c_fmus import build, compiler  # noqa: E402

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="vdp_ft"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="vdp_ft">
    <ssd:Elements>
      <ssd:Component name="vdp" type="application/x-fmu-sharedlibrary" source="VanDerPol.fmu"/>
      <ssd:Component name="ft" type="application/x-fmu-sharedlibrary" source="Feedthrough.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="vdp" startConnector="x0" endElement="ft" endConnector="real_continuous_in"/>
      <ssd:Connection startElement="vdp" startConnector="x1" endElement="ft" endConnector="real_discrete_in"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--steps", type=int, default=15000)
    parser.add_argument("--step", type=float, default=0.01)
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    folder = out.parent / "c_loop"
    folder.mkdir(parents=True, exist_ok=True)
    for model in ("VanDerPol", "Feedthrough"):
        build(model, folder)
    (folder / "vdp_ft.ssd").write_text(SSD)
    loop = folder / "c_loop"
    subprocess.run([compiler(), "-std=c99", "-O2", "-o", str(loop), str(ROOT / "tools" / "c_loop" / "c_loop.c"), "-ldl"], check=True)
    libraries = [str(folder / f"{m}.build" / f"{m}.so") for m in ("VanDerPol", "Feedthrough")]
    done = subprocess.run([str(loop), *libraries, str(args.steps), str(args.step), str(args.repetitions)],
                          capture_output=True, text=True, check=True)
    out.write_text(f"system {folder / 'vdp_ft.ssd'}\nsteps {args.steps}\nstep {args.step}\nruns {done.stdout.strip()}\n")
    print(f"C loop: {done.stdout.strip()} s for {args.steps} steps")


if __name__ == "__main__":
    main()
