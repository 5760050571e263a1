"""Shared fixtures: the expensive 30 s reference runs are computed once per session."""

import os
import resource
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import rimless

np.seterr(divide="raise", over="raise", invalid="raise")  # an overflow or 0/0 is a bug

# Fixtures whose first use costs 30-100 s (30 s reference runs on the scipy engine, the whole
# quick paper run): a test that uses one is slow, so `pytest -m "not slow"` stays a quick
# loop; the full run (plain `pytest`) runs them all.
SLOW_FIXTURES = frozenset({"run_018", "run_013", "paper_dir"})


# Under pytest-xdist (the README's `-n 2 --dist loadgroup`): each test file is one group
# (run on one worker, so a module fixture such as the quick paper run is computed once), and
# the four files sharing the session's 30 s reference runs are one group (each computed
# once). The groups start heaviest first, so that the last test to finish is a short one;
# the order is only a schedule (measured with `pytest -n 2 --durations=100`, a test's CPU s
# under load: test_fuzz_entries 229, test_sweeps 213, test_compile_copies 185, test_paper
# 163, test_fast 81, test_period 66, test_explore 49), never a dependency between tests.
REFERENCE_RUNS = frozenset({"run_018", "run_013"})
HEAVY_FIRST = ("test_fuzz_entries", "test_compile_copies", "test_sweeps", "test_paper",
               "reference-runs", "test_fast", "test_period", "test_explore", "test_fuzz",
               "test_dask_backend", "test_physical", "test_readme", "test_continuation2")


def _group(item) -> str:
    if REFERENCE_RUNS & set(getattr(item, "fixturenames", ())) or item.module.__name__ in (
            "test_energy", "test_gait", "test_model", "test_simulate"):
        return "reference-runs"
    return item.module.__name__


def _loadgroup(config) -> bool:
    """Whether this process is the controller or a worker of ``--dist loadgroup``. The groups
    are read from the workers' items, and a worker runs with ``dist`` "no" and ``loadgroup``
    True: testing ``dist`` alone marked the controller's items only, so no group reached the
    scheduler and every test was its own (a file's module fixtures computed on both workers,
    the quick paper run twice; seen in a toy suite and in the README command's durations)."""
    return getattr(config.option, "dist", "no") == "loadgroup" or bool(
        getattr(config.option, "loadgroup", False))


def pytest_configure(config):
    if getattr(config.option, "dist", "no") == "loadgroup":
        # the groups in HEAVY_FIRST's order, not xdist's default of the most tests first (a
        # one-test group of 90 s, test_compile_copies, then ran last, alone)
        config.option.loadscopereorder = False


@pytest.hookimpl(tryfirst=True)  # before xdist reads the xdist_group marks
def pytest_collection_modifyitems(config, items):
    for item in items:
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
    if _loadgroup(config):
        rank = {g: i for i, g in enumerate(HEAVY_FIRST)}
        for item in items:
            item.add_marker(pytest.mark.xdist_group(_group(item)))
        items.sort(key=lambda it: rank.get(_group(it), len(rank)))  # stable: file order kept


@pytest.fixture(scope="session")
def run_018():
    """Table I, slope 0.18, 30 s, paper solver settings, sampled every 1 ms (reference)."""
    return rimless.simulate(rimless.Params(slope=0.18), t_end=30.0, dense=1e-3,
                            engine="scipy")


@pytest.fixture(scope="session")
def run_013():
    """Table I, slope 0.13, 30 s, paper solver settings (reference path)."""
    return rimless.simulate(rimless.Params(slope=0.13), t_end=30.0, engine="scipy")


def step_samples(res, k):
    """Trajectory samples of step k (post-impact start .. pre-impact end)."""
    sel = res.trajectory.step == k
    return res.trajectory.t[sel], res.trajectory.y[sel]


# ---- the engines, built once per test run -----------------------------------------------
# Before any test (in the controller under xdist, whose workers then load them), every
# registered model's engines are compiled or loaded by `rimless warmup` (the walk, the batch,
# the step map's), two models at a time, so that no test pays a compile inside its own time
# and two workers never compile one engine twice; the summary reports it apart. Tests that
# test compiling itself use their own empty RIMLESS_CACHE_DIR and still compile.
# RIMLESS_TEST_WARMUP=0 skips it.
_WARMUP: dict = {}


def pytest_sessionstart(session):
    if hasattr(session.config, "workerinput"):
        return  # an xdist worker: the controller has warmed the engines
    if os.environ.get("RIMLESS_TEST_WARMUP", "1") == "0" or session.config.option.collectonly:
        return  # (RIMLESS_TEST_WARMUP=0: a quick loop on one file that needs few engines)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()

    def warm(model):
        done = subprocess.run([sys.executable, "-m", "rimless", "warmup", "--model", model],
                              capture_output=True, text=True, env=dict(os.environ))
        return model, done.returncode, done.stderr.count("compiling the fast engine")

    with ThreadPoolExecutor(2) as pool:
        got = list(pool.map(warm, rimless.available_models()))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    _WARMUP.update(wall=time.perf_counter() - t0, got=got,
                   cpu=after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not _WARMUP:
        return
    compiled = sum(n for _, _, n in _WARMUP["got"])
    failed = [m for m, rc, _ in _WARMUP["got"] if rc != 0]
    terminalreporter.write_line(
        f"engines: {len(_WARMUP['got'])} models warmed before the tests in "
        f"{_WARMUP['wall']:.0f} s ({_WARMUP['cpu']:.0f} s CPU; {compiled} engine entries "
        f"compiled, the rest loaded from the cache)"
        + (f"; warmup FAILED for {', '.join(failed)}" if failed else ""))
