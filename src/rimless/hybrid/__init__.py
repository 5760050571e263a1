"""The generic hybrid engine: flows, events, resets, records; it knows no model."""

import os as _os

# numba's OpenMP threads spin-wait between parallel launches by default, and on a shared or
# quota-limited machine the spinning takes the main thread's CPU: a step map's batches of a
# few rows (a Lyapunov step: two) ran 20 times slower. Passive waiting costs a wake-up (some
# microseconds) per launch. Read once, when numba loads its threading layer (the first
# parallel launch or thread query), so it is set here, before any engine is imported; a
# value the user set is kept.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
