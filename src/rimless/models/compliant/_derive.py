"""Symbolic derivation of the stance dynamics and generation of ``_generated.py``.

Run ``python -m rimless.models.compliant._derive`` to rewrite the generated module; the test suite
checks that doing so reproduces the committed file exactly (one source of truth).

The foot radius is piecewise affine in the ankle angle th = th1 - th2 - pi/2
(paper Eq. 4), so on every piece ``r = a0 + b*th`` *exactly*. We derive with that affine
form (second derivative zero, no approximation) and afterwards eliminate ``a0`` in favour
of the current radius value ``r``. The generated functions therefore take ``(r, b)`` for
the piece the ankle is on, and the same code serves the linear piece (b = (r2 - r1)/pi)
and both clamped pieces (b = 0).

Only the standard library ``math`` is used in the output so that the module runs both
as plain Python (the scipy reference path) and under ``numba.njit`` (the fast path).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

# Order of the runtime parameter vector ``p`` passed to every generated function.
# gx = g sin(phi), gz = g cos(phi): gravity in the slope frame is (gx, -gz). Passing the
# components (not phi) keeps trigonometry of constants out of every evaluation.
PARAM_NAMES = ("m", "mf", "s", "Iw", "If", "l", "gx", "gz")

_TARGET = Path(__file__).with_name("_generated.py")


def _symbols():
    q = sp.symbols("x z th1 th2", real=True)
    qd = sp.symbols("xd zd th1d th2d", real=True)
    par = sp.symbols(" ".join(PARAM_NAMES), real=True)
    a0, b, r = sp.symbols("a0 b r", real=True)
    return q, qd, dict(zip(PARAM_NAMES, par)), a0, b, r


def derive() -> dict[str, sp.Matrix]:
    """Return the symbolic stance terms as matrices in (q, qd, r, b, params).

    Positions (slope frame, x downhill, z up):
      hub (x, z); ankle (x - l sin th1, z - l cos th1)                      (Eq. 2)
      foot centre = ankle - r (sin th2, cos th2)                            (Eq. 3)
      foot mass at ankle + s (centre - ankle); contact = (xo, zo - r)        (Eq. 6)
    T = m|v_hub|^2/2 + Iw th1d^2/2 + mf|v_foot|^2/2 + If th2d^2/2
    V = gz z - gx x summed over the hub and the foot mass, (gx, gz) = g (sin phi, cos phi)
    M = d^2 T / d qd^2,  h = (d/dq dT/dqd) qd - dT/dq + dV/dq              (Eq. 1)
    T5(q, r, qd, rd): T with the radius as a fifth coordinate; w = d^2 T5/(d qd d rd),
    mu = d^2 T5/d rd^2, so that M(b) = M0 + b (w S^T + S w^T) + b^2 mu S S^T
    (S = [0, 0, 1, -1], M0 = M(b = 0)); the kink map uses them (docs/model.md)
    J qd = [d/dt xo - r th2d, d/dt (zo - r)],  Jdq = d(J qd)/dq . qd         (Eqs. 7-10)
    """
    q, qd, P, a0, b, r = _symbols()
    x, z, th1, th2 = q
    m, mf, s, Iw, If, l, gx, gz = (P[n] for n in PARAM_NAMES)
    qv, qdv = sp.Matrix(q), sp.Matrix(qd)

    th = th1 - th2 - sp.pi / 2
    r_expr = a0 + b * th  # exact on each piece of Eq. 4
    xa, za = x - l * sp.sin(th1), z - l * sp.cos(th1)
    xo, zo = xa - r_expr * sp.sin(th2), za - r_expr * sp.cos(th2)
    xf, zf = xa + s * (xo - xa), za + s * (zo - za)

    def vel(expr):
        return (sp.Matrix([expr]).jacobian(qv) * qdv)[0]

    T = (m * (qd[0] ** 2 + qd[1] ** 2) + Iw * qd[2] ** 2
         + mf * (vel(xf) ** 2 + vel(zf) ** 2) + If * qd[3] ** 2) / 2
    V = gz * (m * z + mf * zf) - gx * (m * x + mf * xf)

    dT_dqd = sp.Matrix([T]).jacobian(qdv).T
    M = dT_dqd.jacobian(qdv)
    gradV = sp.Matrix([V]).jacobian(qv).T
    h = dT_dqd.jacobian(qv) * qdv - sp.Matrix([T]).jacobian(qv).T + gradV

    # Radius as a fifth coordinate with rate rd (positions at r = rho, then rho -> r_expr):
    # w = d^2 T5 / (d qd d rd) and mu = d^2 T5 / d rd^2 couple the radius rate to the rest;
    # the kink map (a jump of dr/dth) needs them, since T on a piece is T5 with rd = b thd.
    rho, rhod = sp.symbols("rho rhod", real=True)
    q5, qd5 = sp.Matrix([*q, rho]), sp.Matrix([*qd, rhod])
    xf5, zf5 = xa - s * rho * sp.sin(th2), za - s * rho * sp.cos(th2)
    v5 = [(sp.Matrix([e]).jacobian(q5) * qd5)[0] for e in (xf5, zf5)]
    T5 = (m * (qd[0] ** 2 + qd[1] ** 2) + Iw * qd[2] ** 2 + mf * (v5[0] ** 2 + v5[1] ** 2)
          + If * qd[3] ** 2) / 2
    dT5 = sp.Matrix([T5]).jacobian(qd5).T.jacobian(qd5)
    w5 = sp.Matrix(dT5[:4, 4]).subs(rho, r_expr)
    mu5 = sp.Matrix([dT5[4, 4]])

    vc = sp.Matrix([vel(xo) - r_expr * qd[3], vel(zo - r_expr)])
    J = vc.jacobian(qdv)
    Jdq = vc.jacobian(qv) * qdv

    # Eliminate a0 in favour of the radius value r on the current piece.
    sub = {a0: r - b * th}
    out = {
        "M": M, "h": h, "J": J, "Jdq": Jdq,
        "V": sp.Matrix([V]), "gradV": gradV,
        "foot": sp.Matrix([xf, zf]), "centre": sp.Matrix([xo, zo]),
        "w": w5, "mu": mu5,
    }
    # Expand sin/cos(th1 - th2) into products of sin/cos(th1) and sin/cos(th2), which the
    # code needs anyway: four trigonometric calls per evaluation instead of six.
    diff = {sp.sin(th1 - th2): sp.sin(th1) * sp.cos(th2) - sp.cos(th1) * sp.sin(th2),
            sp.cos(th1 - th2): sp.cos(th1) * sp.cos(th2) + sp.sin(th1) * sp.sin(th2)}
    return {k: sp.simplify(v.subs(sub)).subs(diff) for k, v in out.items()}


_HEADER = (
    '''"""GENERATED by ``python -m rimless.models.compliant._derive`` (sympy {version}). '''
    '''Do not edit.

