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
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rimless
from rimless import Params, load_sweep, run_sweep
from rimless.cli import main
from rimless.hybrid.batch import simulate_batch
from rimless.models.compliant.model import SPEC
from rimless.sweeps import parse_grid, parse_values, sweep_status
from rimless.sweeps.engine import Schema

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
            res = simulate_batch([Params(slope=s, k=k, c=4.0)], 25.0, n_last=4)
            row = res.summary.iloc[0]
            assert rimless.sweeps.engine.status_codes(SPEC)[int(a.status)] == row.status
            assert str(a.reason.values) == row.reason
            assert int(a.period) == (0 if row.isna()["period"] else int(row.period))
            np.testing.assert_array_equal(a.th1dot_plus.values, res.field("th1dot_plus")[0])
            assert float(a.step_speed_mean) == row.step_speed_mean
            # every column of the batch is stored (the model's own included): the scalars
            # as they are, the per-step fields over ``last``
            for col in row.index.difference(Params.field_names()):
                if col in ("status", "reason", "period", "gait_class", "wall_time"):
                    continue  # checked above (codes), or a timing
                stored = a[col].values
                value = -1 if row[col] is pd.NA else row[col]  # a nullable flag's NA: -1
                np.testing.assert_array_equal(stored, np.asarray(value, dtype=float)
                                              .astype(stored.dtype), err_msg=col)
            for name in res.fields:
                np.testing.assert_array_equal(a[name].values, res.field(name)[0],
                                              err_msg=name)
            for v in DATA_VARS_EXCEPT_TIME:
                np.testing.assert_array_equal(a[v].values, b[v].values)
    meta = ds.attrs
    assert {"spec", "rimless_version", "git_revision", "start_time"} <= set(meta)
    spec = json.loads(meta["spec"])
    assert spec["fixed"]["c"] == 4.0 and spec["t_end"] == 25.0 and spec["solver"]["rtol"] == 1e-6
    assert spec["model"] == "compliant"  # a store of another model is never resumed here
    import xarray as xr
    opened = xr.open_zarr(tmp_path / "a.zarr", consolidated=False)
    np.testing.assert_array_equal(opened.th1dot_plus.values, ds.th1dot_plus.values)


def test_a_sweep_of_another_model_stores_its_own_columns(tmp_path):
    """The rigid wheel's sweep: its section (thdot_plus) and none of the compliant wheel's
    columns; each point equal to its row of the model's batch."""
    from rimless import models

    rigid = models.get("rigid")
    ds = run_sweep({"rg": [0.0, 0.1]}, fixed={"legs": 10}, model="rigid", t_end=3.0,
                   n_last=2, store=tmp_path / "r.zarr")
    assert "thdot_plus" in ds and "normal_force_min" not in ds and "th1dot_plus" not in ds
    assert json.loads(ds.attrs["spec"])["model"] == "rigid"
    res = simulate_batch([rigid.params_type(rg=v, legs=10) for v in (0.0, 0.1)], 3.0,
                         n_last=2)
    for i, v in enumerate((0.0, 0.1)):
        np.testing.assert_array_equal(ds.sel(rg=v).thdot_plus.values,
                                      res.field("thdot_plus")[i])
        assert float(ds.sel(rg=v).step_speed_mean) == res.summary.step_speed_mean[i]
    assert run_sweep({"rg": [0.0, 0.1]}, fixed={"legs": 10}, model="rigid", t_end=3.0,
                     n_last=2, store=tmp_path / "r.zarr").attrs["blocks_computed"] == 0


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
HOOK = "RIMLESS_TEST_SIGNAL_AFTER_BLOCK"  # the sweep signals itself after that block


def _sigint_default():
    # A process started in the background of a non-interactive shell inherits SIGINT
    # ignored, and Python then installs no KeyboardInterrupt handler: the sweep would
    # ignore the SIGINT it sends itself. Restore the default, as a terminal's would be.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _cli(args, env=None, **kw):
    return subprocess.Popen([sys.executable, "-m", "rimless", "sweep", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=None if env is None else {**os.environ, **env},
                            preexec_fn=_sigint_default, **kw)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    store = tmp_path_factory.mktemp("ref") / "ref.zarr"
    p = _cli([*SWEEP, "--store", str(store), "--json"])
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    return store


def _interrupted_then_resumed(args, store, sig, after, reference):
    """Run the sweep ``args`` into ``store`` until it signals itself ``sig`` after block
    ``after`` (always mid-sweep, however loaded the machine), then resume it: nothing is
    lost, nothing computed twice, and the store ends equal to ``reference``."""
    p = _cli([*args, "--store", str(store), "--json"], env={HOOK: f"{sig.name}:{after}"})
    out, err = p.communicate(timeout=600)
    expected = {signal.SIGINT: 130, signal.SIGTERM: 143}.get(sig, -sig)
    assert p.returncode == expected, err[-3000:]
    if sig != signal.SIGKILL:
        assert "run the same command again to resume" in err, err[-3000:]
    st = sweep_status(store)
    per_block = st["done"] // after
    assert st["done"] == after * per_block and st["damaged_blocks"] == []
    q = _cli([*args, "--store", str(store), "--json"])
    out, err = q.communicate(timeout=600)
    assert q.returncode == 0, err
    a = load_sweep(store)
    total_blocks = int(np.prod([-(-n // c) for n, c in zip(
        a.done.shape, json.loads(a.attrs["spec"])["chunks"])]))
    assert json.loads(out)["blocks_computed"] == total_blocks - after  # nothing recomputed
    assert int(a.done.sum()) == a.done.size
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(a[v].values, reference[v].values, err_msg=v)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM])
def test_killed_sweep_resumes_without_loss_or_duplication(sig, tmp_path, uninterrupted):
    _interrupted_then_resumed(SWEEP, tmp_path / "s.zarr", sig, 4, load_sweep(uninterrupted))


