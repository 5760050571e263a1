"""Parameter sweeps at scale: grids, the Zarr store, local and Dask backends."""

from rimless.analysis.basins import install_sweep as _install_sweep
from rimless.sweeps.engine import (
           StoreDamageWarning,
           Terminated,
           load_sweep,
           run_sweep,
           sweep_status,
)
from rimless.sweeps.grid import load_grid_file, parse_grid, parse_values

# basin maps (rimless.analysis.basins, a layer below) run on this sweep engine
_install_sweep(run_sweep)

__all__ = ["run_sweep", "load_sweep", "sweep_status", "StoreDamageWarning", "Terminated",
           "parse_grid", "parse_values", "load_grid_file"]
