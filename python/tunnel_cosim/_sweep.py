"""Sweeps: many runs of one system, each a Dask task, on a local cluster or any scheduler.

Why Dask: it already does what a sweep past one machine needs (scheduling on workers
anywhere, rerunning the tasks of a worker that died, retries), so none of it is written
here. A run is one call of ``tunnel_cosim.simulate`` on a worker; what comes back to the
client is one small row per run, while full time series, which can be large, go from the
workers straight into a Parquet dataset.
"""
import functools
import hashlib
import math
import os
import tempfile
import time
import uuid

import cloudpickle
import numpy as np
import pandas as pd

_RESERVED = ("run", "status", "wall_time", "warnings")


def _arrow_type(values):
    """One Arrow type for a parameter over all runs, so the Parquet files of one dataset
    agree on their schema (a float given as 1 in one run and 0.5 in another is float64)."""
    present = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    if present and all(isinstance(v, (bool, np.bool_)) for v in present):
        return "bool"
    if present and all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in present):
        return "int64"
    if present and all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_)) for v in present):
        return "float64"
    return "string"


def _has_pyarrow():
    """Whether this process can write Parquet (run on the client and on every worker)."""
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _write_series(directory, run, params, param_types, result):
    """Writes one run's time series as ``run-NNNNN.parquet`` in the dataset folder, with the
    run id and its parameters as constant columns; written beside and renamed into place,
    so a worker killed while writing leaves no partial file in the dataset."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    n = len(result)
    columns = {"run": pa.array(np.full(n, run, dtype=np.int64))}
    for name, arrow_type in param_types.items():
        value = params.get(name)
        if arrow_type == "string" and value is not None:
            value = str(value)
        columns[name] = pa.array([value] * n, type=pa.type_for_alias(arrow_type))
    for name in result.dtype.names:
        columns[name] = pa.array(result[name])
    final = os.path.join(directory, f"run-{run:05d}.parquet")
    partial = os.path.join(directory, f".run-{run:05d}.{uuid.uuid4().hex}.partial")
    pq.write_table(pa.table(columns), partial)
    os.replace(partial, final)


def _materialize(data, digest, name):
    """A shipped system as a file on this worker: written once per content (the digest
    names the folder) into the worker's temporary folder, renamed into place complete."""
    folder = os.path.join(tempfile.gettempdir(), f"tunnel-cosim-shipped-{digest}")
    target = os.path.join(folder, name)
    if not os.path.isfile(target):
        from ._worker import SHIPPED_FOLDERS

        if not os.path.isdir(folder):
            os.makedirs(folder, exist_ok=True)
            SHIPPED_FOLDERS.add(folder)
        partial = f"{target}.{uuid.uuid4().hex}.partial"
        with open(partial, "wb") as f:
            f.write(data)
        os.replace(partial, target)
    return target


@functools.lru_cache(maxsize=8)
def _load_metrics(blob):
    """The metrics as the client pickled them, unpickled once per worker process."""
    return cloudpickle.loads(blob)


def _run_one(path, run, params, simulate_options, metrics_blob, results, param_types, shipped=None):
    """One run on a worker: its row (parameters, status, wall time, final outputs, metrics).

    The master's own errors are the run's result, not a task failure: they are recorded
    and not retried (they would fail again). Anything else (a metric that raises, a full
    disk) propagates, so Dask retries the task and finally reports it."""
    import tunnel_cosim

    metrics = _load_metrics(metrics_blob)
    if shipped is not None:
        path = _materialize(*shipped)
    row = {"run": run, **params}
    started = time.perf_counter()
    try:
        result, warned = tunnel_cosim._run(path, parameters=params, **simulate_options)
    except tunnel_cosim.Error as e:
        row.update(status=f"{type(e).__name__}: {e}", wall_time=time.perf_counter() - started, warnings="")
        return row
    row.update(status="ok", wall_time=time.perf_counter() - started, warnings="\n".join(warned))
    last = result[-1]
    for name in result.dtype.names[1:]:
        row[name] = last[name].item()
    for name, metric in metrics.items():
        value = metric(result)
        row[name] = value.item() if isinstance(value, np.generic) else value
    if results is not None:
        _write_series(results, run, params, param_types, result)
    return row


def _as_runs(runs):
    if isinstance(runs, pd.DataFrame):
        return [{k: v for k, v in row.items() if not (isinstance(v, float) and math.isnan(v))}
                for row in runs.to_dict("records")]
    runs = [dict(r) for r in runs]
    return runs


def _as_metrics(metrics):
    if metrics is None:
        return {}
    if callable(metrics):
        metrics = [metrics]
    if not isinstance(metrics, dict):
        metrics = {m.__name__: m for m in metrics}
    return dict(metrics)


