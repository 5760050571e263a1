"""Hostile command lines (issue 13: the review's 24 invocations, in
``shared/reviews/cli-hostile-inputs.md``; issue 9 sections 3 and 4): bad input gives exit 2
and one line before any computation, a failed analysis exit 1, nothing is overwritten
without ``--force`` and no folder is created.

"Before any computation" is tested by making the compiled engine impossible to load
(``no_engine``): a command that starts simulating before it checks its input then fails
with exit 1 instead of 2. The few checks that need a fresh process (import cost, memory
bound) run in a subprocess.
"""

import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rimless
from rimless.cli import main
from rimless.hybrid.params import ParameterError

SRC = str(Path(rimless.__file__).resolve().parents[1])
BIF2 = ["bifurcation", "--param", "slope", "--from", "0.1", "--to", "0.2", "--num", "2",
        "--t-end", "0.5"]
SWEEP2 = ["sweep", "--slope", "0.1,0.2", "--t-end", "0.5"]
CONT = ["continue", "--param", "c", "--from", "5", "--to", "4.99", "--max-points", "3"]


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    """The review's scratch folder: a regular file ``afile``, outputs that already exist,
    and a grid file of bytes that are not UTF-8."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x\n")
    for name in ("existing.gif", "existing.png", "existing.csv"):
        (tmp_path / name).write_bytes(b"the user's data")
    (tmp_path / "binary.toml").write_bytes(bytes(range(255, -1, -1)) * 4)
    return tmp_path


@pytest.fixture
def no_engine(monkeypatch):
    """Loading the compiled engine raises ImportError from here on (every simulation,
    step map and batch goes through it)."""
    from rimless.hybrid import compiled

    def refuse(spec):
        raise ImportError("the compiled engine is blocked in this test")

    monkeypatch.setattr(compiled, "engine", refuse)


@pytest.fixture
def bounded_memory():
    """At most 4 GiB more address space for the test: a missing size check (the review's
    7.45 GiB ``--num 1e9``) fails at once with MemoryError instead of exhausting a shared
    machine."""
    status = Path("/proc/self/status")
    if not status.is_file():
        yield
        return
    size = next(int(line.split()[1]) * 1024 for line in status.read_text().splitlines()
                if line.startswith("VmSize:"))
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (size + (4 << 30), hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else b"<dir>")
            for p in sorted(folder.rglob("*"))}


def _one_error_line(capsys, msg: str) -> str:
    cap = capsys.readouterr()
    assert cap.err.startswith("error: ") and cap.err.count("\n") == 1, cap.err
    assert msg in cap.err, cap.err
    return cap.err


# ---- the review's invocations (and a few neighbours): exit 2, one line, nothing touched --
HOSTILE = [
    (["orbit", "--period", "100000000000000000000"], "period: expected an integer >= 1 and <="),
    (["continue", "--param", "c", "--from", "5", "--to", "4", "--period", str(10 ** 20)],
     "period: expected an integer >= 1 and <="),
    (CONT + ["--plot", "afile/x.png"], "afile' is a file, not a folder"),
    (CONT + ["--plot", "branch.txt"], "expected a .png, .pdf or .svg file"),
    (CONT + ["--csv", "branch.txt"], "expected a .csv file"),
    (CONT + ["--plot", "existing.png"], "exists; pass --force"),
    (["bifurcation", "--param", "slope", "--from", "0.1", "--to", "0.2", "--num",
      "1000000000", "--t-end", "0.1"], "num: expected an integer >= 1 and <= 1000000"),
    (["bifurcation", "--param", "slope", "--values", "0:1:1e-9"], "expected at most"),
    (["bifurcation", "--param", "impact_mass", "--values", "pre,post"],
     "expected a numeric parameter"),
    (BIF2 + ["--csv", "afile/x.csv"], "afile' is a file, not a folder"),
    (BIF2 + ["--csv", "nodir/sub/x.csv"], "does not exist (rimless creates no folders)"),
    (BIF2 + ["--csv", "afile"], "expected a .csv file"),
    (BIF2 + ["--csv", "existing.csv"], "exists; pass --force"),
    (BIF2 + ["--plot", "x.jpgg"], "expected a .png, .pdf or .svg file"),
    (BIF2 + ["--n-last", "100000000"], "n_last: expected an integer >= 1 and <= 10000"),
    (["paper", "--quick", "--out", "afile/p"], "afile' is a file, not a folder"),
    (["paper", "--quick", "--out", "afile"], "is a file, expected a folder"),
    (["paper", "--quick", "--out", "/proc/rimless_out"], "cannot write into '/proc'"),
    (["animate", "--seconds", "0.2", "--out", "afile/w.gif"], "afile' is a file, not a folder"),
    (["animate", "--seconds", "1e9", "--out", "w.gif"], "expected at most 100000"),
    (["animate", "--start", "1e300", "--out", "w.gif"], "start + seconds: expected at most"),
    (["animate", "--seconds", "0.2", "--out", "existing.gif"], "exists; pass --force"),
    (["sweep", "--grid", "binary.toml"], "expected a UTF-8 TOML text file"),
    (SWEEP2 + ["--n-last", "100000000"], "n_last: expected an integer >= 1 and <= 10000"),
    (SWEEP2 + ["--scheduler", "notaurl"], "expected an address like tcp://HOST:PORT"),
    (SWEEP2 + ["--scheduler", "tcp://127.0.0.1:notaport"], "expected an address like"),
    # one above the bound (not 10^5: run against old code, that would start 10^5 processes)
    (SWEEP2 + ["--dask-workers", str(4 * (os.cpu_count() or 1) + 1)],
     "dask_workers: expected an integer >= 1 and <="),
    (SWEEP2 + ["--store", "afile/s.zarr"], "afile' is a file, not a folder"),
    (SWEEP2 + ["--store", "afile"], "is a file, expected a folder"),
    (SWEEP2 + ["--store", "nodir/s.zarr"], "does not exist"),
    (["plot-sweep", ".", "--x", "slope", "--y", "k", "--out", "afile/m.png"],
     "afile' is a file, not a folder"),
    (["plot-sweep", ".", "--x", "slope", "--y", "k", "--out", "existing.png"],
     "exists; pass --force"),
]


@pytest.mark.parametrize("args,msg", HOSTILE, ids=[" ".join(a)[:60] for a, _ in HOSTILE])
def test_bad_input_exits_2_before_computing(args, msg, scratch, no_engine, bounded_memory,
                                            capsys):
    if "/proc/rimless_out" in args and not Path("/proc").is_dir():
        pytest.skip("no /proc on this system")
    before = _snapshot(scratch)
    assert main(args) == 2
    _one_error_line(capsys, msg)
    assert _snapshot(scratch) == before  # nothing created, nothing overwritten


def test_unreachable_scheduler_fails_within_10_s_naming_it(scratch, no_engine,
                                                           bounded_memory, capsys):
    t0 = time.perf_counter()
    assert main(SWEEP2 + ["--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert time.perf_counter() - t0 < 10.0  # the review measured 32.7 s
    _one_error_line(capsys, "127.0.0.1:1")


def test_no_folder_is_created(tmp_path, no_engine, bounded_memory, capsys):
    """The review's ``--plot /nonexistent/x.png`` created /nonexistent/ (after computing)."""
    for args in (CONT + ["--plot", str(tmp_path / "nonexistent" / "x.png")],
                 BIF2 + ["--csv", str(tmp_path / "a" / "b" / "x.csv")],
                 ["animate", "--out", str(tmp_path / "nonexistent" / "w.gif")],
                 ["paper", "--out", str(tmp_path / "nonexistent" / "paper")]):
        assert main(args) == 2
        _one_error_line(capsys, "does not exist")
    assert list(tmp_path.iterdir()) == []


