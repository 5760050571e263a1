"""Animate the walker: all legs with their feet, the slope, the contact point, the time.

Any model that declares its drawing (``ModelSpec.geometry``: named polylines of a state)
is animated from them (``geometry_scene``); the compliant wheel has its own, described
here. The stance foot is drawn at its current radius and orientation, the other feet in
their designed shape (radius r_d). With the physical contact (``--contact flight``) the stance
foot turns green in flight, with a dotted line down to the ground in place of the contact
marker, and orange while it slides, the sliding contact point leaving an orange trace on the
ground. Frames are sampled every 1/fps s of simulated time and played
at fps frames per second, i.e. in real time. GIF through Pillow, MP4 through the ffmpeg that
the imageio-ffmpeg package ships; the file suffix chooses.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from rimless.hybrid.options import PeriodOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.simulate import simulate
from rimless.hybrid.spec import resolve
from rimless.models.compliant.kernels import radius
from rimless.models.compliant.params import Params

__all__ = ["animate", "scene", "geometry_scene"]

# [s] the sampling of the simulated trajectory: a flight at Table I, slope 0.18 lasts tens of
# ms, so 2 ms catch it on every step, at 5 x 10^5 samples per animated 1000 s.
FLIGHT_SAMPLE = 2e-3


def _world(x, z, phi):
    """Slope frame (x downhill along the slope, z normal) to the page (X right, Y up)."""
    return x * math.cos(phi) + z * math.sin(phi), -x * math.sin(phi) + z * math.cos(phi)


def _foot_arc(cx, cz, r, th2, n=40):
    """Half of the foot circle, from the ankle point round the sole (slope frame): for the
    stance foot this passes through the contact point."""
    a0 = math.atan2(math.cos(th2), math.sin(th2))  # direction centre -> ankle
    ang = np.linspace(a0, a0 + math.pi, n)
    return cx + r * np.cos(ang), cz + r * np.sin(ang)


def animate(params: Any = None, out: str | Path = "walk.gif", seconds: float | None = None,
            fps: int = 25, start: float = 0.0, dpi: int = 100, model: Any = None) -> Path:
    """Write an animation of ``seconds`` of walking from ``start`` (both in the model's
    time unit; ``seconds`` by default the model's ``ModelSpec.animation``) to ``out``.
    ``params``: any model's (default: the compliant wheel's, or ``model``'s defaults);
    ``model``: a registered name or a ModelSpec. The compliant wheel is drawn by
    ``scene``, any other model by its ``ModelSpec.geometry`` (``geometry_scene``); a
    model that declares none is refused (ParameterError) before anything is simulated."""
    spec = resolve(model if model is not None else params)
    params = spec.params_type() if params is None else params
    compliant = isinstance(params, Params)
    if not compliant and spec.geometry is None:
        raise ParameterError(f"model: expected a model that declares its drawing "
                             f"(ModelSpec.geometry), received the {spec.name} model, which "
                             "declares none")
    seconds = spec.animation if seconds is None else seconds
    unit = spec.time_unit
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ParameterError(f"out: expected a .gif or .mp4 file name, received {str(out)!r}")
    if not (seconds > 0 and math.isfinite(seconds)):
        raise ParameterError(f"seconds: expected a finite number > 0, received {seconds!r}")
    if not (isinstance(fps, int) and 1 <= fps <= 120):
        raise ParameterError(f"fps: expected an integer in [1, 120], received {fps!r}")
    if not (start >= 0 and math.isfinite(start)):
        raise ParameterError(f"start: expected a time >= 0 [{unit}], received {start!r}")
    dt = 1.0 / fps
    # sampled finer than the frames (FLIGHT_SAMPLE) so that a short flight or slide between
    # two frames still marks the frame that follows it
    res = simulate(params, start + seconds + dt, model=spec, engine="fast",
                   dense=min(dt, FLIGHT_SAMPLE) if compliant else dt,
                   period=PeriodOptions(max_extension=0.0, confirm=False))  # gait class unused
    tr = res.trajectory
    assert tr is not None, "simulate(dense=...) always samples a trajectory"
    # one sample per frame time (after an impact keep the post-impact state)
    times = start + dt * np.arange(int(round(seconds * fps)))
    idx = np.searchsorted(tr.t, times, side="right") - 1
    idx = idx[idx >= 0]
    if idx.size == 0 or tr.t[-1] < start:
        raise ParameterError(f"start: the simulation ended at t = {res.t_final:.3g} {unit} "
                             f"({res.status.value}), before the animation starts")

    from rimless.plotting.figures import matplotlib_module

    matplotlib = matplotlib_module()
    from matplotlib import animation

    if compliant:
        fig, draw, _ = scene(params, tr, idx, dpi=dpi, solver=res.solver)
    else:
        fig, draw, _ = geometry_scene(spec, params, tr, res.steps, idx, dpi=dpi)
    anim = animation.FuncAnimation(fig, draw, frames=len(idx), blit=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    from rimless._outputs import atomic_output

    with atomic_output(out) as tmp:
        if suffix == ".gif":
            anim.save(tmp, writer=animation.PillowWriter(fps=fps))
        else:
            import imageio_ffmpeg

            # only for this save: the user's rcParams stay as they were
            with matplotlib.rc_context({"animation.ffmpeg_path":
                                        imageio_ffmpeg.get_ffmpeg_exe()}):
                anim.save(tmp, writer=animation.FFMpegWriter(
                    fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"]))
    return out


def scene(p: Params, tr, idx: np.ndarray, dpi: int = 100, solver=None):
    """The animation's figure and its frame function: ``(fig, draw, artists)``; ``draw(i)``
    shows the state ``tr.y[idx[i]]``. The stance foot is red on the ground, green in flight
    (``plotting.physical.flight_mask``) with a dotted line down to the ground and no
    contact marker, orange while it slides (``slide_mask``); the contact point's positions
    while sliding stay drawn on the ground as its trace. ``artists``: name -> artist."""
    from rimless.plotting.figures import subplots
    from rimless.plotting.physical import (
        FLIGHT_SHADE,
        SLIDE_SHADE,
        clearance,
        flight_mask,
        slide_mask,
        spans,
    )

    lo, hi = int(idx[0]), int(idx[-1]) + 1  # the samples the frames span
    span = SimpleNamespace(t=tr.t[lo:hi], y=tr.y[lo:hi],
                           mode=None if getattr(tr, "mode", None) is None
                           else np.asarray(tr.mode)[lo:hi])
    at = idx - lo
    since = np.r_[at[0], at[:-1] + 1]  # a frame's samples: since the previous frame's

    def per_frame(mask):
        """True where any sample of the frame's interval is: a flight (a slide) shorter
        than a frame is not lost between two frames."""
        c = np.r_[0, np.cumsum(mask)]
        return c[at + 1] - c[np.minimum(since, at)] > 0

    in_air, on_slide = flight_mask(span, p, solver), slide_mask(span, p, solver)
    flying, sliding = per_frame(in_air), per_frame(on_slide)
    airborne = in_air[at]  # the drawn state itself is off the ground
    sub = SimpleNamespace(t=tr.t[idx], y=tr.y[idx])
    phi = p.slope
    fig, ax = subplots(figsize=(6.4, 4.0), dpi=dpi)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ground, = ax.plot([], [], color="saddlebrown", lw=2)
    trace, = ax.plot([], [], color=SLIDE_SHADE, lw=4, solid_capstyle="butt", alpha=0.9)
    legs = [ax.plot([], [], color="0.2", lw=1.6)[0] for _ in range(p.legs)]
    feet = [ax.plot([], [], color="tab:blue", lw=2.2)[0] for _ in range(p.legs)]
    hub, = ax.plot([], [], "o", color="0.1", ms=7)
    contact, = ax.plot([], [], "o", color="tab:red", ms=5)
    gap, = ax.plot([], [], ":", color="tab:green", lw=1.2)
    stamp = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9, va="top")
    state = ax.text(0.02, 0.86, "", transform=ax.transAxes, fontsize=9, va="top",
                    fontweight="bold")
    ax.text(0.98, 0.95, f"slope {phi:g} rad, k {p.k:g} N/m, c {p.c:g} N s/m, "
            f"$r_d$ {p.rd * 1e3:g} mm", transform=ax.transAxes, fontsize=8, va="top",
            ha="right")
    # the timeline: flight and sliding over the animation, the frame's time as a cursor (a
    # flight of a fraction of a millimetre is not visible in the drawing itself)
    tl = ax.inset_axes([0.08, 0.03, 0.84, 0.05])
    for a, b in spans(span.t, in_air):
        tl.axvspan(a, b, color=FLIGHT_SHADE, lw=0)
    for a, b in spans(span.t, on_slide):
        tl.axvspan(a, b, color=SLIDE_SHADE, lw=0)
    tl.set_xlim(span.t[0], max(span.t[-1], span.t[0] + 1e-9))
    tl.set_yticks([])
    tl.tick_params(labelsize=6, length=2, pad=1)
    tl.set_title("flight (green) and sliding (orange)", fontsize=6, pad=1.5)
    cursor = tl.axvline(span.t[0], color="k", lw=1.0)
    gap_mm = clearance(sub.y, p) * 1e3
    half = 2.2 * p.l
    # slope-frame x of the stance foot's lowest point per frame (the contact point on the
    # ground): x - l sin th1 - r sin th2
    r_all = np.array([radius(v, p.r1, p.r2)[0] for v in sub.y[:, 2] - sub.y[:, 3] - math.pi / 2])
    x_low = sub.y[:, 0] - p.l * np.sin(sub.y[:, 2]) - r_all * np.sin(sub.y[:, 3])
    colors = {"stance foot": "tab:red", "flight": "tab:green", "sliding": SLIDE_SHADE}

    def draw(i):
        y = sub.y[i]
        x, z, th1, th2 = y[:4]
        r, _ = radius(th1 - th2 - math.pi / 2, p.r1, p.r2)  # the stance foot (Eq. 4)
        X, Y = _world(x, z, phi)
        ax.set_xlim(X - half * 1.6, X + half * 1.6)
        ax.set_ylim(Y - half, Y + half * 0.8)
        gx = np.array([x - 3 * half, x + 3 * half])
        GX, GY = _world(gx, np.zeros(2), phi)
        ground.set_data(GX, GY)
        what = "flight" if flying[i] else ("sliding" if sliding[i] else "stance foot")
        for j in range(p.legs):
            a = th1 - j * p.alpha
            ax_, az = x - p.l * math.sin(a), z - p.l * math.cos(a)
            if j == 0:
                rr, t2 = r, th2
            else:
                rr, t2 = p.rd, a - math.pi / 2 - p.th_d
            cx, cz = ax_ - rr * math.sin(t2), az - rr * math.cos(t2)
            legs[j].set_data(*_world(np.array([x, ax_]), np.array([z, az]), phi))
            fx, fz = _foot_arc(cx, cz, rr, t2)
            feet[j].set_data(*_world(fx, fz, phi))
            feet[j].set_color(colors[what] if j == 0 else "tab:blue")
            if j == 0:
                low = _world(cx, cz - rr, phi)
                if airborne[i]:  # no contact: the gap from the foot's lowest point down
                    contact.set_data([], [])
                    gap.set_data(*_world(np.array([cx, cx]), np.array([cz - rr, 0.0]), phi))
                else:
                    contact.set_data([low[0]], [low[1]])
                    gap.set_data([], [])
        tx = x_low[:i + 1][sliding[:i + 1]]  # the trace of the sliding contact so far
        trace.set_data(*_world(tx, np.zeros(tx.size), phi))
        hub.set_data([X], [Y])
        stamp.set_text(f"t = {sub.t[i]:6.2f} s   r = {r * 1e3:5.2f} mm")
        cursor.set_xdata([sub.t[i], sub.t[i]])
        if airborne[i]:
            msg = f"in flight (foot {max(gap_mm[i], 0.0):.3f} mm above the ground)"
        elif flying[i]:
            msg = "flew since the last frame"
        else:
            msg = "sliding" if sliding[i] else ""
        state.set_text(msg)
        state.set_color(colors[what])
        return [ground, trace, hub, contact, gap, stamp, state, cursor, *legs, *feet]

    artists = {"ground": ground, "trace": trace, "hub": hub, "contact": contact, "gap": gap,
               "stamp": stamp, "state": state, "cursor": cursor, "timeline": tl, "legs": legs,
               "feet": feet}
    return fig, draw, artists


def geometry_scene(spec, params: Any, tr, steps, idx: np.ndarray, dpi: int = 100):
    """The animation of a model that declares its drawing: ``(fig, draw, artists)``;
    ``draw(i)`` shows ``spec.geometry(params, tr.y[idx[i]], walked)``, ``walked`` the
    step lengths of the steps before that sample's (the ``"ground"`` polyline brown, a
    one-point polyline as a dot, the others as legs), the view following the drawing's
    centre. ``artists``: polyline name -> line, and ``"stamp"``, the time."""
    from rimless.plotting.figures import subplots

    walked = np.r_[0.0, np.cumsum(np.nan_to_num(np.asarray(steps.step_length, float)))]
    k = np.minimum(np.asarray(tr.step)[idx], walked.size - 1)
    frames = [{n: np.asarray(v, dtype=float).reshape(-1, 2)
               for n, v in spec.geometry(params, tr.y[i], float(walked[j])).items()}
              for i, j in zip(idx, k)]

    def centre(f):
        pts = np.vstack([v for n, v in f.items() if n != "ground"] or [np.zeros((1, 2))])
        return pts.mean(axis=0), pts

    c0, pts0 = centre(frames[0])
    half = max(1.6 * float(np.max(np.abs(pts0 - c0))), 1e-9)
    fig, ax = subplots(figsize=(6.4, 4.0), dpi=dpi)
    ax.set_aspect("equal")
    ax.set_axis_off()
    lines = {}
    for n, v in frames[0].items():
        if n == "ground":
            lines[n], = ax.plot([], [], color="saddlebrown", lw=2)
        elif len(v) == 1:
            lines[n], = ax.plot([], [], "o", color="0.1", ms=7, zorder=3)
        else:
            lines[n], = ax.plot([], [], color="0.2", lw=1.8)
    stamp = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9, va="top")
    values = ", ".join(f"{n} {v:g}" for n, v in params.to_dict().items()
                       if isinstance(v, (int, float)) and not isinstance(v, bool))
    ax.text(0.98, 0.95, f"{spec.name}: {values}"[:90], transform=ax.transAxes, fontsize=8,
            va="top", ha="right")

    def draw(i):
        f = frames[i]
        c, _ = centre(f)
        ax.set_xlim(c[0] - 1.6 * half, c[0] + 1.6 * half)
        ax.set_ylim(c[1] - half, c[1] + half)
        for n, line in lines.items():
            v = f.get(n, np.empty((0, 2)))
            line.set_data(v[:, 0], v[:, 1])
        stamp.set_text(f"t = {tr.t[idx[i]]:6.2f} {spec.time_unit}")
        return [*lines.values(), stamp]

    return fig, draw, {**lines, "stamp": stamp}
