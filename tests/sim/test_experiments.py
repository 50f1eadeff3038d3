"""The experiment grids (hexocp.sim.experiments): rows per variant, the ablation's rows, and its table
from synthetic results (no simulation)."""

import numpy as np
import pytest

from hexocp.exceptions import InvalidInputError
from hexocp.presets import load_variant
from hexocp.sim.closed_loop import RunResult
from hexocp.sim.experiments import ADDITIONS, REMOVALS, ExperimentResult, grid


def test_tables_have_rows_per_variant():
    rows = grid("table4")
    labels = [r.label for r in rows]
    for scheme in ("WO", "WF", "WV", "WT", "WFV", "WFT"):
        for variant in ("paper", "hexocp"):
            row = rows[labels.index(f"{scheme} ({variant})")]
            assert row.spec.variant == variant and row.spec.scheme == scheme and row.paper_key == scheme
    assert [r.label for r in grid("table3", variant="paper")] == [
        "WO (paper)",
        "WT (paper) T_r=2.5s",
        "WT (paper) T_r=1.1s",
        "WT (paper) T_r=0.8s",
    ]
    assert all(r.spec.variant == "hexocp" for r in grid("table6", variant="hexocp"))
    with pytest.raises(InvalidInputError, match="variant"):
        grid("table4", variant="published")


def test_ablation_rows_switch_one_rule_each():
    rows = {r.label: r for r in grid("ablation")}
    hexocp = load_variant("hexocp")
    for terrain in ("soft", "slope"):
        assert rows[f"{terrain}: WT (paper)"].spec.rules is None
        assert rows[f"{terrain}: WT (hexocp)"].spec.variant == "hexocp"
        for name, params in ADDITIONS.items():
            spec = rows[f"{terrain}: WT (paper + {name})"].spec
            assert spec.variant == "paper" and dict(spec.rules) == {p: hexocp[p] for p in params}
        for name, (param, off) in REMOVALS.items():
            assert dict(rows[f"{terrain}: WT (paper - {name})"].spec.rules) == {param: off}
        assert rows[f"{terrain}: WT (paper + hold)"].baseline == f"{terrain}: WO (paper + hold)"
        assert rows[f"{terrain}: WT (paper + search)"].baseline == f"{terrain}: WO (paper)"


def _fake(spec, figures):
    keys = ("pitch.max_abs_te_deg", "pitch.std_deg", "roll.max_abs_te_deg", "roll.std_deg")
    metrics = dict(zip(keys, figures, strict=True))
    metrics.update(
        fell=False,
        joint_limit_violations=0,
        min_joint_margin=0.1,
        controller_error_ticks=0,
        real_time_factor=4.0,
        controller_status_counts={},
        cycle_starts=60,
    )
    return RunResult(spec, metrics, "c", {"pitch": np.zeros(10)})


def test_ablation_table_prints_reductions_against_wo():
    rows = grid("ablation", duration=10.0)
    results = {}
    for r in rows:
        figures = (1.0, 0.5, 2.0, 1.0) if "WO" in r.label else (0.5, 0.25, 0.5, 0.1)
        results[r.label] = [_fake(r.spec, figures)]
    res = ExperimentResult("ablation", rows, [0], results)
    red = res.reduction("soft: WT (paper)")
    assert red == pytest.approx(
        {"pitch.max_abs_te_deg": 50.0, "pitch.std_deg": 50.0, "roll.max_abs_te_deg": 75.0, "roll.std_deg": 90.0}
    )
    text = res.table()
    assert "soft: WT (paper + restarts)" in text and "slope: WT (hexocp)" in text
    line = next(x for x in text.splitlines() if x.startswith("soft: WT (paper) "))
    assert "    50     50     75     90" in line
    assert "reductions" in res.as_dict()