def _run(code: str, timeout: float = 60.0, memory: int = 4 << 30):
    """``code`` in a fresh interpreter with an address-space limit (so that a missing size
    check fails at once with MemoryError instead of swapping); returns (rc, stdout, stderr,
    CPU seconds of the child). The CPU time is the child's own (``os.wait4`` on its pid):
    RUSAGE_CHILDREN would also count any other child of the test process reaped meanwhile
    (an earlier test's server or worker), which made the bound fail under a full run."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    with tempfile.TemporaryFile("w+") as fo, tempfile.TemporaryFile("w+") as fe:
        p = subprocess.Popen([sys.executable, "-c", code], stdout=fo, stderr=fe, text=True,
                             preexec_fn=limit,
                             env={**os.environ, "PYTHONPATH": SRC, "OPENBLAS_NUM_THREADS": "1",
                                  "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"})  # BLAS
        timer = threading.Timer(timeout, p.kill)
        timer.start()
        try:
            _, status, usage = os.wait4(p.pid, 0)
        finally:
            timer.cancel()
        p.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        if p.returncode == -9:
            raise subprocess.TimeoutExpired(code, timeout)
        fo.seek(0)
        fe.seek(0)
        out, err = fo.read(), fe.read()
    return p.returncode, out, err, usage.ru_utime + usage.ru_stime


def test_unknown_plot_suffix_exits_2_in_under_3_s(tmp_path):
    """``--plot x.jpgg`` exits 2 without importing the engines (numba) or computing. The
    bound is on the child's CPU time, which the load of other processes does not inflate
    (wall time on an idle machine is about the same, ~1 s; the review measured a traceback
    after the whole computation)."""
    code = ("import sys; from rimless.cli import main; "
            f"rc = main(['continue', '--param', 'c', '--from', '5', '--to', '4', '--plot', "
            f"{str(tmp_path / 'x.jpgg')!r}]); "
            "print(rc, 'numba' in sys.modules, 'matplotlib' in sys.modules)")
    rc, out, err, cpu = _run(code)
    assert (rc, out.split()) == (0, ["2", "False", "False"]), err
    assert err.count("\n") == 1 and "expected a .png, .pdf or .svg file" in err
    assert cpu < 3.0


@pytest.mark.parametrize("argv,msg", [
    (["simulate", "--legs", "100000000000000000000000000", "--t-end", "1"], "legs"),
    (["simulate", "--legs", "1000000000", "--t-end", "1"], "legs"),
    (["sweep", "--slope", "0.0:0.999:0.001", "--k", "1:1000:1", "--c", "0.001:1:0.001",
      "--t-end", "0.1"], "grid: 1e+09 points"),
])
def test_sizes_are_refused_up_front(argv, msg):
    """Sizes that used to end in MemoryError after 15-90 s: one line and exit 2 at once,
    under a 4 GiB address-space limit."""
    rc, out, err, cpu = _run(f"import sys; from rimless.cli import main; "
                             f"sys.exit(main({argv!r}))", timeout=60)
    assert rc == 2, err[-500:]
    assert err.startswith("error: ") and err.count("\n") == 1 and msg in err, err[-500:]
    assert cpu < 10.0


def test_dense_sampling_is_bounded(bounded_memory):
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match="dense: .* samples, expected at most"):
        rimless.simulate(rimless.Params(), 1e4, dense=1e-7)
    assert time.perf_counter() - t0 < 1.0  # refused before the simulation


@pytest.mark.parametrize("kw,field", [
    (dict(t_end=10 ** 400), "t_end"), (dict(dense=10 ** 400), "dense"),
    (dict(initial_rate=10 ** 400), "initial_rate"), (dict(initial_rate="5"), "initial_rate"),
    (dict(initial_rate=float("nan")), "initial_rate"), (dict(y0="abc"), "y0"),
    (dict(y0=[10 ** 400] * 8), "y0"), (dict(solver=3), "solver"), (dict(period=3), "period"),
])
def test_simulate_api_bad_input_names_the_field(kw, field, no_engine):
    """These raised OverflowError, TypeError or AttributeError (issue 13's API fuzz)."""
    with pytest.raises(ParameterError) as err:
        rimless.simulate(rimless.Params(), **{"t_end": 1.0, **kw})
    named, _, rest = str(err.value).partition(":")
    assert field in named and rest.startswith(" expected"), str(err.value)


# ---- overwriting: only with --force, and the paper's own folder by its rule -------------
def test_force_overwrites_and_paper_refreshes_its_own_folder(scratch, monkeypatch, capsys):
    import rimless.experiments.paper.run as paper_mod

    calls = []

    class _Out:
        files, timings = ["run.json"], {"total": 0.0}

    monkeypatch.setattr(paper_mod, "run_paper", lambda out, **kw: calls.append(out) or _Out)
    mine = scratch / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    assert main(["paper", "--out", "mine"]) == 2  # a folder of the user's
    _one_error_line(capsys, "pass --force to write into it")
    assert main(["paper", "--out", "mine", "--force"]) == 0
    old = scratch / "old"
    old.mkdir()
    (old / "run.json").write_text("{}")  # an earlier paper: refreshed without --force
    assert main(["paper", "--out", "old"]) == 0
    assert main(["paper", "--out", "new"]) == 0  # a new folder (created by run_paper)
    assert calls == ["mine", "old", "new"]
    capsys.readouterr()

    import rimless.analysis as gait

    monkeypatch.setattr(gait, "bifurcation_diagram",
                        lambda param, values, **kw: _diagram(param, values, kw["n_last"]))
    assert main(BIF2 + ["--csv", "existing.csv", "--force"]) == 0
    assert pd.read_csv("existing.csv").shape[0] == 2
    assert main(["--help"]) == 0 and "--force" in capsys.readouterr().out


def _diagram(param, values, n_last):
    """A bifurcation diagram of the real layout (a BatchResult) without simulating."""
    from rimless import BatchResult

    fields = ("th1_plus", "th1dot_plus", "th2dot_plus", "step_period", "t1_minus_t2")
    summary = pd.DataFrame([{param: v, "sweep": "forward", "status": "ok", "class": "period-2",
                             "period": 2} for v in values])
    last = np.broadcast_to((np.arange(n_last) % 2.0)[None, :, None],
                           (len(summary), n_last, len(fields)))
    return BatchResult(summary, last, fields, (param,))


# ---- exit codes: 1 when the analysis fails, nothing finished is lost ----------------------
def test_failed_orbit_and_stalled_continuation_exit_1_with_the_reason(capsys):
    """``orbit --slope 0.05``: the wheel rolls back, there is no orbit; ``continue`` from
    there stops at its first point and says why without --json."""
    assert main(["orbit", "--slope", "0.05"]) == 1
    cap = capsys.readouterr()
    assert cap.err.startswith("error: no periodic orbit") and cap.err.count("\n") == 1
    assert "fixed point" not in cap.out  # never print a fixed point that is not one
    assert main(["continue", "--slope", "0.05", "--param", "c", "--from", "5", "--to",
                 "4"]) == 1
    cap = capsys.readouterr()
    assert "stopped at its first point" in cap.err and "rolls back" in cap.err
    assert cap.err.count("\n") == 1 and "no_start" in cap.out


def test_unexpected_error_is_one_line_and_keeps_finished_output(scratch, monkeypatch,
                                                                capsys):
    import rimless.analysis as gait
    import rimless.plotting.figures as plots

    monkeypatch.setattr(gait, "bifurcation_diagram",
                        lambda param, values, **kw: _diagram(param, values, kw["n_last"]))

    def broken(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(plots, "plot_bifurcation", broken)
    assert main(BIF2 + ["--csv", "t.csv", "--plot", "t.png", "--json"]) == 1
    cap = capsys.readouterr()
    assert cap.err == ("error: unexpected RuntimeError: disk on fire (a bug: please report "
                       "it; RIMLESS_TRACEBACK=1 shows where)\n")
    assert len(json.loads(cap.out)["values"]) == 2  # the table was printed and written
    assert pd.read_csv("t.csv").shape[0] == 2


# ---- plot-sweep --sel selects exactly or refuses -----------------------------------------
def test_plot_sweep_selects_exactly_or_lists_the_values(tmp_path, monkeypatch, capsys):
    import rimless.plotting.figures as plots
    from rimless.sweeps import run_sweep

    store = tmp_path / "s.zarr"
    run_sweep({"slope": [0.15, 0.2], "k": [300, 800], "c": [3.0, 4.0]}, t_end=0.3,
              n_last=2, store=store)
    picked = []
    monkeypatch.setattr(plots, "plot_sweep_maps",
                        lambda ds, x, y, sel, out: picked.append(dict(sel)))
    base = ["plot-sweep", str(store), "--x", "slope", "--y", "k"]
    assert main(base + ["--sel", "c=3.5", "--out", str(tmp_path / "m.png")]) == 2
    _one_error_line(capsys, "--sel c=3.5: not a value of the sweep; c takes 3, 4")
    assert main(base + ["--sel", "c=4", "--out", str(tmp_path / "m.png")]) == 0
    assert picked == [{"c": 4.0}]


# ---- one range syntax, one n_last default, one section vocabulary ------------------------
def test_range_syntax_includes_stop_only_within_round_off():
    from rimless.sweeps.grid import parse_values

    assert parse_values("slope", "0.1:0.3:0.1") == [0.1, 0.2, 0.3]  # 1.9999999999999998 steps
    assert parse_values("slope", "0:1:0.4") == [0.0, 0.4, 0.8]  # 1.2 was included before
    assert parse_values("k", "300:800:250") == [300.0, 550.0, 800.0]
    assert parse_values("legs", "4:9:2") == [4, 6, 8]


def test_bifurcation_values_and_n_last_default(monkeypatch, capsys):
    import rimless.analysis as gait
    import rimless.cli as cli
    import rimless.sweeps as sweeps

    got = {}

    def fake_diagram(param, values, **kw):
        got["values"], got["bif_n_last"] = list(values), kw["n_last"]
        return _diagram(param, values, kw["n_last"])

    monkeypatch.setattr(gait, "bifurcation_diagram", fake_diagram)
    assert main(["bifurcation", "--param", "c", "--values", "2:4:0.5", "--json"]) == 0
    assert got["values"] == [2.0, 2.5, 3.0, 3.5, 4.0]
    d = json.loads(capsys.readouterr().out)
    assert [v["value"] for v in d["values"]] == got["values"]
    assert {"th1_plus", "th1dot_plus", "th2dot_plus"} <= set(d["values"][0])
    assert d["values"][0]["period"] == 2
    assert main(["bifurcation", "--param", "c", "--values", "4,2,3"]) == 0
    assert got["values"] == [2.0, 3.0, 4.0]
    capsys.readouterr()
    assert main(["bifurcation", "--param", "c", "--values", "2,3", "--from", "1"]) == 2
    _one_error_line(capsys, "expected one of them, received both")
    assert main(["bifurcation", "--param", "c"]) == 2
    _one_error_line(capsys, "expected --values SPEC or both --from and --to")

    def fake_sweep(dims, **kw):
        got["sweep_n_last"] = kw["n_last"]
        raise KeyboardInterrupt

    monkeypatch.setattr(sweeps, "run_sweep", fake_sweep)
    with pytest.raises(SystemExit):
        main(["sweep", "--slope", "0.1,0.2"])
    assert got["sweep_n_last"] == got["bif_n_last"] == cli.N_LAST


def _toy_branch():
    """A period-1 branch with a period-doubling point and its period-2 child."""
    from rimless.analysis.continuation import Bifurcation, Branch, BranchPoint

    mu = np.array([-0.5 + 0.1j, -0.5 - 0.1j, 0.01])
    s = np.array([0.1, 4.7, -9.0])
    root = Branch("c", 1, points=[BranchPoint(v, s + v, mu, 1, (s + v)[None, :])
                                  for v in (3.0, 2.9)])
    root.bifurcations = [Bifurcation("period-doubling", 2.95, s, np.array([-1.0, 0.2, 0.0]), 1)]
    child = Branch("c", 2, points=[BranchPoint(2.9, s, mu, 2, np.stack([s, s + 1]))])
    root.children = [child]
    root.status, root.reason = "ok", "reached c = 2.9"
    return root


def test_continue_and_orbit_tables_name_the_section_and_multipliers(tmp_path, monkeypatch,
                                                                    capsys):
    import rimless.analysis as gait

    monkeypatch.setattr(gait, "continue_orbit", lambda *a, **k: _toy_branch())
    csv = tmp_path / "b.csv"
    assert main(["continue", "--param", "c", "--from", "3", "--to", "2.9", "--json",
                 "--csv", str(csv)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [len(p["orbit"]) for p in d["points"]] == [1, 1, 2]  # every point of the orbit
    assert set(d["points"][2]["orbit"][1]) == {"th1_plus", "th1dot_plus", "th2dot_plus"}
    assert d["points"][0]["th1dot_plus"] == pytest.approx(7.7)
    df = pd.read_csv(csv)
    assert list(df.kind) == ["point", "point", "period-doubling", "point", "point"]
    assert list(df.orbit_point) == [0, 0, 0, 0, 1]
    assert {"th1_plus", "th1dot_plus", "th2dot_plus", "mu1_re", "mu1_im", "mu1_abs",
            "mu3_abs", "spectral_radius"} <= set(df.columns)
    np.testing.assert_allclose(df.mu1_abs[0], abs(-0.5 + 0.1j), rtol=1e-15)
    np.testing.assert_allclose(df.th2dot_plus[4], -8.0, rtol=1e-15)

    # a real period-2 orbit (slope 0.13, c 2.5: issue 9's example)
    assert main(["orbit", "--slope", "0.13", "--c", "2.5", "--period", "2", "--json",
                 "--csv", str(tmp_path / "o.csv")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["coords"] == ["th1_plus", "th1dot_plus", "th2dot_plus"] and d["period"] == 2
    # float() on the text of the real columns: exact on every pandas (the parser of older
    # ones may be an ulp off, and the values are compared exactly with the json)
    real = [*d["coords"], *(f"mu{j}_{part}" for j in (1, 2, 3) for part in ("re", "im"))]
    o = pd.read_csv(tmp_path / "o.csv", converters=dict.fromkeys(real, float))
    assert list(o.orbit_point) == [0, 1] and (o.period == 2).all()
    np.testing.assert_array_equal(o[["th1_plus", "th1dot_plus", "th2dot_plus"]].to_numpy(),
                                  np.array(d["orbit"]))
    assert abs(o.th1dot_plus[0] - o.th1dot_plus[1]) > 0.05  # two distinct points
    mu = [complex(*m) for m in d["multipliers"]]
    for j, m in enumerate(mu, start=1):
        assert (o[f"mu{j}_re"][0], o[f"mu{j}_im"][0]) == (m.real, m.imag)
        np.testing.assert_allclose(o[f"mu{j}_abs"][0], abs(m), rtol=1e-15)


def test_simulate_json_has_the_section_coordinates(capsys):
    assert main(["simulate", "--t-end", "2", "--json"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    res = rimless.simulate(rimless.Params(), 2.0)
    assert len(steps) == res.steps.n > 3
    for j, name in enumerate(("th1_plus", "th1dot_plus", "th2dot_plus")):
        assert [st[name] for st in steps] == res.steps.section[:, j].tolist()


# ---- --model package.module:ATTRIBUTE (issue 23, item 4) ---------------------------------
@pytest.mark.parametrize("model, said", [
    ("no_such_package.model:SPEC", "importing no_such_package.model failed "
                                   "(ModuleNotFoundError: No module named 'no_such_package')"),
    ("rimless.models.simplest.model:NOPE", "module rimless.models.simplest.model has no "
                                           "attribute 'NOPE'"),
    ("rimless.models.simplest.model:THETA_START", "a float, not a ModelSpec"),
    ("rimless.models.simplest.model:SimplestParams", "a type, not a ModelSpec"),
    ("a:b:c", "received 'a:b:c'"),
    ("rimless.models.simplest.model:", "': not dotted Python names"),
    ("not a path:SPEC", "': not dotted Python names"),
])
@pytest.mark.parametrize("command", ["simulate", "orbit", "lyapunov", "sweep", "animate"])
def test_a_bad_model_path_is_one_line_exit_2(command, model, said, no_engine, capsys):
    """Expected vs received, before any computation (``no_engine``), also for --help."""
    for extra in ([], ["--help"]):
        assert main([command, "--model", model, *extra]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith("error: model: expected package.module:ATTRIBUTE naming a "
                              "ModelSpec, received ") and said in err


def test_an_unknown_model_name_lists_the_models_and_the_path_form(no_engine, capsys):
    assert main(["orbit", "--model", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "expected one of compliant" in err
    assert "package.module:ATTRIBUTE, received 'nosuch'" in err


@pytest.mark.parametrize("argv, said", [
    (["simulate", "--model", "simplest", "--start", "0.2"],
     "start: expected 2 comma-separated finite numbers (theta, thetadot), received '0.2'"),
    (["orbit", "--start", "0.2,x,1"], "start: expected 3 comma-separated finite numbers"),
    (["lyapunov", "--model", "rigid", "--start", "nan"], "(thdot), received 'nan'"),
    (["simulate", "--model", "rigid", "--start", "3", "--initial-rate", "3"],
     "--start and --initial-rate: expected one of them, received both"),
])
def test_a_bad_start_is_one_line_exit_2(argv, said, no_engine, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err, err
