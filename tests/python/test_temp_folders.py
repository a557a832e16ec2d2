"""Nothing left behind (issue 24, item 1): a Python process that simulates with the
system cache on, and a Dask sweep on a LocalCluster (shipped and not), leave no folder of
ours (``tunnel-cosim*``) in the temporary folder when they end. Each runs as its own
process with a private TMPDIR, so other work on the machine cannot disturb the count;
the suite as a whole is checked by conftest.py at its end.
"""
import os
import subprocess
import sys
import textwrap

import pytest

from conftest import ROOT


def ours(folder):
    return sorted(name for name in os.listdir(folder) if name.startswith("tunnel-cosim"))


def run_python(tmp_path, code):
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = dict(os.environ, TMPDIR=str(temp))
    r = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, cwd=tmp_path,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return temp, r.stdout


def test_a_process_that_simulates_with_the_cache_leaves_no_folder(tmp_path):
    temp, out = run_python(tmp_path, f"""
        import os, tunnel_cosim
        for _ in range(3):
            tunnel_cosim.simulate({str(ROOT / "scenarios" / "straight.ssp")!r}, stop_time=1.0)
        tunnel_cosim.simulate({str(ROOT / "dist" / "TrackedRobot.fmu")!r}, stop_time=1.0)
        print(len([n for n in os.listdir(os.environ["TMPDIR"]) if n.startswith("tunnel-cosim")]))
        """)
    assert int(out.split()[-1]) >= 5, "while it runs, the cache holds the unpacked system and FMUs"
    assert ours(temp) == [], "left behind when the process ended"


def test_clear_cache_frees_the_folders_at_once(tmp_path):
    temp, out = run_python(tmp_path, f"""
        import os, tunnel_cosim
        tunnel_cosim.simulate({str(ROOT / "scenarios" / "straight.ssp")!r}, stop_time=1.0)
        tunnel_cosim.clear_cache()
        print(len([n for n in os.listdir(os.environ["TMPDIR"]) if n.startswith("tunnel-cosim")]))
        """)
    assert out.split()[-1] == "0"
    assert ours(temp) == []


@pytest.mark.parametrize("ship", [False, True])
def test_a_dask_sweep_leaves_no_folder_on_its_workers(tmp_path, ship):
    pytest.importorskip("distributed")
    temp, out = run_python(tmp_path, f"""
        import tunnel_cosim
        if __name__ == "__main__":
            runs = [{{"terrain.seed": k}} for k in range(4)]
            frame = tunnel_cosim.sweep({str(ROOT / "scenarios" / "straight.ssp")!r}, runs, stop_time=1.0,
                                       ship={ship})
            print(list(frame["status"]))
        """)
    assert "['ok', 'ok', 'ok', 'ok']" in out, out
    assert ours(temp) == [], "left behind by the sweep's workers"


def test_a_sweep_that_cannot_write_its_results_says_so_before_any_run(tmp_path):
    """results= without pyarrow (blocked here in the client and its in-process workers)
    is an ImportError naming pyarrow before a run starts (issue 24, item 5), not a frame
    without the metric columns."""
    pytest.importorskip("distributed")
    temp, out = run_python(tmp_path, f"""
        import sys
        sys.modules["pyarrow"] = sys.modules["pyarrow.parquet"] = None  # import fails
        import tunnel_cosim
        from dask.distributed import Client, LocalCluster
        if __name__ == "__main__":
            with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster, Client(cluster) as c:
                try:
                    tunnel_cosim.sweep({str(ROOT / "scenarios" / "straight.ssp")!r}, [{{}}], client=c,
                                       stop_time=1.0, results="series")
                except ImportError as e:
                    print("refused:", e)
        """)
    assert "refused: results= writes each run's series as Parquet with pyarrow" in out, out
    assert not (tmp_path / "series").exists(), "nothing was started"