Stance terms of the compliant-foot rimless wheel in the slope frame. Arguments:
  y = (x, z, th1, th2, xd, zd, th1d, th2d) the state, q its first four entries (a full
  state may be passed for q), r = foot radius and b = dr/dth on the current
  piece of Eq. 4, p = (m, mf, s, Iw, If, l, gx, gz) (see ``PARAM_NAMES``), with
  (gx, gz) = g (sin(phi), cos(phi)): gravity in the slope frame is (gx, -gz).
Pure ``math``: runs as plain Python and under ``numba.njit``.
"""

import math

PARAM_NAMES = {names!r}
''')


# The ``*_trig`` variants read cos/sin of th1 and th2 from ``tr`` = (cos th1, sin th1,
# cos th2, sin th2) instead of calling them (the engine's trig cache); the plain function
# computes the four values and calls its variant, so each expression is emitted once and the
# plain results are those of the same floating-point operations as before the split.
_TRIG = {"math.cos(th1)": "tr[0]", "math.sin(th1)": "tr[1]", "math.cos(th2)": "tr[2]",
         "math.sin(th2)": "tr[3]"}


def _trig_variant(src: str, name: str) -> str:
    """The text of ``name``'s variant taking ``tr`` (``_TRIG``) for its angles."""
    head, body = src.split("\n", 1)
    args = head[head.index("(") + 1:head.index(")")].split(", ")
    args = ["tr"] + [a for a in args if a != "q"]
    for call, ref in _TRIG.items():
        body = body.replace(call, ref)
    lines = [ln for ln in body.split("\n")
             if ln not in ("    th1 = q[2]", "    th2 = q[3]", "    th1 = y[2]", "    th2 = y[3]")]
    body = "\n".join(lines)
    if re.search(r"\bth[12]\b|\bq\[", body):  # an angle outside cos/sin (or a coordinate)
        raise ValueError(f"{name}: not a function of the angles' cos/sin alone")
    doc_end = body.index('"""', body.index('"""') + 3) + 3
    body = (body[:doc_end - 3] + " (cos/sin of th1, th2 from tr)" + body[doc_end - 3:])
    return f"def {name}_trig({', '.join(args)}):\n" + body


def _split_trig(src: str, name: str) -> list[str]:
    """``name`` (emitted in ``src``) as two functions: ``name_trig`` with the body
    (``_trig_variant``), and ``name`` computing the angles' cos/sin and calling it."""
    head, body = src.split("\n", 1)
    args = head[head.index("(") + 1:head.index(")")].split(", ")
    v = args[0]  # the state or coordinates, th1 = v[2], th2 = v[3]
    tr = ", ".join(f"math.{f}({v}[{i}])" for i in (2, 3) for f in ("cos", "sin"))
    call = ", ".join(a for a in args if a != "q")
    doc = body.split("\n", 1)[0]
    return [f"{head}\n{doc}\n    {name}_trig(({tr}), {call})\n", _trig_variant(src, name)]


