"""Engine-contract kernels that the test files' toy models share (docs/adding-a-model.md).

A toy model's kernels module imports the ones it needs from here (the engine reads them as
``M.<name>`` of that module) and lists this file in ``ModelSpec.sources``, so that the
compiled engine's cache key covers them. The toys (test_tiny_model's ball, test_reference's
hop, test_external_model's hopper) carry no work arrays, no constraint to check and no
hub to walk: these do nothing. ``apex_begin``/``apex_marker``: a step's apex height in
accumulator 0 (a MARKER event) and a second accumulator, NaN until a step sets them.
"""

import numpy as np

from rimless.hybrid.jit import kernel


@kernel
def make_work():
    return (np.zeros(1),)


@kernel
def on_root(mode, i, y, p):
    pass


@kernel
def same_mode(mode, i, t, y, p, work, acc):
    """``restart`` of a model without RESTART events, ``reset`` keeps the mode itself."""
    return mode


@kernel
def note_point(mode, t, y, aux, p, work, acc, projected):
    pass


@kernel
def no_check(mode, t, y, p, work, acc, constraint_tol, energy_tol):
    """``step_check``: nothing drifts."""
    return -1


@kernel
def no_length(y_start, ym, p):
    """``step_length``: no hub advances."""
    return 0.0


@kernel
def apex_begin(mode, t, y, p, work, acc):
    """``step_begin`` of a model recording the apex (acc[0]) and one more value (acc[1])."""
    acc[0] = np.nan
    acc[1] = np.nan


@kernel
def apex_marker(mode, i, t, y, p, work, acc):
    """``note_marker``: the height at the apex (the only MARKER event)."""
    acc[0] = y[0]
