"""The terrain Monte Carlo on Dask, and the MFPT map store's one writer (issue 28).

Dask: the walkers split into groups, one task each, give the local run's result bit for
bit (each walker's terrain depends on the seed and its index only). The store: a second
process writing the same map is refused in one line naming the first.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import rimless
from rimless import RigidParams
from rimless.analysis.terrain import mfpt_montecarlo
from rimless.hybrid.params import ParameterError

SRC = str(Path(rimless.__file__).resolve().parents[1])


@pytest.fixture(scope="module")
def scheduler():
    """An in-process cluster of two one-thread workers, reached over tcp like any."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address="127.0.0.1:0",
                                  scheduler_kwargs={"protocol": "tcp"}) as cluster:
        yield cluster.scheduler_address


@pytest.mark.parametrize("hsd", [0.0, 0.003], ids=["slopes", "slopes+heights"])
def test_dask_montecarlo_is_the_local_run_bit_for_bit(scheduler, hsd):
    """60 walkers in groups of 16 (4 tasks, the last one short) on 2 workers."""
    kw = dict(n_walkers=60, max_steps=50, seed=7, height_sd=hsd)
    p = RigidParams(slope=0.10)
    local = mfpt_montecarlo(p, 0.02, **kw)
    dask = mfpt_montecarlo(p, 0.02, backend="dask", scheduler=scheduler, chunk_walkers=16,
                           **kw)
    assert 0 < local.details["n_failed"] < 60  # failures and survivors
    np.testing.assert_array_equal(dask.details["_steps"], local.details["_steps"])
    assert (dask.mfpt, dask.stderr) == (local.mfpt, local.stderr)
    assert dask.details["failures"] == local.details["failures"]
    assert dask.details["backend"] == "dask"


def test_cli_mfpt_on_a_scheduler(scheduler, capsys):
    from rimless.cli import main

    args = ["mfpt", "--model", "rigid", "--slope", "0.10", "--slope-sd", "0.03",
            "--walkers", "40", "--max-steps", "60", "--json"]
    assert main(args) == 0
    local = json.loads(capsys.readouterr().out)
    assert main(args + ["--scheduler", scheduler, "--chunk-walkers", "7"]) == 0
    dask = json.loads(capsys.readouterr().out)
    assert (dask["mfpt"], dask["stderr"], dask["n_failed"]) == \
        (local["mfpt"], local["stderr"], local["n_failed"])
    assert main(args + ["--scheduler", scheduler, "--workers", "2"]) == 2
    assert "--workers and --scheduler" in capsys.readouterr().err
    assert main(args + ["--method", "markov", "--scheduler", scheduler]) == 2
    capsys.readouterr()


def test_backend_options_refused():
    p = RigidParams(slope=0.10)
    with pytest.raises(ParameterError, match="backend"):
        mfpt_montecarlo(p, 0.02, dask_workers=2)  # dask options with the local backend
    with pytest.raises(ParameterError, match="workers and backend"):
        mfpt_montecarlo(p, 0.02, backend="dask", workers=2)
    with pytest.raises(ParameterError, match="scheduler"):
        mfpt_montecarlo(p, 0.02, backend="dask", scheduler="tcp://127.0.0.1:1")
    with pytest.raises(ParameterError, match="chunk_walkers"):
        mfpt_montecarlo(p, 0.02, chunk_walkers=0)


_WRITER = textwrap.dedent("""
    import sys
    import rimless.sweeps.mfpt as m
    from rimless import RigidParams

    real = m.mfpt

    def held(*a, **k):  # the first point: say so, then wait for the test's word
        print("writing", flush=True)
        sys.stdin.readline()
        return real(*a, **k)

    m.mfpt = held
    m.run_mfpt_map({"slope": [0.10, 0.12]}, RigidParams(), 0.05, sys.argv[1],
                   n_walkers=10, max_steps=40, seed=3)
""")


