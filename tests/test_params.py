"""Parameter defaults and validation at the boundary (API and CLI)."""

import math
import subprocess
import sys

import pytest

import rimless
from rimless import ParameterError, Params, PeriodOptions, SolverOptions
from rimless.cli import main


def test_table_one_defaults():
    p = Params()
    assert (p.m, p.l, p.r1, p.r2, p.rd, p.k, p.c, p.legs, p.g, p.slope) == (
        2.0, 0.25, 0.05, 0.001, 0.045, 500.0, 5.0, 8, 9.81, 0.18)
    assert p.mf == pytest.approx(0.25)
    assert p.th_d == pytest.approx(0.3206, abs=1e-4)
    assert p.alpha == pytest.approx(math.pi / 4)
    assert p.to_dict()["foot_mass"] == 0.25


def test_foot_mass_follows_m_unless_set():
    assert Params(m=4.0).mf == 0.5
    assert Params(m=4.0, foot_mass=0.1).mf == 0.1
    assert Params().replace(m=4.0).mf == 0.5  # replace must not freeze m/8 of the old m


BAD = [
    (dict(m=float("nan")), "m: expected a finite number"),
    (dict(k=float("inf")), "k: expected a finite number"),
    (dict(m=0.0), "m: expected m > 0"),
    (dict(m=-1.0), "m: expected m > 0"),
    (dict(l=0.0), "l: expected l > 0"),
    (dict(r2=0.05), "r2: expected r2 < r1"),
    (dict(r2=0.06), "r2: expected r2 < r1"),
    (dict(rd=0.05), "rd: expected r2 < rd < r1"),
    (dict(rd=0.001), "rd: expected r2 < rd < r1"),
    (dict(rd=0.07), "rd: expected r2 < rd < r1"),
    (dict(k=-1.0), "k: expected k >= 0"),
    (dict(c=-0.1), "c: expected c >= 0"),
    (dict(legs=2), "legs: expected legs >= 3"),
    (dict(l=0.04), "r1: expected a foot smaller than the leg"),
    (dict(slope=1.6), "slope: expected a slope inside (-pi/2, pi/2)"),
    (dict(slope=-1.6), "slope: expected a slope inside (-pi/2, pi/2)"),
    (dict(impact_mass="mid"), "impact_mass: expected one of pre|post"),
    (dict(ankle="free"), "ankle: expected one of compliant|locked"),
    (dict(m=10 ** 400), "m: expected a finite number"),          # OverflowError before
    (dict(k=2 ** 1100), "k: expected a finite number"),
    (dict(slope="0.1"), "slope: expected a finite number"),     # TypeError before
    (dict(c=None), "c: expected a finite number"),
    (dict(foot_mass=True), "foot_mass: expected a finite number or None"),
    (dict(foot_mass=10 ** 400), "foot_mass: expected a finite number or None"),
    (dict(legs=10 ** 6), "legs: expected legs <= 1000"),
    (dict(legs=10 ** 400), "legs: expected legs <= 1000"),
    (dict(legs=4.0), "legs: expected an integer"),
]


@pytest.mark.parametrize("kw,msg", BAD)
def test_bad_params_raise_with_message(kw, msg):
    with pytest.raises(ParameterError) as exc:
        Params(**kw)
    assert msg in str(exc.value)
    assert "received" in str(exc.value)


