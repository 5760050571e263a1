"""``rimless simulate``: summary, JSON, and agreement with the API; ``--model`` and the
model options generated from each model's params dataclass."""

import dataclasses
import json
import subprocess
import sys
from typing import Literal

import click
import numpy as np
import pytest

import rimless
from rimless.cli import main


def test_simulate_summary(capsys):
    assert main(["simulate", "--slope", "0.18", "--t-end", "30"]) == 0
    out = capsys.readouterr().out
    for word in ("status", "period", "step period", "step speed", "radius range",
                 "min normal force", "last th1dot+"):
        assert word in out
    assert "ok" in out and "5.018154" in out and "0.204893" in out


def test_simulate_json_matches_api(capsys):
    args = ["simulate", "--slope", "0.2", "--k", "800", "--c", "4", "--rd", "0.04",
            "--t-end", "3", "--json"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    d = json.loads(out)
    assert {"status", "reason", "period", "params", "steps"} <= set(d)
    assert d["status"] == "ok" and d["period"] is None  # 3 s is inside the transient
    assert d["params"]["k"] == 800 and d["params"]["foot_mass"] == 0.25
    assert set(rimless.Params.field_names()) <= set(d["params"])
    res = rimless.simulate(rimless.Params(slope=0.2, k=800, c=4, rd=0.04), 3.0)
    assert len(d["steps"]) == res.steps.n > 5
    keys = {"t", "th1dot_plus", "step_period", "step_speed", "r_min", "r_max",
            "normal_force_min"}
    for i, step in enumerate(d["steps"]):
        assert keys <= set(step)
        assert step["t"] == res.steps.t[i]
        assert step["th1dot_plus"] == res.steps.th1dot_plus[i]
        assert step["normal_force_min"] == res.steps.normal_force_min[i]


def test_simulate_json_period_and_options(capsys):
    assert main(["simulate", "--t-end", "30", "--json", "--impact-mass", "post",
                 "--impact-velocity", "rigid"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert isinstance(d["period"], int)
    assert d["params"]["impact_mass"] == "post" and d["params"]["impact_velocity"] == "rigid"


def test_failure_is_a_status_not_an_error(capsys):
    assert main(["simulate", "--slope", "0.02", "--initial-rate", "0.8", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "fell_back" and d["period"] is None


@pytest.mark.parametrize("argv", [["--help"], ["simulate", "--help"]])
def test_help(argv, capsys):
    assert main(argv) == 0
    assert "Usage" in capsys.readouterr().out


# ---- --model and the options generated from a params dataclass ---------------------------
@dataclasses.dataclass(frozen=True)
class _Toy(rimless.hybrid.params.ParamsBase):
    """A toy walker.

    - ``span`` [m]: leg span, at most 2. Default 1.
    - ``legs`` [-]: number of legs, >= 3.
    - ``kind``: "a" (first) or "b" (second).
    - ``locked``: hold the ankle.
    """

    span: float = 1.0
    legs: int = 4
    kind: Literal["a", "b"] = "a"
    locked: bool = False
    extra: float | None = dataclasses.field(default=None,
                                            metadata={"help": "extra mass", "unit": "kg"})


def test_options_come_from_the_dataclass_fields():
    """Names, click types, defaults, help and units of each field (a field added, renamed or
    retyped in a params class changes its option with it)."""
    from rimless.cli._models import grid_options, value_options

    opts = {o.name: o for o in value_options(_Toy)}
    assert list(opts) == [f.name for f in dataclasses.fields(_Toy)]
    assert opts["span"].opts == ["--span"] and opts["span"].type is click.FLOAT
    # a field's help is the first sentence of its own bullet (its bounds with it), a
    # choice's the whole bullet (every choice explained)
    assert opts["span"].default == 1.0 and opts["span"].help == "leg span, at most 2 [m]"
    assert opts["legs"].type is click.INT and opts["legs"].help == "number of legs, >= 3"
    assert list(opts["kind"].type.choices) == ["a", "b"]
    assert opts["kind"].help == '"a" (first) or "b" (second)'
    assert opts["locked"].is_flag and opts["locked"].secondary_opts == ["--no-locked"]
    assert opts["extra"].default is None and opts["extra"].help == "extra mass [kg]"
    assert [o.name for o in grid_options(_Toy)] == list(opts)
    assert all(o.default is None and o.metavar == "SPEC" for o in grid_options(_Toy))


@pytest.fixture
def toy_registry(monkeypatch):
    """The registry's compliant wheel beside the toy model (the CLI reads the registry
    through ``_registry``): the options of two models, whatever else is registered."""
    import types

    import rimless.cli._models as cm
    from rimless import models

    toy = types.SimpleNamespace(name="toy", params_type=_Toy, section_names=("q",))
    monkeypatch.setattr(cm, "_registry", lambda: {"compliant": models.get("compliant"),
                                                  "toy": toy})
    return toy


@pytest.mark.parametrize("model", ["compliant", "toy"])
def test_each_model_offers_exactly_its_fields(model, toy_registry, capsys):
    from rimless.cli._models import model_spec

    cls = model_spec(model).params_type
    assert main(["simulate", "--model", model, "--help"]) == 0
    out = capsys.readouterr().out
    offered = {w.split()[0] for w in out.splitlines() if w.strip().startswith("--")}
    fields = {"--" + n.replace("_", "-") for n in cls.field_names()}
    assert fields <= offered
    other = {"--span", "--extra"} if model == "compliant" else {"--k", "--rd", "--slope"}
    assert not other & offered
    assert "[compliant|toy]" in out  # --model lists the registry's models


@pytest.mark.parametrize("argv", [
    ["simulate", "--model", "toy", "--k", "800"],
    ["orbit", "--model", "toy", "--no-kink-events"],
    ["bifurcation", "--model", "toy", "--rd", "0.04", "--param", "span", "--values", "1"],
    ["sweep", "--model", "toy", "--k", "300,800", "--span", "1,2"],
    ["simulate", "--span", "1.5"],
    ["continue", "--locked", "--param", "c", "--from", "5", "--to", "4"],
])
def test_an_option_of_another_model_is_refused_by_name(argv, toy_registry, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: --")
    model = argv[argv.index("--model") + 1] if "--model" in argv else "compliant"
    owner = "toy" if model == "compliant" else "compliant"
    assert f"expected an option of the {model} model" in err
    assert f"received a parameter of the {owner} model" in err


def test_model_params_reach_the_engine_entry_points(toy_registry, monkeypatch, capsys):
    """``--model toy --span 1.5``: simulate gets the toy's params, sweep the toy's spec with
    the grid over its own fields, bifurcation the toy's values and base (the entry points
    stubbed: the toy has no engine)."""
    import rimless.hybrid.simulate as sim
    import rimless.sweeps as sweeps

    got = {}

    def fake_simulate(params, t_end, **kw):
        got["simulate"] = params
        raise KeyboardInterrupt  # stop here: the stub has no result to print

    monkeypatch.setattr(sim, "simulate", fake_simulate)
    assert main(["simulate", "--model", "toy", "--span", "1.5", "--legs", "6", "--locked",
                 "--kind", "b"]) == 130
    assert got["simulate"] == _Toy(span=1.5, legs=6, locked=True, kind="b")

    def fake_sweep(dims, **kw):
        got["sweep"] = dims, kw["fixed"], kw["model"]
        raise KeyboardInterrupt

    monkeypatch.setattr(sweeps, "run_sweep", fake_sweep)
    with pytest.raises(SystemExit):
        main(["sweep", "--model", "toy", "--span", "1:2:0.5", "--legs", "6"])
    dims, fixed, model = got["sweep"]
    assert dims == {"span": [1.0, 1.5, 2.0]} and fixed == {"legs": 6} and model is toy_registry

    import rimless.analysis as analysis

    def fake_diagram(param, values, **kw):
        got["diagram"] = param, list(values), kw["base"]
        raise KeyboardInterrupt

    monkeypatch.setattr(analysis, "bifurcation_diagram", fake_diagram)
    assert main(["bifurcation", "--model", "toy", "--param", "legs", "--values", "4:8:2",
                 "--span", "2"]) == 130  # the values parsed as the toy's (integer) field
    assert got["diagram"] == ("legs", [4, 6, 8], _Toy(span=2.0))
    capsys.readouterr()


def test_no_model_field_shadows_a_command_option(toy_registry):
    """A params field named like a command's own option (bifurcation's --mode, --period ...)
    would take its value: refused when the command is built, naming both."""
    import dataclasses as dc

    from rimless.cli import cli

    @dc.dataclass(frozen=True)
    class Clash(rimless.hybrid.params.ParamsBase):
        mode: float = 1.0

    for name, command in cli.commands.items():
        ctx = click.Context(command)
        command.get_params(ctx)  # the registry's models and the toy: no clash
        if name == "bifurcation":
            toy_registry.params_type = Clash
            ctx.meta["rimless.model"] = "toy"
            with pytest.raises(TypeError, match="field mode of the toy model"):
                command.get_params(ctx)
            toy_registry.params_type = _Toy


def test_every_registered_model_simulates_from_the_command_line(capsys):
    """Each model the registry has: ``simulate --model NAME --json`` is the API's run
    (the JSON section keys are the model's section names + ``_plus``)."""
    from rimless import models

    for name in models.available():
        try:
            spec = models.get(name)
        except rimless.ParameterError:
            continue  # not on the engine yet: not offered (test_each_model_offers...)
        assert main(["simulate", "--model", name, "--t-end", "3", "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        res = rimless.simulate(spec.params_type(), 3.0)
        assert (d["status"], d["reason"]) == (res.status.value, res.reason), name
        assert len(d["steps"]) == res.steps.n, name  # (a walker may fall from the start)
        for j, key in enumerate(f"{n}_plus" for n in spec.section_names):
            assert [s[key] for s in d["steps"]] == res.steps.section[:, j].tolist()


def test_plotting_leaves_the_users_backend_and_figures_alone(tmp_path):
    """A notebook's backend and open pyplot figures survive rimless's figures (which used
    to call matplotlib.use("Agg")). In a fresh process: the backend is chosen once."""
    code = f"""
import matplotlib
matplotlib.use("svg")
import matplotlib.pyplot as plt
import numpy as np
mine = plt.figure()
from rimless.analysis import Branch
from rimless.analysis.continuation import BranchPoint
from rimless.plotting.figures import plot_branch
b = Branch("slope", 1)
for x in (0.1, 0.2):
    b.points.append(BranchPoint(x, np.array([0.0, x, 0.0]), np.array([0.5, 0.1, 0.1]), 1))
fig = plot_branch(b, {str(tmp_path / "b.png")!r})
print(matplotlib.get_backend(), plt.get_fignums(),
      fig in [plt.figure(n) for n in plt.get_fignums()])
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.split() == ["svg", "[1]", "False"]
    assert (tmp_path / "b.png").stat().st_size > 1000


def test_orbit_of_the_rigid_wheel_is_its_closed_form(capsys):
    """``orbit --model rigid``: the fixed point thd+ = sqrt(eta^2 K / (1 - eta^2)) and the
    multiplier eta^2 of the rigid wheel's stride map w+^2 -> eta^2 (w+^2 + K) (eta = cos
    alpha for rg = 0, K = 4 g sin(slope) sin(alpha/2) / l). The map is integrated to 1e-10
    (the analysis solver), so 1e-8 is a margin of 100 over the integration error."""
    import math

    assert main(["orbit", "--model", "rigid", "--slope", "0.2", "--legs", "10", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    alpha = 2 * math.pi / 10
    eta2 = math.cos(alpha) ** 2
    K = 4 * 9.81 * math.sin(0.2) * math.sin(alpha / 2) / 0.25
    assert d["status"] == "converged" and d["coords"] == ["thdot_plus"]
    assert d["fixed_point"][0] == pytest.approx(math.sqrt(eta2 * K / (1 - eta2)), rel=1e-8)
    assert d["multipliers"][0][0] == pytest.approx(eta2, rel=1e-8)
    assert d["params"]["legs"] == 10 and "rg" in d["params"]


# ---- any model on every command (issue 23, item 4) ----------------------------------------
# test_external_model's hopper (v_{k+1} = e v_k + kick: the fixed point kick / (1 - e), the
# multiplier e, hop time 2 v / g) by its import path: a model the package has never seen.
HOPPER = "test_external_model:SPEC"
# Garcia et al.'s long-period gait at gamma = 0.009 (test_simplest.GARCIA)
GARCIA = (0.2003109005, -0.1998324730)


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_a_model_by_its_import_path_is_the_registered_one(capsys):
    """``--model rimless.models.simplest.model:SPEC`` is ``--model simplest``: the same
    spec, options and output, byte for byte."""
    args = ["orbit", "--gamma", "0.009", "--period", "1", "--json"]
    assert main([*args, "--model", "rimless.models.simplest.model:SPEC"]) == 0
    by_path = capsys.readouterr().out
    assert main([*args, "--model", "simplest"]) == 0
    assert capsys.readouterr().out == by_path
    d = json.loads(by_path)
    assert d["status"] == "converged"
    np.testing.assert_allclose(d["fixed_point"], GARCIA, atol=1e-8)


@pytest.mark.parametrize("start", [None, "0.2,-0.2"])
def test_orbit_of_the_simplest_walker_finds_its_period_without_period(start, capsys):
    """Without --period the brute-force run lasts the model's duration (300 time units,
    ~75 of its steps; 30 s were 7 steps: "too short"), from the model's start (its gait
    estimate) or from the fixed start of its initial state (--start 0.2,-0.2)."""
    from rimless.models.simplest.model import SPEC

    assert SPEC.t_end == 300.0 and SPEC.time_unit == "sqrt(l/g)"
    argv = ["orbit", "--model", "simplest", "--gamma", "0.009", "--json"]
    assert main(argv + ([] if start is None else ["--start", start])) == 0
    d = _json(capsys)
    assert d["brute_force"].startswith("ok: period 1"), d["brute_force"]
    assert d["status"] == "converged" and d["period"] == 1 and d["stable"]
    np.testing.assert_allclose(d["fixed_point"], GARCIA, atol=1e-8)


def test_the_simplest_walkers_start_is_its_gait_at_every_slope():
    """``start_section``: the period-1 gait's series in gamma^(1/3), within 1e-7 of Newton's
    fixed point from the stable band to the chaotic one; at 0.0185 the fixed start of
    ``initial_state`` (theta 0.2, the gait at 0.009) falls at its second step, the
    declared start walks on (the cause of ``lyapunov --gamma 0.0185`` falling)."""
    from rimless.analysis import StepMap, find_orbit
    from rimless.models.simplest.model import SPEC
    from rimless.models.simplest.params import SimplestParams

    for gamma in (0.001, 0.009, 0.0185):
        m = StepMap(SimplestParams(gamma=gamma))
        s = SPEC.start_section(m.params)
        o = find_orbit(m, s, 1, tol=1e-12, multipliers=False)
        assert o.converged and np.max(np.abs(o.fixed_point - s)) < 1e-7, gamma
    m = StepMap(SimplestParams(gamma=0.0185))
    fixed = SPEC.initial_state(m.params, SPEC.initial_rate)[list(SPEC.section)]
    assert m.iterate(fixed, 200).status == "fell_forward"  # (its own status: issue 23)
    assert m.iterate(SPEC.start_section(m.params), 200).ok


def test_lyapunov_of_the_simplest_walker_in_its_chaotic_band(capsys):
    """``lyapunov --model simplest --gamma 0.0185``: from the last step of the brute-force
    run from the model's start, a positive exponent (0.19 per step, test_simplest)."""
    assert main(["lyapunov", "--model", "simplest", "--gamma", "0.0185", "--n", "150",
                 "--json"]) == 0
    d = _json(capsys)
    assert 0.05 < d["exponents"][0] < 0.4 and d["coords"] == ["theta", "thetadot"]
    assert main(["lyapunov", "--model", "simplest", "--gamma", "0.0185", "--n", "150",
                 "--start", ",".join(map(str, d["start"])), "--json"]) == 0
    assert _json(capsys)["exponents"] == d["exponents"]  # --start: the same start


@pytest.mark.parametrize("argv, check", [
    (["simulate", "--e", "0.3", "--json"],
     lambda d: d["period"] == 1 and abs(d["steps"][-1]["v_plus"] - 2 / 0.7) < 1e-9),
    (["simulate", "--start", "1.0", "--t-end", "3", "--json"],
     lambda d: abs(d["steps"][0]["v_plus"] - (0.5 * 1.0 + 2.0)) < 1e-9),
    (["orbit", "--e", "0.3", "--json"],
     lambda d: abs(d["fixed_point"][0] - 2 / 0.7) < 1e-8
     and abs(d["multipliers"][0][0] - 0.3) < 1e-6),
    (["continue", "--param", "e", "--from", "0.3", "--to", "0.4", "--max-points", "4",
      "--json"], lambda d: all(abs(p["v_plus"] - 2 / (1 - p["e"])) < 1e-8
                               for p in d["points"])),
    (["continue", "--param", "e", "--from", "0.3", "--to", "0.4", "--max-points", "4",
      "--start", "1.5", "--json"], lambda d: len(d["points"]) >= 2),
    (["bifurcation", "--param", "e", "--values", "0.3,0.5", "--json"],
     lambda d: [r["class"] for r in d["values"]] == ["period-1", "period-1"]),
    (["lyapunov", "--e", "0.5", "--n", "50", "--json"],
     lambda d: abs(d["exponents"][0] - np.log(0.5)) < 1e-6),
    (["basins", "--axis", "v=1:3:1", "--json"],
     lambda d: [a["name"] for a in d["attractors"]] == ["period-1"]),
    (["design", "--target", "step_period=1", "--vary", "kick", "--json"],
     lambda d: abs(d["solutions"][0]["value"] - 9.81 * 0.5 / 2) < 1e-6),
    (["design", "--target", "step_period=1", "--vary", "kick", "--start", "3", "--json"],
     lambda d: abs(d["solutions"][0]["value"] - 9.81 * 0.5 / 2) < 1e-6),
    (["sweep", "--e", "0.3,0.5", "--json"], lambda d: d["period"] == {"1": 2}),
])
def test_a_model_defined_outside_the_package_on_every_command(argv, check, capsys):
    """``--model test_external_model:SPEC``: the hopper's closed forms through every
    analysis command (v* = kick / (1 - e), multiplier e, exponent log e, the kick of a
    step period T: T g (1 - e) / 2), its params' fields as the options."""
    assert main([argv[0], "--model", HOPPER, *argv[1:]]) == 0
    assert check(_json(capsys))


def test_an_outside_model_without_a_curve_or_a_drawing_says_so(capsys):
    """continue2 runs (no period doubling on the hopper's branch: exit 1 with the reason);
    animate refuses a model that declares no drawing, in one line, exit 2."""
    assert main(["continue2", "--model", HOPPER, "--param", "e", "--from", "0.3", "--to",
                 "0.5", "--param2", "kick", "--from2", "1", "--to2", "3", "--json"]) == 1
    assert "no period-doubling point" in capsys.readouterr().err
    assert main(["animate", "--model", HOPPER, "--out", "never.gif"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ModelSpec.geometry" in err and "hopper" in err


@pytest.mark.parametrize("command", ["simulate", "orbit", "continue", "continue2",
                                     "bifurcation", "lyapunov", "basins", "design", "sweep",
                                     "animate"])
def test_every_command_offers_an_outside_models_fields(command, capsys):
    assert main([command, "--model", HOPPER, "--help"]) == 0
    out = capsys.readouterr().out
    offered = {w.split()[0] for w in out.splitlines() if w.strip().startswith("--")}
    assert {"--e", "--kick", "--stride", "--g"} <= offered
    assert not {"--slope", "--gamma", "--k"} & offered
    assert "package.module:ATTRIBUTE" in out


def test_durations_and_units_are_the_models_in_help(capsys):
    """The simplest walker's durations (its declaration, not the CLI's) and time unit."""
    assert main(["orbit", "--model", "simplest", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "simulated time [sqrt(l/g)] [default: 300.0]" in out
    assert "before the gait is classified [sqrt(l/g)] [default: 100.0]" in out
    assert "--start THETA,THETADOT" in out
    assert main(["sweep", "--model", "simplest", "--help"]) == 0
    assert "(the model's: 300)" in " ".join(capsys.readouterr().out.split())
    assert main(["orbit", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "simulated time [s] [default: 30.0]" in out and "TH1,TH1DOT,TH2DOT" in out


@pytest.mark.parametrize("model", ["simplest", "rigid"])
def test_a_model_that_declares_its_drawing_is_animated(model, tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "walk.gif"
    assert main(["animate", "--model", model, "--seconds", "2", "--fps", "4", "--out",
                 str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    with Image.open(out) as im:
        assert im.n_frames >= 2


def test_the_drawings_put_the_feet_on_the_ground():
    """At a post-impact state both feet of the simplest walker and two of the rigid
    wheel's are on the slope (the ground's line), the hip one leg above the stance foot."""
    from rimless.models import get

    def on_ground(pt, ground):
        (x0, y0), (x1, y1) = ground
        return abs((x1 - x0) * (pt[1] - y0) - (y1 - y0) * (pt[0] - x0)) < 1e-12

    spec = get("simplest")
    p = spec.params_type(gamma=0.1)
    g = spec.geometry(p, spec.state_from_section(p, np.array([0.2, -0.2])), 1.5)
    assert on_ground(g["stance leg"][0], g["ground"]) and on_ground(g["swing leg"][1],
                                                                    g["ground"])
    assert np.hypot(*(g["hip"][0] - g["stance leg"][0])) == pytest.approx(1.0)
    assert g["stance leg"][0] == pytest.approx([1.5 * np.cos(0.1), -1.5 * np.sin(0.1)])
    spec = get("rigid")
    p = spec.params_type()
    g = spec.geometry(p, spec.state_from_section(p, np.array([3.0])), 0.0)
    feet = [g[f"leg {j}"][1] for j in range(p.legs)]
    assert sum(on_ground(f, g["ground"]) for f in feet) == 2


def test_the_analyses_defaults_are_the_models():
    """The API entry points the command line calls take the same defaults without it:
    StepMap.guess runs the model's duration from its start (period 1 at gamma 0.009; a
    30 s run was "too short"), bifurcation_diagram and basins the model's durations
    (restarting at 0.0185 from the declared start: the chaotic band, not a fall)."""
    from rimless.analysis import StepMap, bifurcation_diagram
    from rimless.models.simplest.params import SimplestParams
    from rimless.sweeps.basins import basins

    s, period = StepMap(SimplestParams(gamma=0.009)).guess()
    assert period == 1 and np.max(np.abs(s - GARCIA)) < 1e-6
    df = bifurcation_diagram("gamma", [0.0185], model="simplest", n_last=8).summary
    assert df["status"][0] == "ok" and df["t_final"][0] >= 300.0
    ds = basins(SimplestParams(gamma=0.009), {"theta": [0.2], "thetadot": [-0.2, -0.201]},
                confirm=False)
    assert ds.attrs["t_end"] == 300.0 and ds.attrs["transient"] == 100.0
    assert list(ds["period"].values.ravel()) == [1, 1]