def _emit(name, doc, args, unpack, outputs, exprs, returns_scalar=False):
    """Emit one function: CSE over all outputs, assignments into the out arrays."""
    flat: list[Any] = []  # the sympy expressions
    targets: list[str | None] = []  # None: the function returns the value
    for out_name, mat in zip(outputs, exprs):
        rows, cols = mat.shape
        for i in range(rows):
            for j in range(cols):
                flat.append(mat[i, j])
                if returns_scalar:
                    targets.append(None)
                elif cols == 1 and out_name not in ("M", "J"):
                    targets.append(f"{out_name}[{i}]")
                else:
                    targets.append(f"{out_name}[{i}, {j}]")
    repl, reduced = sp.cse(flat, symbols=sp.numbered_symbols("t"), optimizations="basic")
    printer = PythonCodePrinter({"standard": "python3", "fully_qualified_modules": True})
    lines = [f"def {name}({', '.join(args)}):", f'    """{doc}"""']
    lines += unpack
    for sym, e in repl:
        lines.append(f"    {sym} = {printer.doprint(e)}")
    if returns_scalar:
        lines.append(f"    return {printer.doprint(reduced[0])}")
    else:
        for t, e in zip(targets, reduced):
            lines.append(f"    {t} = {printer.doprint(e)}")
    return "\n".join(lines) + "\n"


def generate_source() -> str:
    """Return the text of ``_generated.py`` for the current derivation."""
    d = derive()
    qn = {"q": ["x", "z", "th1", "th2"]}
    yn = {"y": ["x", "z", "th1", "th2", "xd", "zd", "th1d", "th2d"]}
    pn = {"p": list(PARAM_NAMES)}

    def used(exprs, names):
        free = set().union(*(e.free_symbols for e in exprs))
        fnames = {str(s) for s in free}
        return {k: [n if n in fnames else "_" for n in v] for k, v in names.items()}

    def unpack(exprs, *groups):
        lines = []
        for g in groups:
            for arr, names in used(exprs, g).items():
                lines += [f"    {n} = {arr}[{i}]" for i, n in enumerate(names) if n != "_"]
        return lines

    parts = [_HEADER.format(version=sp.__version__, names=PARAM_NAMES)]
    ex = [d["M"], d["h"], d["J"], d["Jdq"]]
    parts.append(_emit(
        "stance_terms",
        "Fill M (4x4), h (4), J (2x4) and Jdq = Jdot qd (2) in place (Eqs. 1, 8, 10).",
        ["y", "r", "b", "p", "M", "h", "J", "Jdq"],
        unpack(ex, yn, pn), ["M", "h", "J", "Jdq"], ex))
    parts[-1:] = _split_trig(parts[-1], "stance_terms")
    ex = [d["M"]]
    parts.append(_emit(
        "mass_matrix", "Fill the mass matrix M (4x4) in place.",
        ["q", "r", "b", "p", "M"], unpack(ex, qn, pn), ["M"], ex))
    ex = [d["J"]]
    parts.append(_emit(
        "contact_jacobian", "Fill the contact Jacobian J (2x4) in place (Eq. 8).",
        ["q", "r", "b", "p", "J"], unpack(ex, qn, pn), ["J"], ex))
    parts[-1:] = _split_trig(parts[-1], "contact_jacobian")
    ex = [d["V"]]
    parts.append(_emit(
        "potential", "Gravity potential energy of hub and foot mass [J].",
        ["q", "r", "p"], unpack(ex, qn, pn), ["V"], ex, returns_scalar=True))
    ex = [d["gradV"]]
    parts.append(_emit(
        "potential_gradient", "Fill dV/dq (4) in place.",
        ["q", "r", "b", "p", "out"], unpack(ex, qn, pn), ["out"], ex))
    parts[-1:] = _split_trig(parts[-1], "potential_gradient")
    ex = [sp.Matrix([*d["w"], *d["mu"]])]
    parts.append(_emit(
        "radius_inertia",
        "Fill out (5) with w = d^2 T5/(d qd d rd) (4) and mu = d^2 T5/d rd^2: the inertia "
        "coupling of the radius rate (the kink map).",
        ["q", "r", "p", "out"], unpack(ex, qn, pn), ["out"], ex))
    ex = [d["foot"], d["centre"]]
    parts.append(_emit(
        "foot_points", "Fill out (4) with the foot-mass position and the foot-circle centre.",
        ["q", "r", "p", "out"], unpack(ex, qn, pn), ["out"],
        [sp.Matrix([*d["foot"], *d["centre"]])]))
    return "\n\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    _TARGET.write_text(generate_source())
    print(f"wrote {_TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
