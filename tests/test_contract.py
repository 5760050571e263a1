"""The model contract as declared data (issue 23, item 1): the generated index constants
are current, every built-in model fulfils its declaration, a broken declaration is refused
with a message that names the mismatch, and the engine knows no model's status."""

from __future__ import annotations

import dataclasses
import re
import types
from pathlib import Path

import numpy as np
import pytest

import rimless
from rimless import models
from rimless.hybrid import compiled, contract
from rimless.hybrid.contract import ModelContractError, check_model, contract_text
from rimless.hybrid.spec import EventKind, EventSpec, RecordSpec
from rimless.hybrid.status import ModelStatus, Status

BUILT_IN = [models.get(name) for name in models.available()]
HYBRID = Path(rimless.__file__).parent / "hybrid"


@pytest.mark.parametrize("spec", BUILT_IN, ids=lambda s: s.name)
def test_the_committed_contract_is_generated_from_the_declaration(spec):
    """A stale _contract.py (a declaration changed without regenerating) fails here."""
    path = contract.contract_path(spec)
    assert path is not None and path.exists(), f"{spec.name}: no _contract.py beside kernels"
    assert path.read_text() == contract_text(spec), (
        f"{path} is stale: run python -m rimless.hybrid.contract "
        f"rimless.models.{spec.name}.model:SPEC")


@pytest.mark.parametrize("spec", BUILT_IN, ids=lambda s: s.name)
def test_every_built_in_model_fulfils_its_declaration(spec):
    check_model(spec, spec.kernel_module())
    M = spec.kernel_module()
    for i, e in enumerate(spec.events):
        assert getattr(M, contract.constant("EV_", e.name)) == i
    for j, r in enumerate(spec.records):
        assert getattr(M, contract.constant("R_", r.name)) == j
    for i, n in enumerate(spec.state_names):
        assert getattr(M, contract.constant("Y_", n)) == i
    # the section's indices come from its names: declared once
    assert spec.section == tuple(spec.state_names.index(n) for n in spec.section_names)
    for what, prefix in (("parameters", "P_"), ("accumulators", "A_")):
        for k, n in enumerate(getattr(spec, what)):
            assert getattr(M, contract.constant(prefix, n)) == k
    assert len(spec.params_type().vector()) == len(spec.parameters) == M.N_P


def _broken(spec, **changes):
    return dataclasses.replace(spec, **changes)


COMPLIANT = models.get("compliant")


@pytest.mark.parametrize("change, message", [
    # two events swapped: the kernels' EV_ constants no longer name them
    (lambda s: {"events": (s.events[1], s.events[0]) + s.events[2:]},
     "EV_FELL_BACK is 1, but the event 'fell_back' is at position 0"),
    # an event dropped: the generated constants count one more
    (lambda s: {"events": s.events[:-1]}, "N_EVENTS is 22, expected 21"),
    # a record dropped
    (lambda s: {"records": s.records[:-1]}, "N_REC is 29, expected 28"),
    # a FAIL event whose status is not declared
    (lambda s: {"statuses": s.statuses[1:]},
     "the FAIL event 'fell_back' ends with status 'fell_back', which is not in "
     "ModelSpec.statuses"),
    # a batch column summarising a record that does not exist
    (lambda s: {"batch_summaries": (("x_max", "no_such_record", "max", "all"),)},
     "batch_summaries names the record 'no_such_record'"),
    (lambda s: {"state_names": s.state_names[:-1]}, "N_STATE is 8, expected 7"),
    # the state's names reordered: the kernels' Y_ positions and the section disagree
    (lambda s: {"state_names": s.state_names[::-1]},
     "Y_TH1DOT is 6, but the state 'th1dot' is at position 1"),
    (lambda s: {"section": (2, 7, 6)},
     "section index 7 is the state's 'th2dot', but section_names calls it 'th1dot'"),
    # a parameter slot dropped: the kernels' layout and Params.vector() disagree with it
    (lambda s: {"parameters": s.parameters[:-1]}, "N_P is 33, expected 32"),
    (lambda s: {"parameters": s.parameters[:-1]}, "Params().vector() has 33 entries"),
    # two accumulator slots swapped
    (lambda s: {"accumulators": (s.accumulators[1], s.accumulators[0]) + s.accumulators[2:]},
     "A_RMAX is 1, but the slot 'rmax' is at position 0"),
])
def test_a_broken_declaration_is_refused_naming_the_mismatch(change, message):
    broken = _broken(COMPLIANT, **change(COMPLIANT))
    with pytest.raises(ModelContractError, match=re.escape(message)):
        check_model(broken)
    # and the engine refuses to build it, before any compilation
    with pytest.raises(ModelContractError, match="does not fulfil its contract"):
        compiled.engine(broken)


