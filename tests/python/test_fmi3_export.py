"""The FMI 3.0 FMUs (dist/fmi3/<Model>.fmu) in fmpy: each validates with 0 problems, and
fmpy's simulate_fmu of each gives the same outputs, bit for bit, as its FMI 2.0 twin
dist/<Model>.fmu with the same inputs, start values and step (the choices at their last
item and every input a sine, so every model's outputs move). The list of FMUs is
dist/*.fmu (fmu-pack's registry wrote it); every one must have its FMI 3.0 twin."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import DIST

FMI3 = DIST / "fmi3"
STEP = 0.01
STOP = 5.0


def _twins():
    fmus = sorted(DIST.glob("*.fmu"))
    if not fmus:
        pytest.fail(f"no FMU in {DIST}: run `cargo run --release -p fmu-pack` (tools/test does)")
    return [(f, FMI3 / f.name) for f in fmus]


TWINS = _twins() if DIST.is_dir() else []


def test_every_fmi2_fmu_has_an_fmi3_twin_and_nothing_else_is_in_dist_fmi3():
    twins = _twins()
    for fmi2, fmi3 in twins:
        assert fmi3.is_file(), f"{fmi2.name} has no FMI 3.0 twin {fmi3}"
    assert sorted(p.name for p in FMI3.glob("*.fmu")) == sorted(f.name for f, _ in twins)


@pytest.mark.parametrize("fmu", [t[1] for t in TWINS], ids=lambda p: p.stem)
def test_fmi3_fmu_validates_with_no_problems(fmu):
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is None
    problems = validate_fmu(str(fmu))
    assert problems == [], f"{fmu.name}: {problems}"


def _inputs(md):
    """A varying signal for every Float64/Real input, one sample per step, within each
    input's range (a clamped input would also be equal, but says less)."""
    names = [v.name for v in md.modelVariables
             if v.causality == "input" and v.type in ("Real", "Float64")]
    t = np.arange(0.0, STOP + STEP / 2, STEP)
    signal = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    signal["time"] = t
    for k, name in enumerate(names):
        v = next(v for v in md.modelVariables if v.name == name)
        lo = float(v.min) if v.min is not None else -1.0
        hi = float(v.max) if v.max is not None else 1.0
        lo, hi = max(lo, -1.0), min(hi, 1.0)
        mid, amp = (lo + hi) / 2, (hi - lo) / 4
        signal[name] = mid + amp * np.sin(0.7 * t + k)
    return signal


def _choices(md):
    """Every choice parameter (an Integer from 1) at its last item, so Terrain's
    interference is continuous and the controller follows the keypoints route."""
    return {v.name: int(v.max) for v in md.modelVariables
            if v.causality == "parameter" and v.type == "Integer" and v.min == "1" and v.max is not None}


def _outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


@pytest.mark.parametrize("twin", TWINS, ids=lambda t: t[0].stem)
def test_fmi3_simulation_equals_the_fmi2_twin_bit_for_bit(twin):
    fmi2, fmi3 = twin
    md2, md3 = read_model_description(str(fmi2)), read_model_description(str(fmi3))
    assert _outputs(md2) == _outputs(md3)
    signal = _inputs(md2)
    results = [
        simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=STOP, step_size=STEP,
                     output_interval=STEP, input=signal, output=_outputs(md2),
                     start_values=_choices(md2))
        for path in (fmi2, fmi3)
    ]
    a, b = results
    assert len(a) == len(b) == round(STOP / STEP) + 1
    assert np.array_equal(a["time"], b["time"])
    moved = 0
    for name in _outputs(md2):
        x, y = np.asarray(a[name], dtype=np.float64), np.asarray(b[name], dtype=np.float64)
        differ = np.flatnonzero(x.view(np.uint64) != y.view(np.uint64))
        assert differ.size == 0, (
            f"{fmi2.stem}.{name}: first differs at t = {a['time'][differ[0]]}: "
            f"{x[differ[0]]!r} (2.0) != {y[differ[0]]!r} (3.0)")
        moved += int(np.any(x != x[0]))
    assert moved > 0, f"{fmi2.stem}: no output changed in {STOP} s; the comparison says nothing"
