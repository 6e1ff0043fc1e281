"""Command line: ``python -m pam <scenario>`` runs a scenario, prints its
figures and writes its plot; ``python -m pam list`` names them all."""

from __future__ import annotations

import argparse
import inspect
from collections.abc import Callable
from typing import Any
import math
import sys
import time
from pathlib import Path

from pam import _pam, scenarios
from pam.run import Run


def takes_tip_mass(run_scenario: Callable[..., Any]) -> bool:
    """Whether a scenario function has its own ``tip_mass`` parameter
    (one that swallows ``**_`` ignores it)."""
    return "tip_mass" in inspect.signature(run_scenario).parameters


def main(argv: list[str] | None = None) -> int:
    names = sorted(scenarios.SCENARIOS)
    parser = argparse.ArgumentParser(prog="python -m pam", description=__doc__)
    parser.add_argument("scenario", choices=["list", *names], help="which scenario to run ('list' to see them)")
    parser.add_argument("--out", type=Path, default=None, help="PNG path (default: out/<scenario>.png)")
    parser.add_argument(
        "--tip-mass", type=float, default=None, help="tip mass in kg, for the scenarios that take one (default 3)"
    )
    parser.add_argument("--no-plot", action="store_true", help="skip the plot")
    args = parser.parse_args(argv)

    if args.scenario == "list":
        for name in names:
            doc = (scenarios.SCENARIOS[name].__doc__ or "").strip().splitlines()[0]
            print(f"{name:20s} {doc}")
        return 0

    run_scenario = scenarios.SCENARIOS[args.scenario]
    options: dict[str, float] = {}
    if args.tip_mass is not None:
        if not takes_tip_mass(run_scenario):
            parser.error(f"--tip-mass: {args.scenario} does not take a tip mass (it sets its own loads)")
        if not (math.isfinite(args.tip_mass) and args.tip_mass >= 0.0):
            parser.error(f"--tip-mass: must be a finite mass of 0 kg or more (got {args.tip_mass})")
        options["tip_mass"] = args.tip_mass
    print(f"pam: running {args.scenario} ...", flush=True)
    t0 = time.perf_counter()
    try:
        result = run_scenario(**options)
    except _pam.PamError as err:
        print(f"python -m pam: error: {err}", file=sys.stderr)
        return 2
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
