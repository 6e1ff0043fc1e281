"""Command line: ``python -m pam <scenario>`` runs a scenario, prints its
figures and writes its plot."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from pam import scenarios


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pam", description=__doc__)
    parser.add_argument("scenario", choices=sorted(scenarios.SCENARIOS), help="which scenario to run")
    parser.add_argument("--out", type=Path, default=None, help="PNG path (default: out/<scenario>.png)")
    parser.add_argument("--tip-mass", type=float, default=3.0, help="tip mass in kg (default 3)")
    parser.add_argument("--no-plot", action="store_true", help="skip the plot")
    args = parser.parse_args(argv)

    run_scenario = scenarios.SCENARIOS[args.scenario]
    print(f"pam: running {args.scenario} (tip mass {args.tip_mass:g} kg) ...", flush=True)
    t0 = time.perf_counter()
    run = run_scenario(tip_mass=args.tip_mass)
    wall = time.perf_counter() - t0
    simulated = float(run.time[-1] + (run.time[1] - run.time[0]))
    print(f"  simulated {simulated:.2f} s in {wall * 1e3:.1f} ms ({simulated / wall:.0f}x real time)")
    if run.fault is not None:
        print(f"  FAULT: the loop latched {run.fault}", file=sys.stderr)
        return 1
    m = run.step_metrics()
    print(f"  {m.summary()}")
    if not args.no_plot:
        out = args.out if args.out is not None else Path("out") / f"{args.scenario}.png"
        run.plot(out)
        print(f"  plot written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
