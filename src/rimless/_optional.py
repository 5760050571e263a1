"""Optional dependencies, imported when first needed.

The core (simulate, batches, step maps, orbits, continuation) needs only numpy, scipy,
numba, click, pandas and tqdm. Plotting and animation, sweep stores, the dask cluster and
the sympy derivation are extras of pyproject.toml; code that needs one calls ``require``
at the point of use, so that a missing extra is reported with the command that installs it.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["EXTRAS", "require"]

# extra -> what it installs (the names of pyproject.toml's [project.optional-dependencies]).
EXTRAS = {
    "plot": "matplotlib, pillow, imageio-ffmpeg, markdown-it-py",
    "sweeps": "xarray, zarr, filelock",
    "dask": "dask.distributed (and the sweeps extra)",
    "derive": "sympy",
    "explore": "dash, plotly",
}


def require(module: str, extra: str) -> ModuleType:
    """Import ``module`` (dotted name) of the optional dependency group ``extra``.

    Raises ModuleNotFoundError (an ImportError) whose message names the extra and the pip
    command that installs it, chained to the original error.
    """
    if extra not in EXTRAS:
        raise ValueError(f"extra: expected one of {', '.join(EXTRAS)}, received {extra!r}")
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ModuleNotFoundError(
            f"{module} is not installed; it comes with the '{extra}' extra ({EXTRAS[extra]}): "
            f'pip install "rimless[{extra}]"', name=module) from err
