"""Matplotlib figures of a run, laid out like seed 000's Figure 8.

Every plot in pam draws on a ``matplotlib.figure.Figure`` it creates and
returns: pyplot's figure manager and the user's backend are never touched
(a Jupyter cell shows the returned figure; ``save`` writes it)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pam.run import Run


def plot_run(run: Run, path: str | Path | None = None) -> Any:
    """A rig run: angle against set-point, pressures against references,
    valve commands; writes a PNG to ``path`` when given."""
    from matplotlib.figure import Figure

    t = run.time
    fig = Figure(figsize=(8, 8.5))
    ax_angle, ax_p, ax_v = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1.3, 1]})
    ax_angle.plot(t, run.setpoint_deg, "--", color="0.35", lw=1.2, label="set-point")
    ax_angle.plot(t, run.angle_deg, color="C0", lw=1.6, label="angle")
    ax_angle.set_ylabel("angle from vertical (deg)")
    ax_angle.set_title(run.title)
    ax_angle.grid(True, alpha=0.3)
    ax_angle.legend(loc="lower right")

    ax_p.plot(t, run.pressure_up_bar, color="C1", lw=1.2, label="upper muscle")
    ax_p.plot(t, run.pressure_ref_up_bar, "--", color="C1", lw=0.9, label="upper reference")
    ax_p.plot(t, run.pressure_down_bar, color="C2", lw=1.2, label="lower muscle")
    ax_p.plot(t, run.pressure_ref_down_bar, "--", color="C2", lw=0.9, label="lower reference")
    ax_p.set_ylabel("pressure (bar, gauge)")
    ax_p.grid(True, alpha=0.3)
    ax_p.legend(loc="best", fontsize=8, ncol=2)

    ax_v.plot(t, run["valve_up"], color="C1", lw=1.0, label="upper valve")
    ax_v.plot(t, run["valve_down"], color="C2", lw=1.0, label="lower valve")
    ax_v.axhline(5.0, color="0.5", lw=0.6)
    ax_v.set_ylabel("valve command (V)")
    ax_v.set_xlabel("time (s)")
    ax_v.grid(True, alpha=0.3)
    ax_v.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return save(fig, path)


def plot_arm_run(run: Run, path: str | Path | None = None) -> Any:
    """An arm run: joint errors, muscle pressures, motor torque commands,
    one trace per joint; writes a PNG to ``path`` when given."""
    import numpy as np
    from matplotlib.figure import Figure

    t = run.time
    fig = Figure(figsize=(9, 8.5))
    ax_e, ax_p, ax_m = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1.4, 1]})
    err = run.angle_deg - run.setpoint_deg
    for j in range(err.shape[1]):
        ax_e.plot(t, err[:, j], lw=1.1, label=f"joint {j + 1}")
    ax_e.set_ylabel("angle error (deg)")
    ax_e.set_title(run.title)
    ax_e.legend(loc="upper right", ncol=4, fontsize=8)
    pu, pd = run.pressure_up_bar, run.pressure_down_bar
    for j in range(pu.shape[1]):
        if np.all(np.isnan(pu[:, j])):
            continue
        (line,) = ax_p.plot(t, pu[:, j], lw=1.0, label=f"joint {j + 1}")
        ax_p.plot(t, pd[:, j], "--", lw=0.9, color=line.get_color())
    ax_p.set_ylabel("muscle pressure (bar, gauge)\nsolid: up, dashed: down")
    ax_p.legend(loc="upper right", ncol=4, fontsize=8)
    torque = run["motor_torque_command"]
    for j in range(torque.shape[1]):
        if np.any(torque[:, j] != 0.0):
            ax_m.plot(t, torque[:, j], lw=1.0, label=f"joint {j + 1}")
    ax_m.set_ylabel("motor torque command (N m)")
    ax_m.set_xlabel("time (s)")
    if ax_m.lines:
        ax_m.legend(loc="upper right", fontsize=8)
    for ax in (ax_e, ax_p, ax_m):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return save(fig, path)


def save(fig: Any, path: str | Path | None) -> Any:
    """Writes ``fig`` to ``path`` (PNG, parents created) when given.
    Returns the figure."""
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
    return fig
