"""The Runge-Kutta methods of the engines: RK45 (the default) and DOP853.

``SolverOptions.method`` picks one per run. The compiled engine is built per (model,
method) (``rimless.hybrid.compiled.engine``): the loop ``_loop.py`` followed by the
method's part (``fragment``), so that a run compiles only the method it uses. The scipy
reference runs ``solve_ivp`` with the same method name.

- ``"RK45"``: Dormand-Prince 5(4) with scipy's quartic dense output (``_rk45.py``), the
  paper's method and the default of ``simulate`` and batches.
- ``"DOP853"``: the explicit Runge-Kutta pair of order 8 of Dormand and Prince with the
  error estimators of orders 5 and 3 and the dense output of order 7 (Hairer, Norsett and
  Wanner, Solving Ordinary Differential Equations I, 2nd ed., Sec. II.5 and II.6; their
  Fortran code DOP853), as scipy's ``DOP853`` step by step: 12 stages per attempted step
  (the 13th, at the step's end, is the next step's first), the combined error norm
  ``|h| E5^2 / sqrt((E5^2 + 0.01 E3^2) n)``, the step-size exponent -1/8, and three more
  stages for the dense output where it is asked for (an event located, a dense sample).
  The default of the analysis solver (``rimless.analysis.stepmap.ANALYSIS_SOLVER``) at
  rtol = atol = 1e-10, where it takes some 4-6 times fewer right-hand sides than RK45.

The DOP853 coefficients below are the published ones (the stage weights a_sj by row, b,
the error weights of orders 5 and 3 and the dense output's), as float64; a test checks
them against the order conditions and scipy's own table.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["METHODS", "STAGES", "fragment"]

METHODS = ("RK45", "DOP853")
# right-hand sides per attempted step (the last stage is the next step's first, FSAL)
STAGES = {"RK45": 6, "DOP853": 12}

_HERE = Path(__file__).resolve().parent

# ---- DOP853 (Dormand-Prince 8(5,3)) -------------------------------------------------------
# A[s] = {j: a_sj}: the stages 1..11 (stage 0 is the flow at the step's start); stage 12,
# at the step's end, has the weights B; the dense output's stages 13..15 read stage 12 too.
A = {
    1: {0: 0.05260015195876773},
    2: {0: 0.0197250569845379, 1: 0.0591751709536137},
    3: {0: 0.02958758547680685, 2: 0.08876275643042054},
    4: {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    5: {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    6: {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    7: {0: 0.03709200011850479, 3: 0.17038392571223998, 4: 0.10726203044637328,
         5: -0.015319437748624402, 6: 0.008273789163814023},
    8: {0: 0.6241109587160757, 3: -3.3608926294469414, 4: -0.868219346841726,
         5: 27.59209969944671, 6: 20.154067550477894, 7: -43.48988418106996},
    9: {0: 0.47766253643826434, 3: -2.4881146199716677, 4: -0.590290826836843,
         5: 21.230051448181193, 6: 15.279233632882423, 7: -33.28821096898486,
         8: -0.020331201708508627},
    10: {0: -0.9371424300859873, 3: 5.186372428844064, 4: 1.0914373489967295,
         5: -8.149787010746927, 6: -18.52006565999696, 7: 22.739487099350505,
         8: 2.4936055526796523, 9: -3.0467644718982196},
    11: {0: 2.273310147516538, 3: -10.53449546673725, 4: -2.0008720582248625,
         5: -17.9589318631188, 6: 27.94888452941996, 7: -2.8589982771350235,
         8: -8.87285693353063, 9: 12.360567175794303, 10: 0.6433927460157636},
    13: {0: 0.056167502283047954, 6: 0.25350021021662483, 7: -0.2462390374708025,
         8: -0.12419142326381637, 9: 0.15329179827876568, 10: 0.00820105229563469,
         11: 0.007567897660545699, 12: -0.008298},
    14: {0: 0.03183464816350214, 5: 0.028300909672366776, 6: 0.053541988307438566,
         7: -0.05492374857139099, 10: -0.00010834732869724932, 11: 0.0003825710908356584,
         12: -0.00034046500868740456, 13: 0.1413124436746325},
    15: {0: -0.42889630158379194, 5: -4.697621415361164, 6: 7.683421196062599,
         7: 4.06898981839711, 8: 0.3567271874552811, 12: -0.0013990241651590145,
         13: 2.9475147891527724, 14: -9.15095847217987},
}
B = {0: 0.054293734116568765, 5: 4.450312892752409, 6: 1.8915178993145003,
     7: -5.801203960010585, 8: 0.3111643669578199, 9: -0.1521609496625161,
     10: 0.20136540080403034, 11: 0.04471061572777259}
E5 = {0: 0.01312004499419488, 5: -1.2251564463762044, 6: -0.4957589496572502,
      7: 1.6643771824549864, 8: -0.35032884874997366, 9: 0.3341791187130175,
      10: 0.08192320648511571, 11: -0.022355307863886294}
E3 = {0: -0.18980075407240762, 5: 4.450312892752409, 6: 1.8915178993145003,
      7: -5.801203960010585, 8: -0.4226823213237919, 9: -0.1521609496625161,
      10: 0.20136540080403034, 11: 0.02265179219836082}
D = (
    {0: -8.428938276109013, 5: 0.5667149535193777, 6: -3.0689499459498917,
     7: 2.38466765651207, 8: 2.117034582445028, 9: -0.871391583777973, 10: 2.2404374302607883,
     11: 0.6315787787694688, 12: -0.08899033645133331, 13: 18.148505520854727,
     14: -9.194632392478356, 15: -4.436036387594894},
    {0: 10.427508642579134, 5: 242.28349177525817, 6: 165.20045171727028,
     7: -374.5467547226902, 8: -22.113666853125306, 9: 7.733432668472264,
     10: -30.674084731089398, 11: -9.332130526430229, 12: 15.697238121770845,
     13: -31.139403219565178, 14: -9.35292435884448, 15: 35.81684148639408},
    {0: 19.985053242002433, 5: -387.0373087493518, 6: -189.17813819516758,
     7: 527.8081592054236, 8: -11.57390253995963, 9: 6.8812326946963, 10: -1.0006050966910838,
     11: 0.7777137798053443, 12: -2.778205752353508, 13: -60.19669523126412,
     14: 84.32040550667716, 15: 11.99229113618279},
    {0: -25.69393346270375, 5: -154.18974869023643, 6: -231.5293791760455,
     7: 357.6391179106141, 8: 93.40532418362432, 9: -37.45832313645163, 10: 104.0996495089623,
     11: 29.8402934266605, 12: -43.53345659001114, 13: 96.32455395918828,
     14: -39.17726167561544, 15: -149.72683625798564},
)
# nodes c_s (the flow is autonomous: they only document the tableau, sum_j a_sj = c_s)
C = (0.0, 0.0526001519587677318785587544488, 0.0789002279381515978178381316732,
     0.118350341907227396726757197510, 0.281649658092772603273242802490, 1 / 3, 0.25,
     4 / 13, 127 / 195, 0.6, 6 / 7, 1.0, 1.0, 0.1, 0.2, 7 / 9)


def _chain(terms: list[tuple[int, float]], k: str) -> str:
    """sum_j w_j K[j, i] as fused multiply-adds in ascending j (``k``: the K array)."""
    j0, w0 = terms[0]
    acc = f"{k}[{j0}, i] * {w0!r}"
    for j, w in terms[1:]:
        acc = f"_fma({k}[{j}, i], {w!r}, {acc})"
    return acc


def _dop853_sums() -> str:
    """The generated stage sums of DOP853: straight-line code per stage over the
    components, the tableau's zeros left out, each multiply-add fused (as RK45's)."""
    out = []
    # two functions, each inlined where its stages are taken (the step's, the dense
    # output's): one of all 15 would be inlined, and compiled, twice
    for name, doc, rows in (
            ("stage_state", "1..12 (12: the weights b, the step's end)",
             [(s, A[s]) for s in range(1, 12)] + [(12, B)]),
            ("extra_state", "13..15 (the dense output's)", [(s, A[s]) for s in (13, 14, 15)])):
        out += ['', '', '@numba.njit(inline="always", **_OPTS)',
                f'def {name}(s, y, KS, h, out):',
                '    """out = y + h sum_j a_sj K_j, the state of stage s',
                f'    {doc} of the step from y."""']
        for n, (s, a) in enumerate(rows):
            kw = "if" if n == 0 else "elif" if n < len(rows) - 1 else "else"
            out.append(f"    {kw} s == {s}:" if kw != "else" else "    else:")
            out.append("        for i in range(N):")
            out.append(f"            out[i] = _fma({_chain(sorted(a.items()), 'KS')}, h, y[i])")
    for name, e in (("err5_sum", E5), ("err3_sum", E3)):
        out += ['', '', '@numba.njit(inline="always", **_OPTS)', f'def {name}(KS, i):',
                f'    """sum_j E{name[3]}_j K_j[i], the order-{name[3]} error estimate over h."""',
                f"    return {_chain(sorted(e.items()), 'KS')}"]
    out += ['', '', '@numba.njit(inline="always", **_OPTS)', 'def dense_rows(KS, h, Q):',
            '    """Q[3 + r] = h sum_j D_rj K_j (the dense output\'s rows 3..6)."""',
            '    for i in range(N):']
    for r in range(4):
        out.append(f"        Q[{3 + r}, i] = h * ({_chain(sorted(D[r].items()), 'KS')})")
    return "\n".join(out) + "\n"


def fragment(method: str) -> str:
    """The method's part of the compiled engine's text (after ``_loop.py``)."""
    if method == "RK45":
        return (_HERE / "_rk45.py").read_text()
    if method == "DOP853":
        return (_HERE / "_dop853.py").read_text() + _dop853_sums()
    raise ValueError(f"method: expected one of {', '.join(METHODS)}, received {method!r}")
