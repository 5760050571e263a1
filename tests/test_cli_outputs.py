"""Outputs written atomically and safely, and the command line's last loose ends (issue 25,
items 3 and 8).

Item 3: an output path is checked at parse time but written after the computation; a
file or a symlink made at that name meanwhile is refused (exit 1, one line), never
overwritten nor followed. The race is made deterministic by creating the file from inside
the writer, just before it writes (another process doing it at that instant).

Item 8: every failure one line with exit 1 or 2: a file name too long, a full disk,
``--match-tol -1`` refused before computing, conflicting options refused, a store name
that leaves no room for its build folder.
"""

import errno
import os
import time

import pandas as pd
import pytest

from rimless.cli import main

ORBIT = ["orbit", "--model", "rigid"]


@pytest.fixture
def racing_csv(monkeypatch):
    """``DataFrame.to_csv`` that first runs ``race()`` (set by the test)."""
    orig = pd.DataFrame.to_csv
    hook = {"race": lambda: None}

    def to_csv(self, path=None, *a, **k):
        hook["race"]()
        return orig(self, path, *a, **k)

    monkeypatch.setattr(pd.DataFrame, "to_csv", to_csv)
    return hook


def _one_line(err: str) -> bool:
    return len(err.strip().splitlines()) == 1


def test_file_made_meanwhile_is_not_overwritten(tmp_path, racing_csv, capsys):
    out = tmp_path / "orbit.csv"
    racing_csv["race"] = lambda: out.write_text("theirs")
    assert main([*ORBIT, "--csv", str(out)]) == 1
    err = capsys.readouterr().err
    assert out.read_text() == "theirs"
    assert _one_line(err) and "appeared while" in err and "(a bug" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["orbit.csv"]  # no temporary left


def test_symlink_made_meanwhile_is_not_followed(tmp_path, racing_csv, capsys):
    out, victim = tmp_path / "orbit.csv", tmp_path / "victim.txt"
    victim.write_text("precious")
    racing_csv["race"] = lambda: out.symlink_to(victim)
    assert main([*ORBIT, "--csv", str(out)]) == 1
    assert victim.read_text() == "precious" and out.is_symlink()
    # with --force the name is replaced (the link itself), never written through
    out.unlink()
    assert main([*ORBIT, "--csv", str(out), "--force"]) == 0
    assert victim.read_text() == "precious" and not out.is_symlink()
    assert "fixed_point" in out.read_text() or "thdot_plus" in out.read_text()


def test_output_written_whole_with_usual_permissions(tmp_path):
    out = tmp_path / "orbit.csv"
    assert main([*ORBIT, "--csv", str(out)]) == 0
    assert pd.read_csv(out).shape[0] >= 1
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0600


def test_plot_written_atomically_and_refused_meanwhile(tmp_path, monkeypatch):
    """The figures' writer (``plotting.figures.save``) under a claim without --force."""
    pytest.importorskip("matplotlib")
    from rimless import _outputs
    from rimless.plotting.figures import save, subplots

    fig, ax = subplots()
    ax.plot([0, 1], [0, 1])
    out = tmp_path / "f.png"
    _outputs.claim(out, replace=False)
    try:
        out.write_bytes(b"theirs")
        with pytest.raises(_outputs.OutputExists):
            save(fig, out)
        assert out.read_bytes() == b"theirs"
        out.unlink()
        save(fig, out)
        assert out.read_bytes()[:4] == b"\x89PNG"
    finally:
        _outputs.release()
    save(fig, out)  # unclaimed (the API): replaced, as before


def test_long_file_name_refused_at_parse(tmp_path, capsys):
    """A 300-character name exited 1 "unexpected OSError" (ENAMETOOLONG)."""
    assert main([*ORBIT, "--csv", str(tmp_path / ("a" * 300 + ".csv"))]) == 2
    err = capsys.readouterr().err
    assert _one_line(err) and "unexpected" not in err
    assert main([*ORBIT, "--csv", str(tmp_path / ("b" * 300) / "x.csv")]) == 2
    assert _one_line(capsys.readouterr().err)


