"""What a sweep leaves on each Dask worker, removed when the worker closes (issue 24).

A worker process keeps the systems ``simulate(cache=True)`` loaded, and a shipped system
as a file, across tasks; both live in the temporary folder. Its interpreter may end
without running ``atexit`` (multiprocessing ends a worker with ``os._exit``), so the
sweep registers this plugin, whose ``teardown`` runs in ``Worker.close``.
"""
import shutil

from distributed.diagnostics.plugin import WorkerPlugin

# Folders this process wrote for shipped systems (``_sweep._materialize``).
SHIPPED_FOLDERS = set()


class CacheCleanup(WorkerPlugin):
    name = "tunnel_cosim-cache-cleanup"

    def teardown(self, worker):
        from . import _native

        _native.at_exit()  # the worker's process ends after its close
        for folder in list(SHIPPED_FOLDERS):
            shutil.rmtree(folder, ignore_errors=True)
            SHIPPED_FOLDERS.discard(folder)
