"""Command line: ``python -m pam <scenario>`` runs a scenario, prints its
figures and writes its plot; ``python -m pam list`` names them all."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from pam import scenarios
from pam.run import Run


def main(argv: list[str] | None = None) -> int:
    names = sorted(scenarios.SCENARIOS)
    parser = argparse.ArgumentParser(prog="python -m pam", description=__doc__)
    parser.add_argument("scenario", choices=["list", *names], help="which scenario to run ('list' to see them)")
    parser.add_argument("--out", type=Path, default=None, help="PNG path (default: out/<scenario>.png)")
    parser.add_argument("--tip-mass", type=float, default=3.0, help="tip mass in kg for rig scenarios (default 3)")
    parser.add_argument("--no-plot", action="store_true", help="skip the plot")
    args = parser.parse_args(argv)

    if args.scenario == "list":
        for name in names:
            doc = (scenarios.SCENARIOS[name].__doc__ or "").strip().splitlines()[0]
            print(f"{name:20s} {doc}")
        return 0

    run_scenario = scenarios.SCENARIOS[args.scenario]
    print(f"pam: running {args.scenario} ...", flush=True)
    t0 = time.perf_counter()
    result = run_scenario(tip_mass=args.tip_mass)
    wall = time.perf_counter() - t0
    if isinstance(result, Run):
        simulated = float(result.time[-1] + (result.time[1] - result.time[0]))
        print(f"  simulated {simulated:.2f} s in {wall * 1e3:.1f} ms ({simulated / wall:.0f}x real time)")
    else:
        print(f"  computed in {wall * 1e3:.1f} ms")
    print(f"  {result.summary()}")
    if isinstance(result, Run) and result.fault is not None:
        return 1
    if not args.no_plot:
        out = args.out if args.out is not None else Path("out") / f"{args.scenario}.png"
        result.plot(out)
        print(f"  plot written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
