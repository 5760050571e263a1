"""The cold compile builds one copy of each called kernel: a literal argument (a row 0, a
flag True) would compile a called kernel once more for its literal signature (numba
types Literal[int](0) apart from int64), which made the compliant wheel's cold compile
about 30% longer (docs/adding-a-model.md, "Keeping the hot path fast")."""

import json
import os
import subprocess
import sys
import tempfile

import pytest

# In a fresh process with an empty cache (loaded from a cache, nothing is compiled and
# nothing could be counted): compile the engine with a first simulate, then list every
# compiled dispatcher of the model's modules and of its engine with its signatures.
_CODE = """
import json, sys, numba
import rimless
from rimless.models.compliant import kernels, trailing
rimless.simulate(rimless.Params(), 0.2, engine="fast", period=rimless.PeriodOptions(confirm=False))
mods = [kernels, trailing] + [m for n, m in sorted(sys.modules.items())
                              if n.startswith("rimless._engines.compliant")]
out, by_source = {}, {}
for m in mods:
    for name, f in vars(m).items():
        if isinstance(f, numba.core.registry.CPUDispatcher) and f.signatures:
            key = m.__name__.rsplit(".", 1)[-1] + "." + name
            out[key] = [str(s) for s in f.signatures]
            by_source.setdefault(id(f.py_func), {}).setdefault(id(f), []).append(key)
# (a dispatcher under two names, as ``flow = flow_call``, is one copy)
print(json.dumps([out, [sorted(v.values()) for v in by_source.values()]]))
"""


@pytest.mark.slow
def test_cold_compile_builds_one_copy_of_each_called_kernel():
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, RIMLESS_CACHE_DIR=d, NUMBA_NUM_THREADS="1")
        done = subprocess.run([sys.executable, "-c", _CODE], env=env, capture_output=True,
                              text=True, check=True)
    compiled, sources = json.loads(done.stdout.strip().splitlines()[-1])
    # the engine's run and the contact code it calls were compiled (the check is not empty)
    assert any(k.endswith(".run") for k in compiled), sorted(compiled)
    assert "kernels.slide_flow" in compiled and "kernels.enter" in compiled
    copies = {k: v for k, v in compiled.items() if len(v) > 1}
    assert not copies, copies
    # nor one function under two dispatchers (the engine's inlined copies of the model's
    # per-step kernels, ``_hot_of``, replace the kernels' own: those stay uncompiled)
    assert any(k.endswith(".reset_hot") for k in compiled), sorted(compiled)
    twice = [names for names in sources if len(names) > 1]  # [[names of a dispatcher], ...]
    assert not twice, twice
