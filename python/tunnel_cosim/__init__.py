"""tunnel_cosim: the tunnel-cosim FMI 2.0 / 3.0 co-simulation master, from Python.

The runs are the Rust master's own (the native module calls the library the CLI is built
on), so ``simulate`` gives the same numbers as ``tunnel-cosim simulate``, bit for bit.

- ``simulate(path, ...)`` runs an ``.fmu``, ``.ssp`` or ``.ssd`` and returns a numpy
  structured array, ``time`` first and a field per ``component.variable``: the layout of
  fmpy's ``simulate_fmu`` result, so ``fmpy.util.plot_result`` and
  ``pandas.DataFrame(result)`` work on it.
- ``sweep(path, runs, ...)`` runs many parameter sets as Dask tasks (``tunnel_cosim.sweep``
  needs the ``sweep`` extra: dask[distributed], pandas, pyarrow).

Errors raise ``BrokenInput``, ``SimulationFailed``, ``FileError`` or ``Stopped``, all
subclasses of ``Error``, with the message the CLI prints (its exit codes 3, 4, 5, 6); a
sweep in which every run failed raises ``SweepFailed`` (an ``Error`` too). Warnings the master reports (an FMU's logged
warnings, a component that ended the run early, a failing fmi2Terminate) are issued as
``SimulationWarning`` through Python's ``warnings`` module, never printed.
"""
import atexit as _atexit
import os
import warnings as _warnings

import numpy as _np

from . import _native
from ._native import BrokenInput, Error, FileError, SimulationFailed, Stopped

__all__ = ["simulate", "sweep", "clear_cache", "Error", "BrokenInput", "SimulationFailed", "FileError", "Stopped",
           "SweepFailed", "SimulationWarning"]


def clear_cache():
    """Drops the systems ``simulate(cache=True)`` keeps loaded between calls, and with them
    their unpacked files in the temporary folder. Called at interpreter exit (and by a
    sweep on each Dask worker when it closes); call it yourself to free the disk sooner."""
    _native.clear_cache()


# A Rust static is never dropped: without this, every process that simulated with the
# cache on would leave its unpacked systems in the temporary folder (issue 24).
_atexit.register(_native.at_exit)


class SimulationWarning(UserWarning):
    """A warning the master reported during a run (the line the CLI prints on stderr)."""


class SweepFailed(Error):
    """Every run of a sweep failed: the message names the first failure (its run, its
    parameters and its status); ``frame`` is the sweep's frame all the same, one row per
    run with its ``status``."""

    def __init__(self, message, frame):
        super().__init__(message)
        self.frame = frame


# The FMI type of a column as the numpy type fmpy's simulate_fmu gives it.
_DTYPES = {"Real": _np.float64, "Integer": _np.int32, "Boolean": _np.bool_}