def test_a_second_writer_of_an_mfpt_map_is_refused(tmp_path):
    """Process A writes the map (held inside its first point); this process, B, asking to
    write the same store, is refused in one line naming A, and changes nothing; once A has
    finished, B resumes the store with nothing left to compute."""
    from rimless.cli import main
    from rimless.sweeps.mfpt import run_mfpt_map

    store = tmp_path / "map"
    env = dict(os.environ, PYTHONPATH=SRC, NUMBA_NUM_THREADS="1")
    a = subprocess.Popen([sys.executable, "-c", _WRITER, str(store)], env=env, text=True,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert a.stdout.readline() == "writing\n", a.stderr.read()
        with pytest.raises(ParameterError) as exc:
            run_mfpt_map({"slope": [0.10, 0.12]}, RigidParams(), 0.05, store, n_walkers=10,
                         max_steps=40, seed=3)
        msg = str(exc.value)
        assert f"is in use by process {a.pid}" in msg and "\n" not in msg
        assert main(["mfpt-map", "--model", "rigid", "--slope", "0.10,0.12", "--slope-sd",
                     "0.05", "--walkers", "10", "--max-steps", "40", "--seed", "3",
                     "--store", str(store)]) == 2
        assert list((store / "points").iterdir()) == []  # nothing written by B
        out, err = a.communicate("go\n", timeout=120)
        assert a.returncode == 0, err
    finally:
        if a.poll() is None:
            a.kill()
            a.wait()
    df = run_mfpt_map({"slope": [0.10, 0.12]}, RigidParams(), 0.05, store, n_walkers=10,
                      max_steps=40, seed=3)
    assert len(df) == 2 and df.mfpt.notna().all()
    alone = mfpt_montecarlo(RigidParams(slope=0.12), 0.05, n_walkers=10, max_steps=40, seed=3)
    assert df.mfpt[1] == alone.mfpt


def test_mfpt_map_keeps_height_sd(tmp_path):
    from rimless.sweeps.mfpt import run_mfpt_map

    store = tmp_path / "map"
    kw = dict(n_walkers=10, max_steps=40, seed=3)
    df = run_mfpt_map({"slope": [0.10]}, RigidParams(), 0.0, store, height_sd=0.004, **kw)
    assert df.attrs["height_sd"] == 0.004 and df.attrs["slope_sd"] == 0.0
    assert json.loads((store / "spec.json").read_text())["height_sd"] == 0.004
    alone = mfpt_montecarlo(RigidParams(slope=0.10), 0.0, height_sd=0.004, **kw)
    assert df.mfpt[0] == alone.mfpt
    with pytest.raises(ParameterError, match="another MFPT map"):
        run_mfpt_map({"slope": [0.10]}, RigidParams(), 0.0, store, height_sd=0.005, **kw)
    # how it is computed is not part of the map: resumed with other threads
    assert run_mfpt_map({"slope": [0.10]}, RigidParams(), 0.0, store, height_sd=0.004,
                        workers=1, **kw).mfpt[0] == alone.mfpt


@pytest.mark.slow
def test_cli_mfpt_on_a_local_cluster_of_processes(tmp_path):
    """--dask-workers 2: real worker processes (the tasks and their results pickled), the
    local run's numbers, and no Dask scratch left in $TMPDIR."""
    args = [sys.executable, "-m", "rimless", "mfpt", "--model", "rigid", "--slope", "0.10",
            "--slope-sd", "0.03", "--height-sd", "0.002", "--walkers", "40", "--max-steps",
            "60", "--json"]
    env = dict(os.environ, PYTHONPATH=SRC, NUMBA_NUM_THREADS="1", TMPDIR=str(tmp_path))
    runs = [json.loads(subprocess.run(args + extra, env=env, capture_output=True, text=True,
                                      check=True, timeout=300).stdout)
            for extra in ([], ["--dask-workers", "2", "--chunk-walkers", "10"])]
    local, dask = runs
    assert dask["backend"] == "dask" and 0 < local["n_failed"] < 40
    assert (dask["mfpt"], dask["stderr"], dask["failures"]) == \
        (local["mfpt"], local["stderr"], local["failures"])
    assert list(tmp_path.iterdir()) == []
