"""Which hexocp rule makes WF worse on the slope: WF in the ``paper`` variant with each hexocp
addition alone, beside both variants (docs/results.md, "WF on slope: the regression traced to the
hold").

    .venv/bin/python scripts/wf_slope_rules.py [--seeds eval:20] [--processes 2] [--results out/wf-rules]

Each case runs WF on ``slope`` (Table 5 preset, 60 s, noise on, the C tick) on the seeds, keeps
its runs in the results store (a second call runs nothing again), and prints the medians and the
worst seed of the four figures (pitch and roll max |TE|, pitch and roll std) [deg].
"""

from __future__ import annotations

import argparse

import numpy as np

from hexocp.presets import load_variant
from hexocp.sim.closed_loop import RunSpec, run_many
from hexocp.sim.experiments import ADDITIONS
from hexocp.sim.seeds import parse_seeds
from hexocp.sim.store import ResultStore

FIGURES = ("pitch.max_abs_te_deg", "roll.max_abs_te_deg", "pitch.std_deg", "roll.std_deg")


def cases() -> dict[str, tuple[str, tuple[tuple[str, float], ...] | None]]:
    """``name -> (variant, rules)``: the paper variant, with each hexocp addition that reaches WF
    alone (the ablation's hold and rate filter, :data:`hexocp.sim.experiments.ADDITIONS`, and the
    hold's touchdown force alone), the hexocp variant, and the hexocp variant without the hold."""
    hexocp, paper = load_variant("hexocp"), load_variant("paper")
    hold = ADDITIONS["hold"]

    def on(names):
        return tuple((n, hexocp[n]) for n in names)

    return {
        "paper": ("paper", None),
        "paper + rate filter": ("paper", on(ADDITIONS["rate filter"])),
        "paper + hold": ("paper", on(hold)),
        "paper + touchdown force": ("paper", on(("touchdown_force",))),
        "hexocp": ("hexocp", None),
        "hexocp - hold": ("hexocp", tuple((n, paper[n]) for n in hold)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="eval:20", help="a seed set, as `hexocp compare --seeds` (default eval:20)")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--results", default="out/wf-rules", help="results store folder")
    args = ap.parse_args()
    selection = parse_seeds(args.seeds)
    seeds, table = selection.seeds, cases()
    specs = [
        RunSpec("WF", "slope", "table5", 60.0, seed=seed, variant=variant, rules=rules)
        for variant, rules in table.values()
        for seed in seeds
    ]
    labels = [f"WF ({name})" for name in table for _ in seeds]
    results = run_many(specs, processes=args.processes, store=ResultStore(args.results), labels=labels)
    print(f"WF on slope, {selection.describe()}: median / worst of " + ", ".join(FIGURES))
    for i, name in enumerate(table):
        rows = np.array([[r.metrics[k] for k in FIGURES] for r in results[i * len(seeds) : (i + 1) * len(seeds)]])
        median, worst = np.median(rows, axis=0), rows.max(axis=0)
        medians, worsts = " / ".join(f"{m:.3f}" for m in median), " / ".join(f"{w:.2f}" for w in worst)
        print(f"  {name:24s} {medians}   worst {worsts}")


if __name__ == "__main__":
    main()
