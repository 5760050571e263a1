"""Section maps in closed form for the analysis tests (continuation, Lyapunov spectra): the
answers are known, so what is tested is the analysis, not a walker."""

import dataclasses

import numpy as np

from rimless.analysis import MapResult, SectionMap
from rimless.hybrid.status import Status


class ToyParams:
    """For a frozen dataclass of a toy map's parameters: what the analysis asks of a params
    object (``replace``, ``field_names``)."""

    def replace(self, **kw):
        return dataclasses.replace(self, **kw)

    @classmethod
    def field_names(cls):
        return tuple(f.name for f in dataclasses.fields(cls))


class ToyMap(SectionMap):
    """s -> f(s, *params' fields) on ``dim`` coordinates s0, s1, ...; every step OK; the
    guess ``start`` in every coordinate, period 1."""

    def __init__(self, f, dim, params, start=0.0):
        self.f, self.dim, self.params, self.start = f, dim, params, start
        self.coords = tuple(f"s{i}" for i in range(dim))

    def with_params(self, params):
        return ToyMap(self.f, self.dim, params, self.start)

    def iterate(self, s, n=1):
        out = []
        s = np.asarray(s, float)
        for _ in range(n):
            s = self.f(s, *dataclasses.astuple(self.params))
            out.append(s)
        return MapResult(np.array(out), Status.OK, "", np.ones(n))

    def guess(self, period=None):
        return np.full(self.dim, self.start), 1
