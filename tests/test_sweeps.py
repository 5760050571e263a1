"""Sweeps: grid specifications, the Zarr store, resume after a kill, the Dask backend."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import rimless
from rimless import Params, load_sweep, run_sweep
from rimless.cli import main
from rimless.sim.batch import simulate_batch
from rimless.sweeps import parse_grid, parse_values, sweep_status

DATA_VARS_EXCEPT_TIME = ("status", "reason", "period", "step_period_mean", "step_speed_mean",
                         "normal_force_min", "friction_ratio_max", "t_final", "n_steps",
                         "th1_plus", "th1dot_plus", "th2dot_plus", "step_period",
                         "step_speed", "done")


def test_range_includes_stop_within_round_off():
    v = parse_values("slope", "0.05:0.35:0.001")
    assert len(v) == 301 and v[0] == 0.05 and v[-1] == 0.35
    assert parse_values("slope", "0.1:0.21:0.05") == [0.1, 0.15, 0.2]
    assert parse_values("slope", "0.1:0.23:0.05") == [0.1, 0.15, 0.2]  # never beyond stop
    assert parse_values("k", "300,500,800") == [300.0, 500.0, 800.0]
    assert parse_values("legs", "6:10:2") == [6, 8, 10]
    assert parse_values("impact_mass", "pre,post") == ["pre", "post"]
    dims, fixed = parse_grid({"slope": "0.1:0.2:0.05", "k": "800", "c": [1, 2]})
    assert dims == {"slope": [0.1, 0.15, 0.2], "c": [1.0, 2.0]} and fixed == {"k": 800.0}


@pytest.mark.parametrize("args,msg", [
    (["--slope", "0.3:0.1:0.01"], "empty range"),
    (["--slope", "0.1:0.3:0"], "expected a step > 0"),
    (["--slope", "0.1:0.3:-0.1"], "expected a step > 0"),
    (["--slope", "0.1:0.3"], "expected start:stop:step"),
    (["--k", "abc,3"], "k: expected a float value"),
    (["--rd", "0.01,0.07", "--slope", "0.1,0.2"], "rd: expected r2 < rd < r1"),
    (["--slope", "0.1,0.1"], "distinct values"),
    (["--slope", "0.1"], "at least one dimension"),
])
def test_bad_grids_fail_before_any_work(args, msg, capsys, tmp_path):
    store = tmp_path / "s.zarr"
    assert main(["sweep", *args, "--store", str(store)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and msg in err and err.count("\n") == 1
    assert not store.exists()


def test_grid_file_unknown_parameter(tmp_path, capsys):
    f = tmp_path / "g.toml"
    f.write_text('[grid]\nslop = "0.1:0.2:0.05"\n')
    assert main(["sweep", "--grid", str(f)]) == 2
    assert "expected a parameter among" in capsys.readouterr().err


def test_sweep_points_equal_single_batch_rows_and_do_not_depend_on_the_grid(tmp_path):
    ds = run_sweep({"slope": [0.12, 0.16, 0.2], "k": [300.0, 800.0]}, fixed={"c": 4.0},
                   t_end=25.0, n_last=4, store=tmp_path / "a.zarr", chunk_points=4)
    assert dict(ds.sizes) == {"slope": 3, "k": 2, "last": 4}
    assert ds.attrs["blocks_computed"] == 2
    # the same points in another grid order and other chunks
    rev = run_sweep({"k": [800.0, 300.0], "slope": [0.2, 0.16, 0.12]}, fixed={"c": 4.0},
                    t_end=25.0, n_last=4, chunk_points=5)
    for s in (0.12, 0.16, 0.2):
        for k in (300.0, 800.0):
            a, b = ds.sel(slope=s, k=k), rev.sel(slope=s, k=k)
            row = simulate_batch([Params(slope=s, k=k, c=4.0)], 25.0, n_last=4).iloc[0]
            assert rimless.sweeps.engine.STATUS_CODES[int(a.status)] == row.status
            assert str(a.reason.values) == row.reason
            assert int(a.period) == (0 if row.isna()["period"] else int(row.period))
            np.testing.assert_array_equal(a.th1dot_plus.values,
                                          [row[f"th1dot_plus_{j}"] for j in range(4)])
            assert float(a.step_speed_mean) == row.step_speed_mean
            for v in DATA_VARS_EXCEPT_TIME:
                np.testing.assert_array_equal(a[v].values, b[v].values)
    meta = ds.attrs
    assert {"spec", "rimless_version", "git_revision", "start_time"} <= set(meta)
    spec = json.loads(meta["spec"])
    assert spec["fixed"]["c"] == 4.0 and spec["t_end"] == 25.0 and spec["solver"]["rtol"] == 1e-6
    import xarray as xr
    opened = xr.open_zarr(tmp_path / "a.zarr", consolidated=False)
    np.testing.assert_array_equal(opened.th1dot_plus.values, ds.th1dot_plus.values)


def _tree_hash(path):
    h = hashlib.sha256()
    for p in sorted(Path(path).rglob("*")):
        if p.is_file():
            h.update(str(p.relative_to(path)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def test_other_settings_against_a_store_are_refused(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    args = ["sweep", "--slope", "0.15,0.2", "--t-end", "10", "--store", str(store), "--json"]
    assert main(args) == 0
    capsys.readouterr()
    before = _tree_hash(store)
    for change in (["--k", "800"], ["--t-end", "12"], ["--slope", "0.15,0.25"]):
        a = list(args)
        if change[0] in a:
            i = a.index(change[0])
            a[i + 1] = change[1]
        else:
            a += change
        assert main(a) == 2
        assert "holds a sweep with other settings" in capsys.readouterr().err
    assert _tree_hash(store) == before
    assert main(args) == 0  # the same arguments: resumes, computes nothing
    assert json.loads(capsys.readouterr().out)["blocks_computed"] == 0


SWEEP = ["--slope", "0.08:0.32:0.001", "--k", "500,800", "--t-end", "25", "--chunk-points", "16"]


def _cli(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "rimless", "sweep", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    store = tmp_path_factory.mktemp("ref") / "ref.zarr"
    p = _cli([*SWEEP, "--store", str(store), "--json"])
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    return store


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_sweep_resumes_without_loss_or_duplication(sig, tmp_path, uninterrupted):
    store = tmp_path / "s.zarr"
    p = _cli([*SWEEP, "--store", str(store), "--json"])
    deadline = time.time() + 300
    while time.time() < deadline:
        time.sleep(0.05)
        if store.exists():
            try:
                st = sweep_status(store)
            except Exception:  # the store is being created
                continue
            if st["done"] >= 64:
                break
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    if sig == signal.SIGINT:
        assert p.returncode == 130 and "run the same command again to resume" in err, err[-3000:]
    else:
        assert p.returncode == -signal.SIGKILL
    st = sweep_status(store)
    total_blocks = -(-st["total"] // 16)
    done_blocks = st["done"] // 16
    assert 0 < st["done"] < st["total"], "the kill came too late to test anything"
    q = _cli([*SWEEP, "--store", str(store), "--json"])
    out, err = q.communicate(timeout=600)
    assert q.returncode == 0, err
    summary = json.loads(out)
    assert summary["blocks_computed"] == total_blocks - done_blocks  # nothing recomputed
    a, b = load_sweep(store), load_sweep(uninterrupted)
    assert int(a.done.sum()) == a.done.size
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)


def test_dask_local_cluster_is_bit_identical_to_local(tmp_path):
    distributed = pytest.importorskip("distributed")
    grid = {"slope": [0.1, 0.14, 0.18, 0.22], "k": [300.0, 800.0, 1200.0]}
    local = run_sweep(grid, t_end=22.0, n_last=4, chunk_points=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = run_sweep(grid, t_end=22.0, n_last=4, chunk_points=3, backend="dask",
                         scheduler=cluster.scheduler_address, store=tmp_path / "d.zarr")
    assert dask.attrs["blocks_computed"] == 4
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(dask[v].values, local[v].values, err_msg=v)


def test_status_and_plot(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    assert main(["sweep", "--slope", "0.1:0.2:0.02", "--k", "300,800,1200", "--c", "3",
                 "--t-end", "22", "--store", str(store)]) == 0
    out = capsys.readouterr().out
    assert "18 points" in out and "status:" in out and "period" in out
    assert main(["sweep", "--status", str(store)]) == 0
    assert capsys.readouterr().out.startswith("18 of 18 points done")
    png = tmp_path / "m.png"
    assert main(["plot-sweep", str(store), "--x", "slope", "--y", "k", "--out", str(png)]) == 0
    assert png.stat().st_size > 20_000
    assert main(["plot-sweep", str(store), "--x", "slope", "--y", "bogus"]) == 2


def test_grid_file(tmp_path, capsys):
    f = tmp_path / "g.toml"
    f.write_text('[grid]\nslope = "0.12:0.18:0.03"\nk = [300, 800]\nc = 3.0\n\n'
                 '[settings]\nt_end = 21.0\nn_last = 3\n')
    store = tmp_path / "g.zarr"
    assert main(["sweep", "--grid", str(f), "--store", str(store), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == 6 and d["dims"] == {"slope": 3, "k": 2}
    ds = load_sweep(store)
    spec = json.loads(ds.attrs["spec"])
    assert spec["t_end"] == 21.0 and spec["n_last"] == 3 and spec["fixed"]["c"] == 3.0
    assert ds.sizes["last"] == 3
    f.write_text('[grid]\nslope = "0.12:0.18:0.03"\n[settings]\ntend = 3\n')
    assert main(["sweep", "--grid", str(f)]) == 2
    assert "[settings]: expected keys among" in capsys.readouterr().err


@pytest.mark.parametrize("args,msg", [
    (["sweep", "--slope", "0.1:nan:0.05"], "expected finite start, stop and step"),
    (["sweep", "--slope", "0.1:0.2:1e-14"], "expected at most"),
    (["sweep", "--slope", "0.1,0.2", "--workers", "0"], "workers: expected an integer >= 1"),
    (["plot-sweep", ".", "--x", "slope", "--y", "slope"], "two different dimensions"),
    (["plot-sweep", ".", "--x", "slope", "--y", "k", "--out", "m.txt"], "expected a .png"),
])
def test_sweep_cli_bad_input(args, msg, capsys, tmp_path):
    args = [str(tmp_path) if a == "." else a for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and msg in err and err.count("\n") == 1


def test_not_a_store_and_incomplete_store(tmp_path, capsys):
    assert main(["sweep", "--status", str(tmp_path)]) == 2
    assert "not a readable sweep store" in capsys.readouterr().err
    store = tmp_path / "s.zarr"
    args = ["sweep", "--slope", "0.15,0.2", "--t-end", "5", "--store", str(store), "--json"]
    assert main(args) == 0
    capsys.readouterr()
    import shutil
    shutil.rmtree(store / "th2dot_plus")
    before = _tree_hash(store)
    assert main(args) == 2
    assert "is incomplete" in capsys.readouterr().err
    assert _tree_hash(store) == before
