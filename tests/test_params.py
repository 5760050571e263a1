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
    (lambda: PeriodOptions(p_max=0), "p_max: expected an integer >= 1"),
    (lambda: rimless.simulate(Params(), engine="gpu"), "engine: expected one of"),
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
