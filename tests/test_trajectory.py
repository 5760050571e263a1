"""Trajectories as data (issue 26): named columns with units, ``to_pandas``,
``to_xarray``, ``plot_trajectory`` and ``rimless simulate --dense --csv --plot``."""

import numpy as np
import pandas as pd
import pytest

from rimless import Params, SimplestParams, models, simulate
from rimless.cli import main


@pytest.fixture(scope="module")
def run():
    # 1 s at Table I, slope 0.18: five steps, sampled every 2 ms
    return simulate(Params(), t_end=1.0, dense=2e-3)


def test_trajectory_columns_are_the_models_states(run):
    tr = run.trajectory
    spec = models.get("compliant")
    assert tr.names == spec.state_names
    assert tr.th1dot is tr["th1dot"] or np.array_equal(tr.th1dot, tr.y[:, 6])
    np.testing.assert_array_equal(tr["th1"], tr.y[:, spec.state_names.index("th1")])
    assert tr.unit("t") == "s" and tr.unit("th1dot") == "rad/s" and tr.unit("x") == "m"
    with pytest.raises(KeyError, match="expected one of t, step, x"):
        tr["nope"]


def test_to_pandas(run):
    tr = run.trajectory
    df = tr.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == len(tr.t)
    assert list(df.columns) == ["t", "step", *tr.names]
    np.testing.assert_array_equal(df["th2dot"].to_numpy(), tr.y[:, 7])
    np.testing.assert_array_equal(df["step"].to_numpy(), tr.step)
    assert df.attrs["units"]["th1"] == "rad" and df.attrs["units"]["t"] == "s"
    # the samples agree with the per-step records: each step's last sample is its
    # pre-impact state (the engine writes both from the same event location)
    last = df.groupby("step").tail(1).iloc[:run.steps.n]
    np.testing.assert_allclose(last["th1dot"].to_numpy(), run.steps.th1dot_minus,
                               rtol=0, atol=1e-12)


def test_to_xarray_has_units(run):
    ds = run.trajectory.to_xarray()
    assert ds.sizes["sample"] == len(run.trajectory.t)
    assert ds["th1dot"].attrs["units"] == "rad/s" and ds["t"].attrs["units"] == "s"
    assert set(ds.data_vars) == set(run.trajectory.names)


def test_other_models_name_their_columns():
    tr = simulate(SimplestParams(), t_end=5.0, dense=0.05).trajectory
    assert tr.names == ("theta", "phi", "thetadot", "phidot")
    assert tr.unit("t") == "sqrt(l/g)"
    assert tr.to_pandas().columns[2] == "theta"


def test_scipy_engine_names_its_columns_too():
    tr = simulate(Params(), t_end=0.3, dense=5e-3, engine="scipy").trajectory
    assert tr.names[:4] == ("x", "z", "th1", "th2") and tr.unit("th2dot") == "rad/s"


def test_plot_trajectory(run, tmp_path):
    from rimless.plotting import plot_trajectory

    fig = plot_trajectory(run.trajectory, tmp_path / "t.png", names=["th1", "th1dot"])
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel() == "th1dot [rad/s]"
    assert (tmp_path / "t.png").stat().st_size > 10_000
    with pytest.raises(KeyError):
        plot_trajectory(run.trajectory, names=["th9"])


def test_simulate_dense_csv_plot(tmp_path, capsys):
    csv, png = tmp_path / "tr.csv", tmp_path / "tr.png"
    assert main(["simulate", "--t-end", "1", "--dense", "0.002", "--csv", str(csv),
                 "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    ref = simulate(Params(), t_end=1.0, dense=2e-3).trajectory
    assert f"trajectory       {len(ref.t)} samples every 0.002 s" in out
    df = pd.read_csv(csv)
    assert list(df.columns[:4]) == ["t [s]", "step", "x [m]", "z [m]"]
    assert "th1dot [rad/s]" in df.columns
    # the CSV holds the API's samples exactly (pandas writes the shortest round trip)
    # the file's 17 digits read exactly by numpy's parser (pandas' default C parser rounds
    # the last bit in the versions the lowest-versions job installs)
    exact = np.loadtxt(csv, delimiter=",", skiprows=1)
    col = list(df.columns).index("th1dot [rad/s]")
    np.testing.assert_array_equal(exact[:, col], ref["th1dot"])
    assert png.stat().st_size > 10_000


def test_simulate_csv_needs_dense(tmp_path, capsys):
    assert main(["simulate", "--csv", str(tmp_path / "tr.csv")]) == 2
    assert "expected --dense" in capsys.readouterr().err
    assert not (tmp_path / "tr.csv").exists()


def test_gait_is_an_object_after_a_fall():
    res = simulate(Params(slope=0.02), t_end=5.0)
    assert res.status.value == "fell_back"
    assert res.gait.kind == "failed" and res.gait.period is None and res.period is None
    assert res.gait.describe() == "no gait (fell_back: the run failed)"
    ref = simulate(Params(slope=0.02), t_end=5.0, engine="scipy")
    assert ref.gait.kind == "failed"