SMALL = {"slope": [0.02, 0.15, 0.2, 0.25], "k": [300.0, 800.0]}  # slope 0.02 falls
SMALL_ARGS = ["--slope", "0.02,0.15,0.2,0.25", "--k", "300,800", "--t-end", "3",
              "--n-last", "3", "--chunk-points", "2"]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A finished 4-block store (one block per slope) and its dataset."""
    store = tmp_path_factory.mktemp("small") / "s.zarr"
    ds = run_sweep(SMALL, t_end=3.0, n_last=3, chunk_points=2, store=store)
    fell = rimless.sweeps.engine.status_codes(SPEC).index("fell_back")
    assert int(ds.done.sum()) == 8 and (ds.status.values[0] == fell).all()
    return store, ds.load()


@pytest.mark.slow
def test_sigterm_leaves_a_resumable_store(tmp_path, small):
    _interrupted_then_resumed(SMALL_ARGS, tmp_path / "s.zarr", signal.SIGTERM, 2, small[1])


def test_sigterm_removes_the_temporary_store(tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    p = _cli(SMALL_ARGS, env={HOOK: "SIGTERM:1", "TMPDIR": str(tmp)})
    out, err = p.communicate(timeout=600)
    assert p.returncode == 143 and "with --store to keep the results" in err, err[-3000:]
    assert list(tmp.iterdir()) == []


def _chunk(store, var, block):
    last = Schema.from_attrs(json.loads((store / ".zattrs").read_text())).last
    return store / var / ".".join([str(block), "0"] + (["0"] if var in last else []))


def _delete(f):
    f.unlink()


def _truncate(f):
    f.write_bytes(f.read_bytes()[:len(f.read_bytes()) // 2])


def _flip(f):
    b = bytearray(f.read_bytes())
    b[len(b) // 2] ^= 0x10
    f.write_bytes(bytes(b))


DAMAGE = [("status", _delete, 0),        # read back as "ok" before
          ("step_speed_mean", _delete, 1),  # as NaN
          ("th1dot_plus", _truncate, 2),  # a codec traceback
          ("reason", _flip, 0),
          ("step_period", _flip, 3),
          ("done", _delete, 1),           # the done flag lost
          ("checksum", _truncate, 2)]


@pytest.mark.parametrize("var,spoil,block", DAMAGE,
                         ids=[f"{v}-{f.__name__.strip('_')}" for v, f, _ in DAMAGE])
def test_damage_is_named_on_load_and_recomputed_on_resume(var, spoil, block, small, tmp_path):
    import shutil

    ref_store, ref = small
    store = tmp_path / "s.zarr"
    shutil.copytree(ref_store, store)
    spoil(_chunk(store, var, block))
    name = f"#{block} (slope {SMALL['slope'][block]:g}, k 300..800)"
    with pytest.warns(rimless.sweeps.StoreDamageWarning, match=r"1 of 4 blocks damaged") as w:
        ds = load_sweep(store)
    assert name in str(w[0].message)
    assert ds.done.values[block].tolist() == [0, 0] and int(ds.done.sum()) == 6
    assert (ds.status.values[block] == -1).all()  # nothing unverified reads as a result
    assert np.isnan(ds.th1dot_plus.values[block]).all()
    with pytest.warns(rimless.sweeps.StoreDamageWarning):
        st = sweep_status(store)
    assert st["done"] == 6 and st["damaged_blocks"] == [block]
    with pytest.warns(rimless.sweeps.StoreDamageWarning, match="recomputing them"):
        again = run_sweep(SMALL, t_end=3.0, n_last=3, chunk_points=2, store=store)
    assert again.attrs["blocks_computed"] == 1
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(again[v].values, ref[v].values, err_msg=v)


def _chunk_files(store):
    return sorted(str(p.relative_to(store)) for p in store.rglob("*")
                  if p.is_file() and not p.name.startswith("."))


def _check_corrupted(small, tmp_path, name, offset, mask):
    """Byte ``offset`` of chunk ``name`` (data, checksums or coordinates) XOR ``mask``:
    loading refuses the store, or names the block as damaged and reads it as not done, or
    reads exactly the data that were written. Never other data as done, never another
    exception."""
    import shutil
    import tempfile
    import warnings

    ref_store, ref = small
    store = Path(tempfile.mkdtemp(dir=tmp_path)) / "s.zarr"  # one per case
    shutil.copytree(ref_store, store)
    f = store / name
    b = bytearray(f.read_bytes())
    b[offset] ^= mask
    f.write_bytes(bytes(b))
    try:
        with warnings.catch_warnings(record=True):
            warnings.simplefilter("always")
            ds = load_sweep(store).load()
    except rimless.ParameterError as exc:
        assert "damaged" in str(exc) or "not a readable sweep store" in str(exc)
        return
    done = ds.done.values.astype(bool)
    for v in DATA_VARS_EXCEPT_TIME + ("wall_time",):
        np.testing.assert_array_equal(ds[v].values[done], ref[v].values[done], err_msg=v)
    for d in ds.dims:
        np.testing.assert_array_equal(ds[d].values, ref[d].values)


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_no_corrupted_byte_is_read_as_a_result(data, small, tmp_path):
    """Any byte of any chunk, any change (a seeded draw)."""
    name = data.draw(st.sampled_from(_chunk_files(small[0])))
    size = (small[0] / name).stat().st_size
    _check_corrupted(small, tmp_path, name, data.draw(st.integers(0, size - 1)),
                     data.draw(st.integers(1, 255)))


# One chunk of every kind the store holds: a per-point float and string variable, the done
# flags, the checksums, a last-steps array, the status (int8, written only where it is not
# the fill value "ok"), the grid and last-step coordinates (uncompressed: raw values). In
# each, the lowest bit of every field of the blosc frame's 16-byte header (version, codec
# version, flags, type size, the raw, block and compressed sizes: a size off by one is the
# subtle case), and the lowest and highest bits of the payload's first, middle and last byte.
# 104 loads (0.3 s of CPU each), against the 400 random ones this replaced: the seeded draw
# of test_no_corrupted_byte_is_read_as_a_result keeps looking at other bytes and values.
_KINDS = ("th1dot_plus", "reason", "done", "checksum", "step_period", "status", "slope",
          "last")
_FLIPS = tuple((at, 0x01) for at in (0, 1, 2, 3, 4, 8, 12)) + tuple(
    (at, mask) for at in (16, "middle", "last") for mask in (0x01, 0x80))


@pytest.mark.slow
@pytest.mark.parametrize("kind", _KINDS)
def test_no_corrupted_byte_of_any_kind_is_read_as_a_result(kind, small, tmp_path):
    names = [n for n in _chunk_files(small[0]) if n.split("/")[0] == kind]
    name = names[len(names) // 2]  # a block in the middle (the only one where there is one)
    size = (small[0] / name).stat().st_size
    assert size > 17, name  # a header and a payload of more than one byte
    for at, mask in _FLIPS:
        offset = {"middle": (16 + size) // 2, "last": size - 1}.get(at, at)
        _check_corrupted(small, tmp_path, name, offset, mask)


def test_a_lost_checksum_chunk_makes_its_block_not_done(small, tmp_path):
    """The checksum is the block's record of completion: without it the block is not done
    (it is what a kill before the last write leaves) and it is recomputed."""
    import shutil

    store = tmp_path / "s.zarr"
    shutil.copytree(small[0], store)
    _chunk(store, "checksum", 3).unlink()
    assert sweep_status(store)["done"] == 6
    assert run_sweep(SMALL, t_end=3.0, n_last=3, chunk_points=2,
                     store=store).attrs["blocks_computed"] == 1


def test_a_second_writer_is_refused(small, tmp_path, capsys):
    from rimless.sweeps.engine import store_lock

    store = tmp_path / "s.zarr"
    with store_lock(store):
        for args in (SMALL_ARGS, SMALL_ARGS):  # creating it, then while it exists
            assert main(["sweep", *args, "--store", str(store)]) == 2
            err = capsys.readouterr().err
            assert f"is in use by process {os.getpid()}" in err and err.count("\n") == 1
    assert not store.exists()
    assert main(["sweep", *SMALL_ARGS, "--store", str(store), "--json"]) == 0


def _race(store, rounds):
    """Two real sweeps started at once on one store, ``rounds`` times: one proceeds, the
    other is refused naming it. The winner stops itself (SIGSTOP) after its first block,
    holding the lock, until the loser has ended, so the two always overlap; it is then
    killed (the next round resumes the store), and in the last round let finish."""
    for i in range(rounds):
        procs = [_cli([*SMALL_ARGS, "--store", str(store), "--json"],
                      env={HOOK: "SIGSTOP:1"}) for _ in range(2)]
        try:
            ended, deadline = None, time.time() + 300
            while ended is None and time.time() < deadline:
                time.sleep(0.05)
                ended = next((p for p in procs if p.poll() is not None), None)
            assert ended is not None, "neither sweep was refused: both proceeded"
            winner = procs[1 - procs.index(ended)]
            out, err = ended.communicate(timeout=60)
            assert ended.returncode == 2, err
            assert err == (f"error: store {str(store)!r} is in use by process {winner.pid}; "
                           "wait for it to finish, or use another --store\n")
            _, status = os.waitpid(winner.pid, os.WUNTRACED)  # until it has stopped itself
            assert os.WIFSTOPPED(status), "the winner ended before its first block"
            if i < rounds - 1:
                winner.kill()
                winner.communicate(timeout=60)
                assert sweep_status(store)["done"] == 2 * (i + 1)  # one block per round
            else:
                winner.send_signal(signal.SIGCONT)
                out, err = winner.communicate(timeout=600)
                assert winner.returncode == 0, err
        finally:
            for p in procs:
                if p.poll() is None:
                    p.kill()
                p.communicate()
    assert sweep_status(store)["done"] == 8


def test_two_sweeps_racing_for_a_new_store(tmp_path, small):
    store = tmp_path / "s.zarr"
    _race(store, 1)
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(load_sweep(store)[v].values, small[1][v].values)


@pytest.mark.slow
def test_two_sweeps_racing_many_rounds(tmp_path, small):
    """Creating the store, then writing it (resuming) three times over."""
    store = tmp_path / "s.zarr"
    _race(store, 4)
    for v in DATA_VARS_EXCEPT_TIME:
        np.testing.assert_array_equal(load_sweep(store)[v].values, small[1][v].values)


def test_only_what_the_program_made_is_removed(tmp_path):
    from rimless.sweeps import engine

    store = tmp_path / "s.zarr"
    users = [tmp_path / "s.zarr.creating", tmp_path / ".s.zarr.creating-0000"]
    for d in users:
        d.mkdir()
        (d / "thesis.tex").write_text("mine")
    ours = tmp_path / ".s.zarr.creating-1111"  # left by a sweep killed while creating
    ours.mkdir()
    (ours / engine._PARTIAL_MARK).write_text(f"{engine._PARTIAL_MARK}: a sweep store ...")
    run_sweep(SMALL, t_end=3.0, n_last=3, chunk_points=2, store=store)
    assert not ours.exists()
    for d in users:
        assert (d / "thesis.tex").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [".s.zarr.lock", "s.zarr", *[d.name for d in users]])


def test_a_folder_that_is_not_a_store_is_left_alone(tmp_path, capsys):
    d = tmp_path / "thesis"
    d.mkdir()
    (d / "a.tex").write_text("mine")
    assert main(["sweep", *SMALL_ARGS, "--store", str(d)]) == 2
    assert "not a readable sweep store" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["thesis"]  # no lock file beside it
    assert [p.name for p in d.iterdir()] == ["a.tex"]


def test_interrupted_creation_leaves_nothing(tmp_path, monkeypatch):
    from rimless.sweeps import engine

    def interrupted(spec, schema):
        raise KeyboardInterrupt  # Ctrl-C while the store is being made

    monkeypatch.setattr(engine, "_template", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(SMALL, t_end=3.0, n_last=3, chunk_points=2, store=tmp_path / "s.zarr")
    assert [p.name for p in tmp_path.iterdir()] == [".s.zarr.lock"]


def test_a_lock_file_not_of_rimless_is_refused_and_kept(tmp_path, capsys):
    lock = tmp_path / ".s.zarr.lock"
    lock.write_text("my notes")
    assert main(["sweep", *SMALL_ARGS, "--store", str(tmp_path / "s.zarr")]) == 2
    assert "is not a lock of rimless" in capsys.readouterr().err
    assert lock.read_text() == "my notes" and not (tmp_path / "s.zarr").exists()


def test_dask_local_cluster_is_bit_identical_to_local(tmp_path):
    distributed = pytest.importorskip("distributed")
    grid = {"slope": [0.1, 0.14, 0.18, 0.22], "k": [300.0, 800.0, 1200.0]}
    local = run_sweep(grid, t_end=22.0, n_last=4, chunk_points=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address="127.0.0.1:0") as cluster:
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
    (["sweep", "--slope", "0.1,0.2", "--workers", "0"], "workers: expected an integer in [1, "),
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