def test_kernels_that_break_the_contract_are_refused():
    """A kernel missing or with the wrong parameters, or an event table kept in the
    kernels beside the declaration (two copies that could disagree)."""
    spec = models.get("rigid")
    M = spec.kernel_module()
    fake = types.ModuleType("fake_kernels")
    fake.__dict__.update({k: v for k, v in vars(M).items() if not k.startswith("__")})
    del fake.step_length
    fake.reset = lambda mode, i, t, ym, p: None
    fake.EV_KIND = np.array([1, 2])
    with pytest.raises(ModelContractError) as err:
        check_model(spec, fake)
    text = str(err.value)
    assert "the kernel step_length(y_start, ym, p) is missing" in text
    assert "the kernel reset takes 5 parameters" in text
    assert "EV_KIND is defined in the kernels" in text


def test_declarations_validate_at_the_boundary():
    with pytest.raises(ValueError, match="a FAIL event names the status"):
        EventSpec("fell", EventKind.FAIL, -1)
    with pytest.raises(ValueError, match="only a FAIL event does"):
        EventSpec("strike", EventKind.STEP, -1, status="fell")
    with pytest.raises(ValueError, match="direction: expected -1, 0 or 1, received 2"):
        EventSpec("strike", EventKind.STEP, 2)
    with pytest.raises(ValueError, match="lower-case identifier"):
        RecordSpec("Impact Loss")
    with pytest.raises(ValueError, match="one of the engine's own outcomes"):
        ModelStatus("stalled")


def test_the_engine_knows_no_model_status():
    """hybrid/status.py holds only the engine's outcomes; every model's failure is its own
    declared status, and no file of the engine names one."""
    engine_own = {"ok", "no_impact", "bad_start", "non_finite", "solver_failed",
                  "constraint_error", "stalled"}
    assert {s.value for s in Status} == engine_own
    declared = {str(s) for spec in BUILT_IN for s in spec.statuses}
    assert {"fell_back", "scuffing", "lift_off", "painleve", "fell_forward"} <= declared
    for path in HYBRID.glob("*.py"):
        text = path.read_text()
        for name in declared:
            assert f'"{name}"' not in text and f"'{name}'" not in text, (path.name, name)


@pytest.mark.parametrize("spec", BUILT_IN, ids=lambda s: s.name)
def test_status_codes_round_trip(spec):
    """The engines' codes decode to the declared outcomes, the very objects (so ``is``
    holds), and each FAIL event's code is its status's."""
    for code, s in enumerate(spec.status_codes):
        assert spec.status_of(code) is s and spec.status(str(s)) is s
    codes = spec.event_table("status")
    for e, c in zip(spec.events, codes):
        assert (spec.status_of(c) == e.status) if e.status else c == 0


def test_records_declare_units_and_the_layers_read_them():
    """Units and the discrete flags are the declaration's: a sweep store's units and the
    continuation's signature read them from the spec, not from tables of their own."""
    from rimless.sweeps.engine import _units

    assert COMPLIANT.record("normal_force_min").unit == "N"
    assert _units(COMPLIANT)["normal_force_min"] == "N"
    assert COMPLIANT.discrete_records == ("off_linear", "kinks", "touchdowns",
                                          "heel_strike_in_flight")
    assert COMPLIANT.bool_records == ("off_linear", "t2_boundary", "heel_strike_in_flight")
    assert all(r.unit for r in COMPLIANT.records)
