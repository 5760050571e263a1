"""Every option's help tells the truth (issue 26): readable, its choices explained, its
default shown; for every command and, for the commands taking ``--model``, every model."""

import re

import click
import pytest

from rimless.cli import cli, main
from rimless.cli._models import _META, ModelCommand, _doc_entries
from rimless.models import available


def _cases():
    for name, cmd in sorted(cli.commands.items()):
        for model in (available() if isinstance(cmd, ModelCommand) else [None]):
            yield name, model


@pytest.mark.parametrize("name,model", list(_cases()))
def test_every_option_help_is_readable(name, model):
    cmd = cli.commands[name]
    ctx = click.Context(cmd, info_name=name)
    if model is not None:
        ctx.meta[_META] = model
    bad = []
    for p in cmd.get_params(ctx):
        if not isinstance(p, click.Option) or p.hidden:
            continue
        rec = p.get_help_record(ctx)
        if rec is None:
            continue
        text = rec[1]
        body = text.split("  [")[0]
        if not re.match(r"[\w\"'(]", text) or "{unit}" in text or "{coords}" in text:
            bad.append((p.opts[0], "unreadable", text))
        if isinstance(p.type, click.Choice):
            missing = [c for c in p.type.choices if str(c) not in body]
            if missing:
                bad.append((p.opts[0], f"choices {missing} not explained", text))
        # (click 8.3 marks an option without a default UNSET, older ones None)
        has_default = p.default not in (None, ()) and "UNSET" not in repr(p.default)
        if not p.is_flag and not p.required and has_default and "[default:" not in text:
            bad.append((p.opts[0], "default not shown", text))
    assert not bad, bad


def test_mu_and_contact_help(capsys):
    """The two options the issue names: --mu's help was the tail of --contact's entry, and
    --contact explained only bilateral."""
    assert main(["simulate", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    mu = out[out.index("--mu FLOAT"):out.index("--trailing")]
    assert mu.startswith("--mu FLOAT Coulomb friction coefficient of the ground"), mu
    assert "[default: inf]" in mu
    contact = out[out.index("--contact [bilateral|unilateral|flight]"):out.index("--mu FLOAT")]
    for choice in ('"bilateral" (the paper', '"unilateral" (a negative normal force',
                   '"flight" (the physical wheel'):
        assert choice in contact, contact


def test_doc_entries_take_a_fields_own_bullet():
    """A mention of a field inside another field's entry (``mu`` in ``contact``'s) is not
    its help."""
    from rimless import Params

    unit, text = _doc_entries(Params)["mu"]
    assert text.startswith("Coulomb friction coefficient") and unit == "-"
