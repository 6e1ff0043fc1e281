"""Scheduled faults on the seed 000 rig: one run per fault kind, what the
loop's safety gate saw, how fast, and whether a reset recovers
(docs/safety.md, "Fault injection")."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pam import _pam
from pam.plot import save
from pam.run import Run, simulate

#: The study's timeline (s): a hold at 40 deg, a move to 45 deg at 20
#: deg/s from MOVE_AT, the fault from AT to UNTIL, the loop reset at RESET.
START_DEG, TARGET_DEG, MOVE_AT = 40.0, 45.0, 0.35
AT, UNTIL, RESET, DURATION = 0.3, 0.6, 0.7, 2.4
#: A plant step 5x the default's: the gate and the loop run at their own
#: 2 ms, and RK4 at 0.5 ms resolves the 2.5 ms valve spool.
PLANT_DT = 5e-4


def fault_kinds(at: float = AT, until: float | None = UNTIL) -> dict[str, _pam.Fault]:
    """One fault of each kind, by label."""
    def F(target: str, kind: str, value: float | None = None) -> _pam.Fault:  # noqa: N802
        return _pam.Fault(target, kind, at=at, until=until, value=value)

    return {
        "angle nan": F("angle", "nan"),
        "angle dropout": F("angle", "dropout"),
        "angle stuck 41 deg": F("angle", "stuck", value=41.0),
        "angle bias 0.5 deg": F("angle", "bias", value=0.5),
        "angle jump 5 deg": F("angle", "jump", value=5.0),
        "p_up nan": F("pressure_up", "nan"),
        "p_up dropout": F("pressure_up", "dropout"),
        "p_up stuck 2 bar": F("pressure_up", "stuck", value=2.0),
        "p_up bias 0.3 bar": F("pressure_up", "bias", value=0.3),
        "p_up jump -5 bar": F("pressure_up", "jump", value=-5.0),
        "load cell nan": F("load_cell", "nan"),
        "valve_up stuck 8 V": F("valve_up", "stuck", value=8.0),
        "supply drop 3 bar": F("supply", "drop", value=3.0),
    }


def run_fault(
    fault: _pam.Fault,
    loop: Any = None,
    *,
    reset: bool = True,
    duration: float = DURATION,
) -> Run:
    """The study's run of ``fault`` under ``loop`` (default: the cascade),
    3 kg tip, reset at ``RESET`` unless ``reset`` is False."""
    loop = loop if loop is not None else _pam.CascadeLoop()
    setpoint = _pam.Setpoint(START_DEG, ts=loop.ts, slope_deg_s=20.0, steps=[(MOVE_AT, TARGET_DEG)])
    return simulate(
        _pam.Rig(tip_mass=3.0),
        loop,
        setpoint,
        duration=duration,
        plant_dt=PLANT_DT,
        faults=[fault],
        reset_at=[RESET] if reset else [],
        title=repr(fault),
    )


@dataclass(frozen=True)
class Outcome:
    """One row of the study's table."""

    label: str
    detected: bool
    latency_ms: float | None
    safe_state: bool
    """After detection, until the reset, the commands were the safe state's."""
    recovered: bool
    """After the reset: no fault latched, and within RECOVERED_DEG of the set-point over the last 0.2 s."""
    departure_deg: float
    """Largest |angle - set-point| from the fault to the reset (deg)."""


#: Tracking again: the largest |error| over the run's last 0.2 s (deg).
RECOVERED_DEG = 1.0


def safe_state_held(run: Run, first: int, last: int, safe_state: str) -> bool:
    """Whether ticks ``first..last`` held ``safe_state``: both valves at
    the null (5 V) closed, at 0 V vented; holding pressure, the pressure
    references frozen at their last good values, or closed once it fell
    back (a pressure reading bad, or a frozen encoder)."""
    up, down = run["valve_up"][first:last], run["valve_down"][first:last]
    closed = bool(np.all(up == 5.0) and np.all(down == 5.0))
    if safe_state == "hold_closed":
        return closed
    if safe_state == "vent":
        return bool(np.all(up == 0.0) and np.all(down == 0.0))
    refs = [run[name][first:last] for name in ("pressure_ref_up", "pressure_ref_down")]
    frozen = all(bool(np.all(r == run[name][first - 1])) for r, name in zip(refs, ("pressure_ref_up", "pressure_ref_down")))
    fell_back = np.flatnonzero((up == 5.0) & (down == 5.0))
    if fell_back.size:
        # from the fallback on closed for good
        return frozen or bool(np.all(up[fell_back[0]:] == 5.0) and np.all(down[fell_back[0]:] == 5.0))
    return frozen


