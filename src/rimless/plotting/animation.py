"""Animate the walker: all legs with their feet, the slope, the contact point, the time.

The stance foot is drawn at its current radius and orientation, the other feet in their
designed shape (radius r_d). Frames are sampled every 1/fps s of simulated time and played
at fps frames per second, i.e. in real time. GIF through Pillow, MP4 through the ffmpeg that
the imageio-ffmpeg package ships; the file suffix chooses.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from rimless.hybrid.options import PeriodOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.simulate import simulate
from rimless.models.compliant.kernels import radius
from rimless.models.compliant.params import Params

__all__ = ["animate"]


def _world(x, z, phi):
    """Slope frame (x downhill along the slope, z normal) to the page (X right, Y up)."""
    return x * math.cos(phi) + z * math.sin(phi), -x * math.sin(phi) + z * math.cos(phi)


def _foot_arc(cx, cz, r, th2, n=40):
    """Half of the foot circle, from the ankle point round the sole (slope frame): for the
    stance foot this passes through the contact point."""
    a0 = math.atan2(math.cos(th2), math.sin(th2))  # direction centre -> ankle
    ang = np.linspace(a0, a0 + math.pi, n)
    return cx + r * np.cos(ang), cz + r * np.sin(ang)


def animate(params: Params | None = None, out: str | Path = "walk.gif", seconds: float = 4.0,
            fps: int = 25, start: float = 0.0, dpi: int = 100) -> Path:
    """Write an animation of ``seconds`` of walking from ``start`` [s] to ``out``."""
    params = Params() if params is None else params
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ParameterError(f"out: expected a .gif or .mp4 file name, received {str(out)!r}")
    if not (seconds > 0 and math.isfinite(seconds)):
        raise ParameterError(f"seconds: expected a finite number > 0, received {seconds!r}")
    if not (isinstance(fps, int) and 1 <= fps <= 120):
        raise ParameterError(f"fps: expected an integer in [1, 120], received {fps!r}")
    if not (start >= 0 and math.isfinite(start)):
        raise ParameterError(f"start: expected a time >= 0 [s], received {start!r}")
    dt = 1.0 / fps
    res = simulate(params, start + seconds + dt, dense=dt,
                   period=PeriodOptions(max_extension=0.0, confirm=False))  # gait class unused
    tr = res.trajectory
    assert tr is not None, "simulate(dense=...) always samples a trajectory"
    # one sample per frame time (after an impact keep the post-impact state)
    times = start + dt * np.arange(int(round(seconds * fps)))
    idx = np.searchsorted(tr.t, times, side="right") - 1
    idx = idx[idx >= 0]
    if idx.size == 0 or tr.t[-1] < start:
        raise ParameterError(f"start: the simulation ended at t = {res.t_final:.3g} s "
                             f"({res.status.value}), before the animation starts")

    from rimless.plotting.figures import matplotlib_module, subplots

    matplotlib = matplotlib_module()
    from matplotlib import animation

    p = params
    phi = p.slope
    fig, ax = subplots(figsize=(6.4, 4.0), dpi=dpi)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ground, = ax.plot([], [], color="saddlebrown", lw=2)
    legs = [ax.plot([], [], color="0.2", lw=1.6)[0] for _ in range(p.legs)]
    feet = [ax.plot([], [], color="tab:blue", lw=2.2)[0] for _ in range(p.legs)]
    hub, = ax.plot([], [], "o", color="0.1", ms=7)
    contact, = ax.plot([], [], "o", color="tab:red", ms=5)
    stamp = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9, va="top")
    ax.text(0.98, 0.95, f"slope {phi:g} rad, k {p.k:g} N/m, c {p.c:g} N s/m, "
            f"$r_d$ {p.rd * 1e3:g} mm", transform=ax.transAxes, fontsize=8, va="top",
            ha="right")
    half = 2.2 * p.l

    def draw(i):
        y = tr.y[idx[i]]
        x, z, th1, th2 = y[:4]
        r, _ = radius(th1 - th2 - math.pi / 2, p.r1, p.r2)  # the stance foot (Eq. 4)
        X, Y = _world(x, z, phi)
        ax.set_xlim(X - half * 1.6, X + half * 1.6)
        ax.set_ylim(Y - half, Y + half * 0.8)
        gx = np.array([x - 3 * half, x + 3 * half])
        GX, GY = _world(gx, np.zeros(2), phi)
        ground.set_data(GX, GY)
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
            feet[j].set_color("tab:red" if j == 0 else "tab:blue")
            if j == 0:
                contact.set_data(*[[v] for v in _world(cx, cz - rr, phi)])
        hub.set_data([X], [Y])
        stamp.set_text(f"t = {tr.t[idx[i]]:6.2f} s   r = {r * 1e3:5.2f} mm")
        return [ground, hub, contact, stamp, *legs, *feet]

    anim = animation.FuncAnimation(fig, draw, frames=len(idx), blit=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".gif":
        anim.save(out, writer=animation.PillowWriter(fps=fps))
    else:
        import imageio_ffmpeg

        # only for this save: the user's rcParams stay as they were
        with matplotlib.rc_context({"animation.ffmpeg_path": imageio_ffmpeg.get_ffmpeg_exe()}):
            anim.save(out, writer=animation.FFMpegWriter(fps=fps, codec="libx264",
                                                         extra_args=["-pix_fmt", "yuv420p"]))
    return out
