"""The Lyapunov spectrum of step maps (QR method, analysis.lyapunov)."""

import dataclasses
import json
import math

import numpy as np
import pytest
from toy_maps import ToyMap, ToyParams

import rimless
from rimless import Params
from rimless.analysis import StepMap, find_orbit, lyapunov_exponent
from rimless.analysis.lyapunov import lyapunov_scan, lyapunov_spectrum
from rimless.cli import main


@dataclasses.dataclass(frozen=True)
class _P(ToyParams):
    a: float = 1.4
    b: float = 0.3


def _henon(params=_P()):
    """(x, y) -> (1 - a x^2 + y, b x): det DP = -b at every point."""
    return ToyMap(lambda s, a, b: np.array([1 - a * s[0] * s[0] + s[1], b * s[0]]), 2, params)


def test_henon_spectrum():
    """The sum of the exponents is the mean log |det DP| = log 0.3 at every step: exact
    up to the differences' round-off (a quadratic map: central differences are exact
    but for ~1e-16 / 1e-4 relative), so 1e-9. The largest is 0.41922 (Sprott, Chaos and
    Time-Series Analysis, 2003); an estimate over n steps is within a few of its
    batch-means standard errors of it (5 here, plus 1e-3 for the reference's digits)."""
    sp = lyapunov_spectrum(_henon(), np.array([0.1, 0.1]), n=4000, transient=100)
    assert sp.exponents.sum() == pytest.approx(math.log(0.3), abs=1e-9)
    assert abs(sp.largest - 0.41922) < 5 * sp.stderr[0] + 1e-3
    assert 0 < sp.stderr[0] < 0.02
    # Kaplan-Yorke: 1 + lambda1 / |lambda2| (1.26 for Henon)
    assert sp.kaplan_yorke == pytest.approx(1 + sp.exponents[0] / abs(sp.exponents[1]))
    assert 1.2 < sp.kaplan_yorke < 1.3


@pytest.fixture(scope="module")
def orbit013():
    m = StepMap(Params(slope=0.13))
    g, _ = m.guess()
    return m, find_orbit(m, g, 1)


def test_spectrum_of_a_stable_orbit_is_log_of_its_multipliers(orbit013):
    """On a fixed point every J_k is DP: the QR iteration aligns the frame with its
    eigenvectors at the rate |mu_2 / mu_1| = 0.53 per step (and 0.48 for the third),
    ~1e-11 after the 40 steps of the transient, so every step then gives log |mu_i|
    exactly: the spectrum's Jacobians and the multipliers are the same exact ones (the
    bound 1e-5 covers the differences' ~1e-6 too, with jacobian_method="differences")."""
    m, o = orbit013
    sp = lyapunov_spectrum(m, o.fixed_point, n=60, transient=40)
    np.testing.assert_allclose(sp.exponents, np.log(np.abs(o.multipliers)), atol=1e-5)
    # the stable gait: every exponent negative, dimension 0
    assert sp.largest < 0 and sp.kaplan_yorke == 0.0


def test_largest_agrees_with_the_two_trajectory_estimate():
    """In the compliant chaotic window (rd 0.045, k 800, c 2.5, slope 0.075): both methods
    step the same trajectory (the tangent run's is the map's own, bit for bit, see
    test_tangent), so they differ only in the linearisation: the exact Jacobian against a
    finite displacement d0 = 1e-6 (error ~d0 |P''| / |P'|). Measured 1.1e-6 apart over
    200 steps with the differences; 1e-4 here, far below the exponent's sampling error
    (~0.05): it tests the QR method, not the sampling."""
    m = StepMap(Params(rd=0.045, k=800.0, c=2.5, slope=0.075))
    g, per = m.guess()
    assert per is None
    sp = lyapunov_spectrum(m, g, n=200, transient=10)
    two = lyapunov_exponent(m, g, n=200, transient=10)
    assert sp.largest > 0.1 and sp.exponents[1] < 0
    assert abs(sp.largest - two) < 1e-4


def test_scan_and_falls():
    """A value where the walker falls (slope 0.02 rolls back in its fifth step) is a row
    with its status and NaN exponents, not an error."""
    df = lyapunov_scan("slope", [0.13, 0.02], n=50, transient=5, workers=2)
    assert list(df.status) == ["ok", "fell_back"] and "rolls back" in df.reason[1]
    assert df.lambda1[0] < 0 and math.isnan(df.lambda1[1])
    with pytest.raises(rimless.ParameterError, match="n: expected an integer in \\[2, "):
        lyapunov_spectrum(_henon(), np.zeros(2), n=1)


def test_cli_lyapunov_spectrum(capsys):
    assert main(["lyapunov", "--slope", "0.13", "--spectrum", "--n", "60", "--transient", "5",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["exponents"]) == 3 and d["exponents"][0] < 0
    assert {"stderr", "kaplan_yorke", "start", "method"} <= set(d)


@pytest.mark.slow
def test_simplest_walker_chaos_agrees_with_the_two_trajectory_estimate():
    """Garcia's walker at gamma 0.0185 (past its period-doubling cascade): the two
    estimates of the largest exponent agree on the same trajectory to the linearisations'
    difference, as in the compliant case above (1e-4). The figure the docs quote (README,
    docs/model.md) is this run's: 0.2015 +- 0.0062 per step (batch-means standard error)
    over 2000 steps after 100 from (0.24, -0.235), measured on this tree; a chaotic
    trajectory's rounding moves it within its standard error, hence the 3-sigma check."""
    from rimless import SolverOptions
    from rimless.models.simplest.params import SimplestParams

    # the analysis tolerances; 0.05 max_step as test_simplest's (a step is ~3.9 time units)
    m = StepMap(SimplestParams(gamma=0.0185),
                solver=SolverOptions(rtol=1e-10, atol=1e-10, max_step=0.05, max_step_time=10.0))
    s0 = np.array([0.24, -0.235])
    sp = lyapunov_spectrum(m, s0, n=2000, transient=100)
    two = lyapunov_exponent(m, s0, n=2000, transient=100)
    assert 0.15 < sp.largest < 0.25 and sp.exponents[1] < -1
    assert abs(sp.largest - 0.2015) < 3 * sp.stderr[0]   # the documented figure
    assert abs(sp.largest - two) < 1e-4