def outcome(label: str, run: Run, safe_state: str = "hold_pressure") -> Outcome:
    """The table row of ``run`` (one injected fault, one reset)."""
    (event,) = run.fault_events()
    t = run.time
    ts = float(t[1] - t[0])
    first = int(np.searchsorted(t, event.injection.start - 1e-9))
    reset = int(np.searchsorted(t, run.resets[0] - 1e-9)) if run.resets else len(t)
    err = np.abs(run.angle_deg - run.setpoint_deg)
    detected = event.detected is not None
    held = detected and safe_state_held(run, first + int(event.latency_ticks or 0), reset, safe_state)
    tail = t >= t[-1] - 0.2
    recovered = bool(np.all(run["fault_code"][reset:] == 0) and err[tail].max() < RECOVERED_DEG)
    return Outcome(
        label,
        detected,
        None if event.latency_ticks is None else event.latency_ticks * ts * 1e3,
        held,
        recovered,
        float(err[first:reset].max()),
    )


@dataclass(frozen=True)
class FaultStudy:
    """One run per fault kind under the cascade (default safe state: hold pressure)."""

    runs: dict[str, Run]
    outcomes: list[Outcome]

    def summary(self) -> str:
        yes = {True: "yes", False: "no"}
        lines = [f"{'fault':22s} {'detected':>8s} {'latency ms':>10s} {'safe state':>10s} {'recovered':>9s} {'departs deg':>11s}"]
        for o in self.outcomes:
            latency = "-" if o.latency_ms is None else f"{o.latency_ms:.0f}"
            lines.append(
                f"{o.label:22s} {yes[o.detected]:>8s} {latency:>10s} {yes[o.safe_state] if o.detected else '-':>10s} "
                f"{yes[o.recovered]:>9s} {o.departure_deg:11.2f}"
            )
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """One panel per fault: the true angle and the set-point (deg,
        left) and both valve commands (V, right) around the fault; the
        injection, the detection and the reset marked."""
        from matplotlib.figure import Figure

        n = len(self.runs)
        cols = 3
        rows = -(-n // cols)
        fig = Figure(figsize=(5.2 * cols, 3.0 * rows), layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False)
        for ax in axes.flat[n:]:
            ax.set_axis_off()
        for ax, (label, run), o in zip(axes.flat, self.runs.items(), self.outcomes):
            t = run.time
            window = (t >= AT - 0.15) & (t <= RESET + 0.4)
            ax.plot(t[window], run.setpoint_deg[window], "k--", lw=1, label="set-point")
            ax.plot(t[window], run.angle_deg[window], "C0", lw=1.5, label="angle")
            ax.set_ylabel("angle [deg]")
            ax.set_xlabel("time [s]")
            valves = ax.twinx()
            valves.plot(t[window], run["valve_up"][window], "C1", lw=1, label="valve up command")
            valves.plot(t[window], run["valve_down"][window], "C2", lw=1, label="valve down command")
            for injection in run.injected:
                f = injection.fault
                if f.target.startswith("valve") and f.value is not None:
                    end = injection.end if injection.end is not None else t[-1]
                    color = "C1" if f.target == "valve_up" else "C2"
                    valves.hlines(f.value, injection.start, end, colors=color, linestyles="--", lw=1.5,
                                  label="stuck valve's voltage")
            valves.set_ylim(-0.5, 14.0)
            valves.set_ylabel("valve [V]")
            ax.axvspan(AT, UNTIL, color="C3", alpha=0.10, label="fault")
            if o.detected and o.latency_ms is not None:
                ax.axvline(AT + o.latency_ms / 1e3, color="C3", lw=1.2, label="detected")
            ax.axvline(RESET, color="C4", lw=1.2, ls=":", label="reset")
            lo, hi = ax.get_ylim()
            ax.set_ylim(lo, hi + 0.6 * (hi - lo))
            status = f"detected in {o.latency_ms:.0f} ms" if o.latency_ms is not None else "not detected"
            ax.set_title(f"{label}: {status}", fontsize=9)
            if ax is axes.flat[0]:
                handles = ax.get_legend_handles_labels()
                more = valves.get_legend_handles_labels()
                ax.legend(handles[0] + more[0], handles[1] + more[1], loc="upper left", fontsize=7, ncol=4)
        fig.suptitle("Scheduled faults on the seed 000 rig, cascade loop (hold pressure), 3 kg tip")
        return save(fig, path)


def study(**_: object) -> FaultStudy:
    """Scheduled faults: one of each kind on the rig, detection, safe state, reset.

    Under the cascade loop holding 40 deg then moving to 45 deg, each
    fault from 0.3 s to 0.6 s, the loop reset at 0.7 s."""
    runs = {label: run_fault(f) for label, f in fault_kinds().items()}
    return FaultStudy(runs, [outcome(label, run) for label, run in runs.items()])


STUDIES = {"faults": study}