@pytest.mark.parametrize("call,msg", [
    (lambda: rimless.simulate(Params(), t_end=0.0), "t_end: expected a finite number > 0"),
    (lambda: rimless.simulate(Params(), t_end=-3.0), "t_end: expected a finite number > 0"),
    (lambda: SolverOptions(rtol=0.0), "rtol: expected a finite number > 0"),
    (lambda: SolverOptions(atol=-1e-6), "atol: expected a finite number > 0"),
    (lambda: SolverOptions(max_step=0.0), "max_step: expected a finite number > 0"),
    (lambda: PeriodOptions(p_max=0), "p_max: expected an integer in [1, "),
    (lambda: rimless.simulate(Params(), engine="gpu"), "engine: expected one of"),
    # huge integers overflowed, wrong types raised TypeError (issue 13)
    (lambda: rimless.simulate(Params(), t_end=10 ** 400), "t_end: expected a finite number"),
    (lambda: rimless.simulate(Params(), t_end="1"), "t_end: expected a finite number"),
    (lambda: rimless.simulate(Params(), dense=10 ** 400), "dense: expected a finite number"),
    (lambda: rimless.simulate(Params(), initial_rate=10 ** 400), "initial_rate: expected"),
    (lambda: rimless.simulate(Params(), initial_rate="5"), "initial_rate: expected"),
    (lambda: rimless.simulate(Params(), y0=["a"] * 8), "y0: expected 8 numbers"),
    (lambda: rimless.simulate(Params(), engine=["fast"]), "engine: expected one of"),
    (lambda: rimless.simulate(Params(), solver={"rtol": 1}),
     "solver: expected a SolverOptions"),
    (lambda: PeriodOptions(p_max=2 ** 64), "p_max: expected an integer"),
    (lambda: PeriodOptions(min_steps=10 ** 30), "min_steps: expected an integer"),
    (lambda: SolverOptions(rtol=10 ** 400), "rtol: expected a finite number > 0"),
    (lambda: SolverOptions(max_step_time="5"), "max_step_time: expected a finite number"),
    (lambda: SolverOptions(max_steps=2 ** 63 - 1), "max_steps: expected an integer in [1, "),
    (lambda: SolverOptions(max_steps=2 ** 64), "max_steps: expected an integer in [1, "),
    (lambda: SolverOptions(max_steps=0), "max_steps: expected an integer in [1, "),
    (lambda: SolverOptions(max_steps=5.0), "max_steps: expected an integer in [1, "),
    (lambda: SolverOptions(max_substeps=0), "max_substeps: expected an integer in [1, "),
    (lambda: SolverOptions(constraint_tol=0.0), "constraint_tol: expected a finite number"),
    (lambda: SolverOptions(energy_tol=float("inf")), "energy_tol: expected a finite number"),
    (lambda: PeriodOptions(transient=10 ** 400), "transient: expected a finite number"),
    (lambda: PeriodOptions(max_extension="3"), "max_extension: expected a finite number"),
    (lambda: rimless.find_orbit(rimless.CompliantStepMap(), [math.nan, 5.0, 5.0]),
     "guess: expected finite section coordinates"),
    (lambda: rimless.find_orbit(rimless.CompliantStepMap(), ["a", 5.0, 5.0]),
     "guess: expected 3 numbers"),
])
def test_bad_simulator_input(call, msg):
    with pytest.raises(ParameterError, match="received") as exc:
        call()
    assert msg in str(exc.value)


CLI_BAD = [
    (["--m", "nan"], "m: expected a finite number"),
    (["--m", "0"], "m: expected m > 0"),
    (["--l", "0"], "l: expected l > 0"),
    (["--r2", "0.06"], "r2: expected r2 < r1"),
    (["--rd", "0.05"], "rd: expected r2 < rd < r1"),
    (["--k", "-1"], "k: expected k >= 0"),
    (["--c", "-1"], "c: expected c >= 0"),
    (["--legs", "2"], "legs: expected legs >= 3"),
    (["--l", "0.03"], "r1: expected a foot smaller than the leg"),
    (["--slope", "2"], "slope: expected a slope inside"),
    (["--t-end", "0"], "t_end: expected a finite number > 0"),
    (["--rtol", "0"], "rtol: expected a finite number > 0"),
    (["--atol", "-1"], "atol: expected a finite number > 0"),
    (["--k", "abc"], "Invalid value for '--k'"),
    (["--ankle", "free"], "Invalid value for '--ankle'"),
]


@pytest.mark.parametrize("args,msg", CLI_BAD)
def test_cli_bad_input_one_line_exit_2(args, msg, capsys):
    assert main(["simulate", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert msg in err
    assert "Traceback" not in err


def test_cli_entry_point_exit_code():
    proc = subprocess.run([sys.executable, "-m", "rimless", "simulate", "--rd", "0.2"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.strip().splitlines() == [
        "error: rd: expected r2 < rd < r1, strictly inside (0.001, 0.05) [m], received 0.2"]


def test_huge_values_are_shown_short():
    """A rejected 10^400 is named in the message, not printed with its 401 digits."""
    with pytest.raises(ParameterError) as exc:
        Params(m=10 ** 400)
    assert len(str(exc.value)) < 200 and "characters" in str(exc.value)


def test_largest_accepted_budgets_run():
    """The largest accepted max_steps is exact in the kernel's float64 settings and does
    not overflow (2**63 - 1 used to wrap and report ok with 0 steps)."""
    r = rimless.simulate(Params(), 1.0, solver=SolverOptions(max_steps=10 ** 9))
    assert r.ok and r.steps.n > 3