def simulate(path, *, start_time=None, stop_time=None, step=None, algorithm=None, parameters=None,
             columns=None, output_interval=None, fmpy_compatible=False, log=False,
             timeout=None, max_steps=None, cache=True, end_after=None, isolate=False, isolate_together=False,
             call_timeout=None, scenario=None, step_control=False, tolerance=None, step_error=None, min_step=None, max_step=None,
             record_steps=False, sample_periods=None, loop_solver=None, loop_tolerance=None,
             loop_iterations=None, loop_relaxation=None):
    """Simulates an ``.fmu``, ``.ssp`` or ``.ssd`` with the master and returns its results.

    Every argument means what the CLI option of the same name means (``tunnel-cosim
    simulate --help``); ``None`` takes the system's own value, as the CLI does:

    - ``start_time``, ``stop_time``, ``step`` [s]: default the system's DefaultExperiment,
      its master annotation, else the FMUs' DefaultExperiment.
    - ``algorithm``: ``"jacobi"`` or ``"gauss-seidel"``; default the system's annotation,
      else Jacobi.
    - ``parameters``: ``{"component.variable": value}`` with bool, int, float or str values
      (enumerations by item name); they win over the system's bindings. A system of one FMU
      also takes bare variable names.
    - ``columns``: the ``component.variable`` fields to record; default every output.
    - ``output_interval``: record every this many seconds (a multiple of the step).
    - ``fmpy_compatible``: start every connection at 0, as fmpy's ``simulate_ssp`` does.
    - ``log``: the CLI's ``--log``: the FMUs' debug logging on, every message they log
      issued as a ``SimulationWarning`` (some FMUs, pythonfmu's, say why they failed only
      with it).
    - ``timeout`` [s]: the CLI's ``--timeout``; a run past it raises ``Stopped``. Ctrl-C
      stops the run at its next step and raises ``KeyboardInterrupt``.
    - ``max_steps``: the CLI's ``--max-steps``; a run of more communication steps is
      refused before it starts with ``BrokenInput``.
    - ``cache``: reuse the system and FMUs an earlier call in this process loaded, while
      the size and modification time of the system file and of every component's source
      are unchanged (loading is most of a short run); ``False`` loads afresh.
    - ``end_after``: ``(column, seconds)`` ends the run early, as a complete run, at the
      first recorded row at least ``seconds`` after the recorded ``column`` first read
      non-zero (and still does): the experiments end their runs with
      ``("controller.finished", 1.0)``. The rows up to there are those of the full run.
    - ``isolate``: the CLI's ``--isolate``: every FMU instance runs in a host process of
      its own, so an FMU that crashes, aborts, exits or hangs raises ``SimulationFailed``
      (naming the call and the signal) instead of taking Python down. The host is the
      ``tunnel-cosim`` executable (its ``fmu-host`` command): ``True`` takes the one named
      by the environment variable ``TUNNEL_COSIM_HOST``, else the one on ``PATH``; a path
      names it. ``isolate_together=True``: the CLI's ``--isolate=together``, the system's
      instances share one host process (apart from Python, not from each other; far
      fewer process hand-overs a step). ``call_timeout`` [s]: the CLI's
      ``--call-timeout``, a host whose call takes longer is killed.
    - ``scenario``: the CLI's ``--scenario``, a YAML or JSON file of timed events
      (libcosim's scenario format, with ramps and durations): each overrides, biases,
      ramps or resets an input or tunable parameter at the first communication point at
      or after its time. An event between two points, or at or after the stop time, is
      said in a ``SimulationWarning``.
    - ``step_control``: the CLI's ``--step-control``, a communication step that follows an
      error estimate (Jacobi), with ``tolerance`` (default 1e-3), ``step_error``
      (``"input-change"`` or ``"step-doubling"``), ``min_step`` and ``max_step`` [s],
      ``record_steps`` (a row at every accepted step too) and ``sample_periods``
      (``{"component": seconds}``: components stepped only at their own instants, the
      CLI's ``--sample-period``); each of these without ``step_control=True`` raises
      ``ValueError``.
    - ``loop_solver`` (``"newton"``, ``"fixed-point"`` or ``"refuse"``), ``loop_tolerance``,
      ``loop_iterations``, ``loop_relaxation``: the CLI's ``--loop-*`` options, how an
      algebraic loop is solved at each communication point.

    Returns a numpy structured array with one record per recorded time: ``time`` (float64),
    then each column as float64 (Real), int32 (Integer, Enumeration) or bool (Boolean).
    The GIL is released while the master runs, so threads simulate in parallel.
    """
    result, warned = _run(path, start_time=start_time, stop_time=stop_time, step=step, algorithm=algorithm,
                          parameters=parameters, columns=columns, output_interval=output_interval,
                          fmpy_compatible=fmpy_compatible, log=log, timeout=timeout, max_steps=max_steps, cache=cache,
                          end_after=end_after, isolate=isolate, isolate_together=isolate_together,
                          call_timeout=call_timeout, scenario=scenario,
                          step_control=step_control, tolerance=tolerance, step_error=step_error,
                          min_step=min_step, max_step=max_step, record_steps=record_steps,
                          sample_periods=dict(sample_periods) if sample_periods is not None else None,
                          loop_solver=loop_solver, loop_tolerance=loop_tolerance,
                          loop_iterations=loop_iterations, loop_relaxation=loop_relaxation)
    for line in warned:
        _warnings.warn(line, SimulationWarning, stacklevel=2)
    return result


def _isolation_host(isolate):
    """The executable serving ``fmu-host`` for ``isolate``, or None for in-process runs."""
    if isolate is False or isolate is None:
        return None
    if isolate is True:
        import shutil
        host = os.environ.get("TUNNEL_COSIM_HOST") or shutil.which("tunnel-cosim")
        if not host:
            raise FileError("isolate=True needs the tunnel-cosim executable, whose fmu-host command runs each "
                            "isolated FMU: put it on PATH, set TUNNEL_COSIM_HOST, or pass its path as isolate=")
        return host
    host = os.fspath(isolate)
    if not os.path.isfile(host):
        raise FileError(f"isolate={host!r}: no such executable (the tunnel-cosim CLI, which serves fmu-host)")
    return host


def _run(path, *, parameters=None, columns=None, isolate=False, scenario=None, **options):
    """``simulate``'s run: the structured array and the warning lines, for callers that
    keep the lines rather than issue them (a sweep's worker records them in its row, where
    the ``warnings`` module's global filters would mix up concurrent tasks). The host of
    ``isolate=True`` is looked up where the run runs (a sweep's worker)."""
    names, types, values, warned, _terminated_by = _native.simulate(
        os.fspath(path), parameters=dict(parameters) if parameters is not None else None,
        columns=list(columns) if columns is not None else None, isolation_host=_isolation_host(isolate),
        scenario=os.fspath(scenario) if scenario is not None else None, **options)
    dtype = _np.dtype([("time", _np.float64)] + [(n, _DTYPES[t]) for n, t in zip(names, types)])
    result = _np.empty(values.shape[0], dtype=dtype)
    result["time"] = values[:, 0]
    for j, name in enumerate(names):
        # Integers and Booleans travel as exact f64 values; the cast restores them.
        result[name] = values[:, 1 + j]
    return result, warned


def __getattr__(name):
    # `sweep` imports dask and pandas only when it is used: `simulate` needs neither.
    if name == "sweep":
        try:
            from ._sweep import sweep
        except ModuleNotFoundError as e:
            raise ModuleNotFoundError(f"tunnel_cosim.sweep needs dask[distributed], pandas and pyarrow "
                                      f"(pip install 'tunnel-cosim[sweep]'): {e}", name=e.name) from e
        return sweep
    raise AttributeError(f"module 'tunnel_cosim' has no attribute {name!r}")