def sweep(path, runs, *, client=None, stop_time=None, metrics=None, results=None, retries=2, ship=False,
          **simulate_options):
    """Runs ``path`` once per parameter set in ``runs``, each run a Dask task.

    - ``runs``: a list of ``{"component.variable": value}`` dicts, or a pandas DataFrame
      with one run a row and one column per parameter (NaN cells are left unset).
    - ``client``: a ``dask.distributed.Client``; ``None`` starts a ``LocalCluster`` of
      worker processes, one per core (one thread each), for this call and closes it after.
      With a client of a real cluster, ``path`` (unless shipped, see ``ship``) and
      ``results`` must be reachable at the same absolute path on every worker, e.g. on a
      shared file system.
    - ``stop_time`` and ``simulate_options`` (``start_time``, ``step``, ``algorithm``,
      ``columns``, ``output_interval``, ``fmpy_compatible``, ``end_after``, ``isolate``,
      ``isolate_together``, ``call_timeout``, ``scenario``): as ``tunnel_cosim.simulate`` (``isolate=True`` finds
      the host executable on each worker; ``scenario``, one file for every run, is read on
      each worker at its absolute path, also with ``ship``).
    - ``metrics``: ``{name: f}`` (or a list of functions, named by ``__name__``), each
      ``f(result)`` of a run's structured array, evaluated on the worker; its value is a
      column of the run's row. They travel by cloudpickle: lambdas and functions of the
      calling script go as they are; a function of another module goes by reference (the
      workers must be able to import it) unless that module is registered with
      ``cloudpickle.register_pickle_by_value``.
    - ``results``: a folder; every run's full time series is written there, by the
      workers, as one Parquet dataset (``run-NNNNN.parquet``, columns ``run``, the
      parameters, ``time`` and the outputs): ``pandas.read_parquet(results)`` reads it.
    - ``ship``: send the system file (an ``.ssp`` or ``.fmu``, which hold everything they
      need) to the workers with the tasks, once per worker, for workers that do not share
      the client's file system; their messages then name the worker's copy.
    - ``retries``: how often Dask reruns a task that raised something other than a
      simulation error (a metric, a write). A task whose worker died is rerun by Dask
      itself (up to the scheduler's ``distributed.scheduler.allowed-failures``, 3 by
      default), on another worker.

    Returns a DataFrame, one row per run in the order of ``runs``: ``run``, the
    parameters, ``status`` (``"ok"`` or ``"<ErrorClass>: <the master's message>"``),
    ``wall_time`` [s] (the run on its worker), ``warnings`` (the run's warning lines), the
    final value of every recorded output, then the metrics. A run that fails is its row;
    the others go on. When every run failed, there is nothing to measure: ``SweepFailed``
    is raised, naming the first failure (the frame is its ``frame``).
    """
    runs = _as_runs(runs)
    metrics = _as_metrics(metrics)
    parameter_names = list(dict.fromkeys(name for r in runs for name in r))
    for name in list(metrics) + parameter_names:
        if name in _RESERVED:
            raise ValueError(f"{name!r} names a column of the sweep's own; choose another name")
    path = os.path.abspath(os.fspath(path))
    if stop_time is not None:
        simulate_options["stop_time"] = stop_time
    if simulate_options.get("scenario") is not None:
        simulate_options["scenario"] = os.path.abspath(os.fspath(simulate_options["scenario"]))
    param_types = {name: _arrow_type([r.get(name) for r in runs]) for name in parameter_names}
    if results is not None:
        if not _has_pyarrow():
            raise ImportError("results= writes each run's series as Parquet with pyarrow, which this Python "
                              "cannot import: pip install pyarrow (or tunnel_cosim[sweep])")
        results = os.path.abspath(os.fspath(results))
        os.makedirs(results, exist_ok=True)

    own = None
    if client is None:
        from dask.distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
        own = (client, cluster)
    try:
        from ._worker import CacheCleanup

        # Each worker drops its cached systems (unpacked in its temporary folder) and
        # shipped files when it closes; a worker added later gets the plugin too.
        client.register_plugin(CacheCleanup(), name=CacheCleanup.name)
        if results is not None:
            # Checked before any run starts: a worker without pyarrow would fail every
            # run it got, and the frame would lack the metric columns (issue 24).
            lacking = sorted(w for w, ok in client.run(_has_pyarrow).items() if not ok)
            if lacking:
                raise ImportError(f"results= writes Parquet with pyarrow, which these workers cannot import: "
                                  f"{', '.join(lacking)}; install pyarrow there (tunnel_cosim[sweep])")
        shipped = None
        if ship:
            if not (os.path.isfile(path) and path.lower().endswith((".ssp", ".fmu"))):
                raise ValueError(f"ship=True sends one .ssp or .fmu file; {path} is not one (an .ssd names files beside it)")
            with open(path, "rb") as f:
                data = f.read()
            digest = hashlib.sha256(data).hexdigest()[:16]
            # One copy to every worker now, not one per task.
            shipped = (client.scatter(data, broadcast=True), digest, os.path.basename(path))
        # The metrics travel as cloudpickle's bytes: Dask pickles a function of an
        # importable module by reference, which a scheduler or worker elsewhere cannot
        # import; cloudpickle takes lambdas, __main__'s functions and modules registered
        # with cloudpickle.register_pickle_by_value by value.
        metrics_blob = cloudpickle.dumps(metrics)
        futures = [client.submit(_run_one, path, k, params, simulate_options, metrics_blob, results, param_types, shipped,
                                 pure=False, retries=retries) for k, params in enumerate(runs)]
        rows = []
        for k, future in enumerate(futures):
            try:
                rows.append(future.result())
            except Exception as e:  # the task failed for good (after Dask's retries and reruns)
                rows.append({"run": k, **runs[k], "status": f"{type(e).__name__}: {e}", "wall_time": math.nan})
    finally:
        if own is not None:
            own[0].close()
            own[1].close()
    frame = pd.DataFrame(rows)
    leading = ["run", *parameter_names, "status", "wall_time", "warnings"]
    leading = [c for c in leading if c in frame.columns]
    frame = frame[leading + [c for c in frame.columns if c not in leading]]
    if rows and all(row["status"] != "ok" for row in rows):
        from . import SweepFailed

        first = rows[0]
        raise SweepFailed(f"all {len(rows)} runs failed; the first, run {first['run']} {runs[0]!r}: {first['status']}",
                          frame)
    return frame
