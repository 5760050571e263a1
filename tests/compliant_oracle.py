"""A TEST ORACLE: the compliant wheel in numpy, independent of the compiled kernels.

The tests check the kernels (``rimless/models/compliant/kernels.py``), which both engines
run, against this: the stance by a general LAPACK solve of the full KKT system (not the
kernels' structured elimination), the impact by ``numpy.linalg.solve`` of the impulse KKT
system (equal to the closed form of Eq. 19 when M is invertible, which the tests check too),
the per-step records from all accepted points at once. No engine uses it.

State y = [x, z, th1, th2, xd, zd, th1d, th2d] in the slope frame (x downhill, z up).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np
from scipy.linalg.lapack import dgesv as _dgesv
from scipy.optimize import brentq

from rimless.hybrid.status import Outcome
from rimless.models.compliant import _generated as gen
from rimless.models.compliant.kernels import foot_height, radius, spring_potential
from rimless.models.compliant.model import FELL_BACK, LIFT_OFF, SCUFFING, SPEC, initial_state
from rimless.models.compliant.params import Params

__all__ = ["CompliantWheel"]

_HALF_PI = 0.5 * math.pi


class EventKind(Enum):
    FAILURE = "failure"   # terminal: the run ends with ``Event.status``
    MARKER = "marker"     # recorded, integration goes on (phase times, extrema)
    RESTART = "restart"   # terminal for the integrator only: restart there (kinks)


@dataclass(frozen=True)
class Event:
    """A scalar function g(t, y) whose zero crossing in ``direction`` matters (+1 upward,
    -1 downward, 0 both: scipy's convention), as this oracle lists its events."""

    name: str
    fn: Callable[[float, np.ndarray], float]
    direction: float
    kind: EventKind
    status: Outcome | None = None
    reason: str = ""
# The texts of the terminal failure events: the SPEC's, so that both engines say the same.
FAILURE_TEXT = {e.status: e.reason for e in SPEC.events if e.status}


def _move_to_side(y: np.ndarray, at: float, above: bool) -> np.ndarray:
    """A copy of y with th2 moved by as few ulps as needed for the ankle angle
    th = th1 - th2 - pi/2 to lie strictly above (th > at) or below (th < at) the kink."""
    out = y.copy()
    for _ in range(64):  # a few ulps; never loops on a NaN angle
        th = out[2] - out[3] - _HALF_PI
        if (th > at) if above else (th < at):
            break
        out[3] = np.nextafter(out[3], -np.inf if above else np.inf)
    return out


class CompliantWheel:
    """Flow, guard, reset and section of the compliant-foot rimless wheel."""

    name = "compliant"
    state_dim = 8
    section_names = ("th1", "th1dot", "th2dot")
    record_names = ("r_min", "r_max", "th_min", "th_max", "off_linear", "normal_force_min",
                    "friction_ratio_max", "t1", "t2", "t2_boundary", "t_pe_peak",
                    "impact_loss", "kinks", "kink_loss", "constraint_gap_max",
                    "constraint_velocity_max", "stance_energy_change")

    def __init__(self, params: Params):
        self.params = params
        self.pvec = params.vector()[:8]
        self._ptuple = tuple(self.pvec.tolist())
        self.locked = params.ankle == "locked"
        self.nc = 3 if self.locked else 2
        # Work arrays (the reference path is single-threaded per model instance).
        self._M = np.zeros((4, 4))
        self._h = np.zeros(4)
        self._Jdq = np.zeros(2)
        n = 4 + self.nc
        self._K = np.zeros((n, n))
        self._rhs = np.zeros(n)
        self._KM = self._K[:4, :4]
        self._KJ = self._K[4:6, :4]
        if self.locked:  # the ankle-lock row S^T and its column -S
            self._K[2, 6], self._K[3, 6], self._K[6, 2], self._K[6, 3] = -1.0, 1.0, 1.0, -1.0
        self.events = self._make_events()

    # ---- geometry and energy ------------------------------------------------------------
    def ankle(self, y: np.ndarray) -> tuple[float, float, float, float]:
        """Ankle angle th, its rate, the radius r and dr/dth on the current piece."""
        th = y[2] - y[3] - _HALF_PI
        r, b = radius(th, self.params.r1, self.params.r2)
        return th, y[6] - y[7], r, b

    def spring_energy(self, th: float) -> float:
        """V_s at ankle angle th [J] (``spring_potential``)."""
        p = self.params
        return spring_potential(th, p.r1, p.r2, p.rd, p.k)

    def constraint_residual(self, y: np.ndarray) -> tuple[float, float]:
        """(|gap| [m], |J qd|_inf [m/s]) of the contact on the current piece: the normal
        gap z - l cos th1 - r cos th2 - r and the contact-point velocity."""
        p = self.params
        _, _, r, b = self.ankle(y)
        J = np.zeros((2, 4))
        gen.contact_jacobian(y[:4], r, b, self.pvec, J)
        gap = y[1] - p.l * math.cos(y[2]) - r * math.cos(y[3]) - r
        return abs(gap), float(np.abs(J @ y[4:]).max())

    def constraint_scales(self, y: np.ndarray) -> tuple[float, float]:
        """Scales of the tolerance check: l [m] for the gap, l |th1dot| + sqrt(g l) [m/s]
        (the hub speed plus the walker's own speed scale) for the contact velocity."""
        p = self.params
        return p.l, p.l * abs(y[6]) + math.sqrt(p.g * p.l)

    def step_check(self, ys: np.ndarray, solver, projected: np.ndarray) -> int:
        """Which check the accepted points ``ys`` of a step (first = its start) fail: 0 the
        gap (> constraint_tol l), 1 the contact velocity (> constraint_tol (l |th1dot| +
        sqrt(g l))), 2 the energy (E(end) - E(start) > energy_tol E_ref); -1 none.

        The velocity of a ``projected`` point (a located kink or impact, which the next map
        projects onto its constraint) is the dense-output interpolant's, less accurate
        than an integration step's (~1e-6 of the speed at rtol 1e-6): it is held to 10
        constraint_tol."""
        gap = vel = 0.0
        for y, proj in zip(ys, projected):
            g, v = self.constraint_residual(y)
            sg, sv = self.constraint_scales(y)
            gap = max(gap, g / sg)
            vel = max(vel, (0.1 if proj else 1.0) * v / sv)
        if gap > solver.constraint_tol:
            return 0
        if vel > solver.constraint_tol:
            return 1
        growth = sum(self.energy(ys[-1])) - sum(self.energy(ys[0]))
        return 2 if growth > solver.energy_tol * self.energy_scale(ys[0]) else -1

    def energy_scale(self, y: np.ndarray) -> float:
        """E_ref = T(y) + (m + mf) g l [J]: the energy a step exchanges is of this order."""
        p = self.params
        return self.energy(y)[0] + (p.m + p.mf) * p.g * p.l

    def energy(self, y: np.ndarray) -> tuple[float, float, float]:
        """(kinetic, gravity potential, spring) energy of a stance state [J]."""
        th, _, r, b = self.ankle(y)
        gen.mass_matrix(y[:4], r, b, self.pvec, self._M)
        qd = y[4:]
        return 0.5 * qd @ self._M @ qd, gen.potential(y[:4], r, self.pvec), self.spring_energy(th)

    def dissipation_rate(self, y: np.ndarray) -> float:
        """Damper power c |b| thdot^2 >= 0 [W] (zero on the clamped pieces)."""
        _, thd, _, b = self.ankle(y)
        return 0.0 if self.locked else self.params.c * abs(b) * thd * thd

    # ---- stance (Eqs. 1, 10-14) ---------------------------------------------------------
    def torque(self, r: float, b: float, thd: float) -> float:
        """Compliance torque u = -k (rd - r) - c (0 - rdot), rdot = b thdot (Eq. 14) [N m]."""
        return self.params.k * (r - self.params.rd) + self.params.c * b * thd

    def stance(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations qdd and ground force lam = (tangential, normal) [N].

        Solves the KKT system [M, -A^T; A, 0] [qdd; lam] = [S u - h; -Adot qd] with A = J
        (rolling without slip) plus the row S^T = [0, 0, 1, -1] when the ankle is locked.
        """
        p = self.params
        yl = y.tolist()  # Python floats: scalar math on them is ~3x faster than on numpy's
        q = yl[:4]
        th = yl[2] - yl[3] - _HALF_PI
        thd = yl[6] - yl[7]
        r, b = radius(th, p.r1, p.r2)
        K, rhs = self._K, self._rhs
        # M and J are written straight into their blocks of the KKT matrix.
        gen.stance_terms(yl, r, b, self._ptuple, self._KM, self._h, self._KJ, self._Jdq)
        K[:4, 4:6] = -self._KJ.T
        rhs[:4] = -self._h
        rhs[4:6] = -self._Jdq
        if not self.locked:
            u = self.torque(r, b, thd)
            rhs[2] += u
            rhs[3] -= u
        if p.stabilisation == "baumgarte":
            beta = p.baumgarte_rate
            vel = self._KJ @ y[4:]
            gap = q[1] - p.l * math.cos(q[2]) - r * math.cos(q[3]) - r  # holonomic normal row
            rhs[4] -= beta * vel[0]  # tangential row is velocity-level only (rolling)
            rhs[5] -= 2.0 * beta * vel[1] + beta * beta * gap
            if self.locked:
                rhs[6] -= 2.0 * beta * thd + beta * beta * (th - p.th_d)
        _, _, sol, info = _dgesv(K, rhs)
        if info != 0:
            sol = np.full(K.shape[0], np.nan)  # singular KKT: surfaces as non-finite state
        return sol[:4], sol[4:6]

    def flow(self, t: float, y: np.ndarray) -> np.ndarray:
        out = np.empty(8)
        out[:4] = y[4:]
        out[4:] = self.stance(y)[0]
        return out

    # ---- heel strike (Eqs. 15-19) -------------------------------------------------------
    def guard(self, t: float, y: np.ndarray) -> float:
        """Height of the next foot (leg th1 - alpha, designed shape) above the ground [m]."""
        p = self.params
        return foot_height(y[1], y[2] - p.alpha, p.l, p.rd, p.th_d)

    def impact_matrices(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M used in the impact, J_I, relabelled q+) for a pre-impact state (Eqs. 17-18)."""
        p = self.params
        q = y[:4]
        q_new = np.array([q[0], q[1], q[2] - p.alpha, q[2] - p.alpha - _HALF_PI - p.th_d])
        J_I = np.zeros((2, 4))
        gen.contact_jacobian(q_new, p.rd, p.b, self.pvec, J_I)
        M = np.zeros((4, 4))
        if p.impact_mass == "pre":
            _, _, r, b = self.ankle(y)
            gen.mass_matrix(q, r, b, self.pvec, M)
        else:
            gen.mass_matrix(q_new, p.rd, p.b, self.pvec, M)
        return M, J_I, q_new

    def impact_velocity_in(self, y: np.ndarray) -> np.ndarray:
        """Pre-impact rates seen by the impact: th2dot- := th1dot- with ``rigid``."""
        qd = y[4:].copy()
        if self.params.impact_velocity == "rigid":
            qd[3] = qd[2]
        return qd

    def reset(self, y: np.ndarray) -> np.ndarray:
        """Impulse KKT: [M, -A^T; A, 0] [qd+; Lam] = [M qd-; 0], A = J_I (+ ankle lock),
        then relabel q+ = [x, z, th1 - alpha, th2d]. Equals Eq. 19 when M is invertible."""
        M, J_I, q_new = self.impact_matrices(y)
        qd_in = self.impact_velocity_in(y)
        n = 4 + self.nc
        K = np.zeros((n, n))
        K[:4, :4] = M
        K[:4, 4:6] = -J_I.T
        K[4:6, :4] = J_I
        if self.locked:
            K[2, 6], K[3, 6], K[6, 2], K[6, 3] = -1.0, 1.0, 1.0, -1.0
        rhs = np.zeros(n)
        rhs[:4] = M @ qd_in
        qd_plus = np.linalg.solve(K, rhs)[:4]
        return np.concatenate((q_new, qd_plus))

    def impact_loss(self, y_minus: np.ndarray, y_plus: np.ndarray) -> float:
        """Kinetic energy lost in the impact, measured with the impact's own M [J]."""
        M, _, _ = self.impact_matrices(y_minus)
        qd_in = self.impact_velocity_in(y_minus)
        qd = y_plus[4:]
        return 0.5 * (qd_in @ M @ qd_in - qd @ M @ qd)

    # ---- kinks of the radius law (docs/model.md, "Kinks") --------------------------------
    def kink_map(self, y: np.ndarray, at: float) -> tuple[np.ndarray, np.ndarray, float]:
        """Velocity jump where the ankle angle crosses the kink ``at`` (0 or pi) of Eq. 4.

        With the radius as a fifth coordinate (kinetic energy T5, ``radius_inertia``), the
        piece with slope b is the constraint rdot = b thdot, and a crossing from slope b_o to
        b_n is a plastic impact onto the new piece: qd+ solves the impulse KKT system

            [M(b_n), -J_n^T; J_n, 0] [qd+; Lam] = [P qd-; 0],
            P qd- = M(b_n) qd- + (b_o - b_n) thdot- (w + b_n mu S),

        (P = E_n^T M5 E_o, the momentum of the old motion in the new piece's coordinates),
        with J_n = J(q, r_k, b_n) and r_k = r1 (kink at 0) or r2 (at pi). Its kinetic loss
        T(b_o, qd-) - T(b_n, qd+) = 1/2 |v- - v+|^2 (in the 5-coordinate metric) is >= 0.
        If thdot+ came out with the opposite sign (the ankle would cross straight back,
        where the old piece's constraint holds instead), the ankle stops at the kink: the
        row S^T qd+ = 0 is added, which satisfies both pieces' constraints.

        The located crossing is a rounding error from th = at; the state is moved (a few
        ulps of th2) strictly onto the old piece's side before the map and onto the new
        piece's side after it, so that each state is evaluated on the piece it belongs to.
        Returns (y- on the old side, y+ on the new side, kinetic loss [J]).
        """
        p = self.params
        thd = y[6] - y[7]
        above = thd > 0.0  # the new piece lies above th = at
        y_minus = _move_to_side(y, at, not above)
        if thd == 0.0:
            return y_minus, y_minus.copy(), 0.0
        r_k = p.r1 if at == 0.0 else p.r2
        b_n = p.b if (at == 0.0) == above else 0.0
        b_o = p.b - b_n
        q, qd = y_minus[:4], y_minus[4:]
        M_o, M_n, J_n = np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((2, 4))
        gen.mass_matrix(q, r_k, b_o, self.pvec, M_o)
        gen.mass_matrix(q, r_k, b_n, self.pvec, M_n)
        gen.contact_jacobian(q, r_k, b_n, self.pvec, J_n)
        wm = np.zeros(5)
        gen.radius_inertia(q, r_k, self.pvec, wm)
        S = np.array([0.0, 0.0, 1.0, -1.0])
        mom = M_n @ qd + (b_o - b_n) * thd * (wm[:4] + b_n * wm[4] * S)
        for rows in (2, 3):
            K = np.zeros((4 + rows, 4 + rows))
            K[:4, :4] = M_n
            K[:4, 4:6] = -J_n.T
            K[4:6, :4] = J_n
            if rows == 3:
                K[:4, 6] = -S
                K[6, :4] = S
            rhs = np.zeros(4 + rows)
            rhs[:4] = mom
            qd_plus = np.linalg.solve(K, rhs)[:4]
            if (qd_plus[2] - qd_plus[3]) * thd >= 0.0:
                break
        loss = 0.5 * (qd @ M_o @ qd - qd_plus @ M_n @ qd_plus)
        y_plus = _move_to_side(np.concatenate((q, qd_plus)), at, above)
        return y_minus, y_plus, float(loss)

    def at_restart(self, name: str, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Hook of the simulator at a RESTART event: the kink map (``kink_map``)."""
        return self.kink_map(y, 0.0 if name == "kink_0" else math.pi)

    # ---- section and progress -----------------------------------------------------------
    def section(self, y: np.ndarray) -> np.ndarray:
        """Free coordinates on the post-impact section: (th1+, th1dot+, th2dot+)."""
        return np.array([y[2], y[6], y[7]])

    def progress(self, y: np.ndarray) -> float:
        return float(y[0])

    def initial_state(self, th1dot: float = 5.0) -> np.ndarray:
        return initial_state(self.params, th1dot)

    # ---- events -------------------------------------------------------------------------
    def _make_events(self) -> list[Event]:
        p = self.params
        alpha = p.alpha
        others = [j for j in range(2, p.legs - 1)]

        def fell_back(t, y):
            return y[6]

        def scuff(t, y):
            h = foot_height(y[1], y[2] + alpha, p.l, p.rd, p.th_d)  # trailing leg
            for j in others:
                h = min(h, foot_height(y[1], y[2] - j * alpha, p.l, p.rd, p.th_d))
            return h

        def th1_zero(t, y):
            return y[2]

        def ankle_rate(t, y):
            return y[6] - y[7]

        def pe_rate(t, y):
            _, _, r, b = self.ankle(y)
            grad = np.zeros(4)
            gen.potential_gradient(y[:4], r, b, self.pvec, grad)
            return grad @ y[4:]

        ev = [
            Event("fell_back", fell_back, -1, EventKind.FAILURE, FELL_BACK,
                  FAILURE_TEXT[FELL_BACK]),
            Event("scuff", scuff, -1, EventKind.FAILURE, SCUFFING,
                  FAILURE_TEXT[SCUFFING]),
            Event("th1_zero", th1_zero, 1, EventKind.MARKER),
            Event("ankle_rate", ankle_rate, 0, EventKind.MARKER),
            Event("pe_rate", pe_rate, -1, EventKind.MARKER),
        ]
        if p.contact == "unilateral":
            def normal_force(t, y):
                return self.stance(y)[1][1]
            ev.append(Event("lift_off", normal_force, -1, EventKind.FAILURE, LIFT_OFF,
                            FAILURE_TEXT[LIFT_OFF]))
        if p.kink_events and not self.locked:
            # g = th - at; the kink map leaves the state strictly on the new side, so a
            # restarted solve does not find the same crossing again.
            ev.append(Event("kink_0", lambda t, y: y[2] - y[3] - _HALF_PI, 0,
                            EventKind.RESTART))
            ev.append(Event("kink_pi", lambda t, y: y[2] - y[3] - _HALF_PI - math.pi, 0,
                            EventKind.RESTART))
        return ev

    # ---- per-step records ---------------------------------------------------------------
    def summarize_step(self, t: np.ndarray, y: np.ndarray,
                       markers: Mapping[str, tuple[np.ndarray, np.ndarray]],
                       y_minus: np.ndarray, y_plus: np.ndarray,
                       restarts: Sequence[float] = (),
                       projected: np.ndarray | None = None) -> dict[str, float]:
        """Radius range, ground-force diagnostics, the phase times and the constraint and
        energy diagnostics of one step.

        ``t, y``: accepted solver points of the step, first = step start, last = impact.
        t1: th1 crosses 0 upwards. t2: time of the largest r in the step, from the interior
        extrema (thdot = 0, located on the dense output) and the two boundaries; flagged when
        a boundary wins. t_pe_peak: largest gravity potential (dV/dt = 0 from above).
        ``restarts``: the kinetic losses of the step's kink maps [J]. stance_energy_change:
        E(y-) - E(step start) [J] (= -damping loss - kink_loss). constraint_gap_max and
        constraint_velocity_max: largest |gap| [m] and |J qd| [m/s] at the accepted points,
        the velocity not at the ``projected`` ones (see ``step_check``).
        """
        p = self.params
        ta, ya = markers.get("ankle_rate", (np.empty(0), np.empty((0, 8))))
        cand_t = np.concatenate(([t[0]], ta, [t[-1]]))
        cand_y = np.vstack((y[:1], ya.reshape(-1, 8), y[-1:]))
        th_all = np.concatenate((y[:, 2] - y[:, 3], cand_y[:, 2] - cand_y[:, 3])) - _HALF_PI
        r_all = np.array([radius(v, p.r1, p.r2)[0] for v in th_all])
        r_cand = r_all[len(t):]
        i2 = int(np.argmax(r_cand))

        lam = np.array([self.stance(yi)[1] for yi in y])
        lam_n, lam_t = lam[:, 1], lam[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(lam_t / lam_n)

        t1s = markers.get("th1_zero", (np.empty(0), None))[0]
        tp, yp = markers.get("pe_rate", (np.empty(0), np.empty((0, 8))))
        pe_t = np.concatenate(([t[0]], tp, [t[-1]]))
        pe_y = np.vstack((y[:1], yp.reshape(-1, 8), y[-1:]))
        pe_v = [gen.potential(v[:4], self.ankle(v)[2], self.pvec) for v in pe_y]
        th_min, th_max = float(th_all.min()), float(th_all.max())
        res = np.array([self.constraint_residual(yi) for yi in y])
        if projected is not None:
            res[projected, 1] = 0.0
        return {
            "r_min": float(r_all.min()),
            "r_max": float(r_all.max()),
            "th_min": th_min,
            "th_max": th_max,
            "off_linear": bool(th_min <= 0.0 or th_max > math.pi),
            "normal_force_min": float(lam_n.min()),
            "friction_ratio_max": float(np.max(ratio)),
            "t1": float(t1s[0]) if len(t1s) else math.nan,
            "t2": float(cand_t[i2]),
            "t2_boundary": bool(i2 == 0 or i2 == len(cand_t) - 1),
            "t_pe_peak": float(pe_t[int(np.argmax(pe_v))]),
            "impact_loss": self.impact_loss(y_minus, y_plus),
            "kinks": float(len(restarts)),
            "kink_loss": float(sum(restarts)),
            "constraint_gap_max": float(res[:, 0].max()),
            "constraint_velocity_max": float(res[:, 1].max()),
            "stance_energy_change": sum(self.energy(y_minus)) - sum(self.energy(y[0])),
        }


# ---- the trailing foot's geometry (test_trailing, test_flight_trailing) -----------------
def trailing_lowest(p, y, th):
    """Height of the trailing foot's lowest point at ankle angle th, from the geometry:
    ankle = hub - l (sin, cos)(phi), centre = ankle - rho (sin, cos)(psi), psi = phi - pi/2
    - th, lowest point = centre - rho."""
    phi = y[2] + p.alpha
    rho = radius(th, p.r1, p.r2)[0]
    psi = phi - 0.5 * math.pi - th
    return y[1] - p.l * math.cos(phi) - rho * math.cos(psi) - rho


def trailing_contact_angle(p, y):
    """The trailing foot's ankle angle on the ground (a bracketing root finder)."""
    return brentq(lambda th: trailing_lowest(p, y, th), 1e-9, math.pi - 1e-9, xtol=1e-15,
                  rtol=1e-15)


def trailing_gradient(p, y, th):
    """(d/dz, d/dth1, d/dth) of the lowest point's height, from trailing_lowest by hand."""
    phi = y[2] + p.alpha
    rho, drho = radius(th, p.r1, p.r2)
    return np.array([1.0, p.l * math.sin(phi) - rho * math.cos(phi - th),
                     rho * math.cos(phi - th) - drho * (1.0 + math.sin(phi - th))])


def touchdown_impulse(J, M, v_minus, v_plus):
    """The impulse of a touchdown from its velocities: lam with J^T lam = M (v+ - v-) (least
    squares), the residual |J^T lam - M (v+ - v-)|_inf, and the kinetic energy lost,
    v-^T M v- / 2 - v+^T M v+ / 2 (a plastic touchdown: lam through the contact alone)."""
    dp = M @ (v_plus - v_minus)
    lam, *_ = np.linalg.lstsq(J.T, dp, rcond=None)
    loss = 0.5 * v_minus @ M @ v_minus - 0.5 * v_plus @ M @ v_plus
    return lam, float(np.abs(J.T @ lam - dp).max()), float(loss)
