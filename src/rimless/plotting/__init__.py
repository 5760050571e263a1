"""Figures (the only place matplotlib is imported) and animations.

``plot_trajectory(simulate(params, t_end, dense=dt).trajectory, "traj.png")`` draws a
sampled trajectory, one panel per state with its unit; the other figures of
``rimless.plotting.figures`` draw branches, diagrams, sweeps and planes. matplotlib is
imported on first use, not by ``import rimless.plotting``.
"""

from rimless.plotting.figures import plot_trajectory

__all__ = ["plot_trajectory"]
