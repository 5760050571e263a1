"""Sweep stores in the conventions (issue 26.4) and their metadata under the checksum
(issue 25.6): consolidated metadata, CF attributes per variable, NaN for what a failed point
does not have; an edited attribute, fill value, chunking or dtype refused in one line."""

import json
import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest

import rimless
from rimless.sweeps import load_sweep, run_sweep

GRID = {"slope": [0.02, 0.15], "k": [300.0, 800.0]}  # slope 0.02 falls back (test_sweeps)
KW = dict(t_end=3.0, n_last=3, chunk_points=2)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("conv") / "s.zarr"
    run_sweep(GRID, store=path, **KW)
    return path


def _copy(store, tmp_path):
    dst = tmp_path / "s.zarr"
    shutil.copytree(store, dst)
    return dst


def test_open_zarr_without_warning_with_units_and_nan_for_failed_points(store):
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_zarr(store)
        codes = json.loads(ds.attrs["status_codes"])
        # statuses as CF flags
        assert ds.status.attrs["flag_meanings"].split() == codes
        assert list(ds.status.attrs["flag_values"]) == list(range(len(codes)))
        # units and long_name per variable (text variables have no units)
        for name, var in ds.data_vars.items():
            assert var.attrs.get("long_name"), name
            if var.dtype.kind != "U" and "flag_meanings" not in var.attrs:
                assert "units" in var.attrs, name
        assert ds.step_speed_mean.attrs["units"] == "m/s"
        assert ds.step_period.attrs["units"] == "s" and ds.th1dot_plus.attrs["units"] == "rad/s"
        assert ds.normal_force_min.attrs["units"] == "N"
        st = ds.status.values
        fell = st == codes.index("fell_back")
        assert fell[0].all() and (st[1] == 0).all()
        # a fallen point has no gait: no mean speed or period over one
        assert np.isnan(ds.step_speed_mean.values[fell]).all()
        assert np.isnan(ds.step_period_mean.values[fell]).all()
        assert np.isfinite(ds.step_speed_mean.values[~fell]).all()
        # ... but the steps it took are data it has
        assert np.isfinite(ds.th1dot_plus.values[fell]).all()
        # the bookkeeping says what it is
        assert "bookkeeping" in ds.done.attrs["long_name"]
        assert "bookkeeping" in ds.checksum.attrs["long_name"]
        assert "done and checksum" in ds.attrs["bookkeeping"]
        assert int(load_sweep(store).done.sum()) == 4


def _edit_attrs(path, **changes):
    """Change root attributes both in .zattrs and in the consolidated copy (as a careful
    hand would), so that only the checksums can tell."""
    za = json.loads((path / ".zattrs").read_text())
    za.update(changes)
    (path / ".zattrs").write_text(json.dumps(za))
    if (path / ".zmetadata").exists():
        zm = json.loads((path / ".zmetadata").read_text())
        zm["metadata"][".zattrs"] = za
        (path / ".zmetadata").write_text(json.dumps(zm))


def _edit_array(path, var, **changes):
    za = json.loads((path / var / ".zarray").read_text())
    za.update(changes)
    (path / var / ".zarray").write_text(json.dumps(za))
    if (path / ".zmetadata").exists():
        zm = json.loads((path / ".zmetadata").read_text())
        zm["metadata"][f"{var}/.zarray"] = za
        (path / ".zmetadata").write_text(json.dumps(zm))


def _spec_edited(p):
    spec = json.loads(json.loads((p / ".zattrs").read_text())["spec"])
    spec["t_end"] = 30.0
    _edit_attrs(p, spec=json.dumps(spec, sort_keys=True))


def _codes_reversed(p):
    codes = json.loads(json.loads((p / ".zattrs").read_text())["status_codes"])
    _edit_attrs(p, status_codes=json.dumps(codes[::-1]))


DAMAGE = {
    "spec": (_spec_edited, "the attribute 'spec'"),
    "status_codes": (_codes_reversed, "the attribute 'status_codes'"),
    "fill_value": (lambda p: _edit_array(p, "step_speed_mean", fill_value=0.0),
                   "the metadata of 'step_speed_mean'"),
    "chunks": (lambda p: _edit_array(p, "status", chunks=[2, 1]), "the metadata of 'status'"),
    "dtype": (lambda p: _edit_array(p, "step_speed_mean", dtype="<f4"),
              "the metadata of 'step_speed_mean'"),
    "zattrs_only": (lambda p: (p / ".zattrs").write_text(json.dumps(
        {**json.loads((p / ".zattrs").read_text()), "status_codes": "[]"})),
        "the attribute 'status_codes'"),
}


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_damaged_metadata_is_refused_in_one_line(kind, store, tmp_path):
    path = _copy(store, tmp_path)
    spoil, named = DAMAGE[kind]
    spoil(path)
    with pytest.raises(rimless.ParameterError, match="is damaged") as exc:
        load_sweep(path)
    assert named in str(exc.value)
    with pytest.raises(rimless.ParameterError, match="is damaged"):  # resuming: refused too
        run_sweep(GRID, store=path, **KW)


@pytest.mark.parametrize("kind", ["status_codes", "dtype", "chunks", "fill_value"])
def test_cli_names_metadata_damage_without_noise(kind, store, tmp_path):
    path = _copy(store, tmp_path)
    DAMAGE[kind][0](path)
    p = subprocess.run([sys.executable, "-m", "rimless", "sweep", "--status", str(path)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "is damaged" in lines[0], p.stderr
    assert "unexpected" not in p.stderr and "asyncio" not in p.stderr


def test_a_store_of_an_earlier_version_still_loads_and_resumes(store, tmp_path):
    """No .zmetadata and no metadata_checksums: read (and resumed) as before."""
    path = _copy(store, tmp_path)
    (path / ".zmetadata").unlink()
    za = json.loads((path / ".zattrs").read_text())
    del za["metadata_checksums"]
    (path / ".zattrs").write_text(json.dumps(za))
    assert int(load_sweep(path).done.sum()) == 4
    assert run_sweep(GRID, store=path, **KW).attrs["blocks_computed"] == 0


def test_resumed_writes_keep_the_metadata_sealed(store, tmp_path):
    """A block recomputed on resume writes chunks only: the metadata still match."""
    path = _copy(store, tmp_path)
    for f in (path / "checksum").iterdir():
        if not f.name.startswith("."):
            f.unlink()  # every block not done
    ds = run_sweep(GRID, store=path, **KW)
    assert ds.attrs["blocks_computed"] == 2
    assert int(load_sweep(path).done.sum()) == 4