def test_full_disk_is_not_a_bug(tmp_path, racing_csv, capsys):
    def full():
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp_path / "o.csv"))

    racing_csv["race"] = full
    assert main([*ORBIT, "--csv", str(tmp_path / "o.csv")]) == 1
    err = capsys.readouterr().err
    assert _one_line(err) and "No space left on device" in err
    assert "unexpected" not in err and "(a bug" not in err
    assert not list(tmp_path.iterdir())


def test_match_tol_refused_before_computing(tmp_path, capsys):
    t0 = time.process_time()
    rc = main(["basins", "--model", "rigid", "--axis", "thdot=0.2:3:0.0005",
               "--match-tol", "-1", "--no-shoot"])
    assert rc == 2 and "match_tol: expected" in capsys.readouterr().err
    # 5,600 points were simulated before the check (seconds of CPU); now none
    assert time.process_time() - t0 < 1.0


@pytest.mark.parametrize("args, msg", [
    (["sweep", "--status", "S.zarr", "--slope", "0.1,0.2"], "--status: expected alone"),
    (["sweep", "--status", "S.zarr", "--workers", "2"], "--status: expected alone"),
    (["continue", "--param", "slope", "--slope", "0.2", "--from", "0.1", "--to", "0.2"],
     "--param slope and --slope"),
    (["bifurcation", "--param", "slope", "--slope", "0.2", "--from", "0.1", "--to", "0.2"],
     "--param slope and --slope"),
    (["continue2", "--param", "c", "--from", "5", "--to", "2", "--param2", "slope",
      "--from2", "0.1", "--to2", "0.2", "--c", "3"], "--param c and --c"),
    (["design", "--target", "speed=1", "--vary", "slope", "--slope", "0.2", "--from", "0.1",
      "--to", "0.2"], "--vary slope and --slope"),
    (["basins", "--fix", "th1=-0.27", "--fix", "th2dot=-12", "--axis", "th1dot=3:4:0.5",
      "--vary", "c=1.8,2", "--c", "2"], "--vary c and --c"),
    (["sweep", "--slope", "0.1,0.2", "--workers", "1", "--dask-workers", "2"],
     "--workers and --dask-workers"),
    (["basins", "--fix", "th1=-0.27", "--fix", "th2dot=-12", "--axis", "th1dot=3:4:0.5",
      "--workers", "1", "--dask-workers", "2"], "--workers and --dask-workers"),
])
def test_conflicting_options_refused(tmp_path, monkeypatch, capsys, args, msg):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert _one_line(err) and msg in err
    assert not list(tmp_path.iterdir())


def test_store_name_without_room_for_its_build_folder(tmp_path, monkeypatch, capsys):
    """A name that fits NAME_MAX but whose ``.S.creating-XXXXXXXX`` does not: refused at
    parse time (it failed after the first block, "unexpected OSError")."""
    monkeypatch.chdir(tmp_path)
    name = "s" * 240 + ".zarr"
    assert main(["sweep", "--model", "rigid", "--slope", "0.1,0.2", "--store", name]) == 2
    assert _one_line(capsys.readouterr().err)
    assert not list(tmp_path.iterdir())


def test_failed_store_creation_leaves_nothing(tmp_path, monkeypatch, capsys):
    """A write that fails while the store is built (a full disk) leaves no hidden
    ``.S.creating-*`` folder, and reads as the machine's error, not a bug."""
    import xarray as xr

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(xr.Dataset, "to_zarr", full)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--model", "rigid", "--slope", "0.1,0.2", "--t-end", "1",
                 "--store", "S.zarr"]) == 1
    err = capsys.readouterr().err
    assert _one_line(err) and "No space left" in err and "(a bug" not in err
    assert [p.name for p in tmp_path.iterdir() if "creating" in p.name] == []
