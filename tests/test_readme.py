"""The README's python blocks run as written (issue 26): a block with ``>>>`` prompts is a
doctest whose shown outputs must match; any other block runs as a script. Each block runs
in a fresh namespace, in a temporary folder (a block may write a store there)."""

import doctest
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks() -> list[tuple[int, str]]:
    """(line number, code) of every ```python block of the README."""
    text = README.read_text()
    return [(text[:m.start()].count("\n") + 2, m.group(1))
            for m in re.finditer(r"^```python\n(.*?)^```", text, flags=re.S | re.M)]


def test_readme_has_python_blocks_and_doctests():
    blocks = python_blocks()
    assert len(blocks) >= 4
    assert sum(">>> " in code for _, code in blocks) >= 2  # the quick start is checked


@pytest.mark.parametrize("line,code", python_blocks(), ids=lambda v: f"line{v}"
                         if isinstance(v, int) else "")
def test_readme_block_runs(line, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if ">>> " in code:
        test = doctest.DocTestParser().get_doctest(code, {}, f"README.md:{line}",
                                                    str(README), line)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS
                                       | doctest.NORMALIZE_WHITESPACE)
        out: list[str] = []
        runner.run(test, out=out.append)
        assert runner.failures == 0, "".join(out)
        assert runner.tries > 0
    else:
        exec(compile(code, f"README.md:{line}", "exec"), {"__name__": "readme"})
