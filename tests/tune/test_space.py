"""Search spaces: every default inside its box, and points turned into gains."""

import numpy as np
import pytest

from hexocp.control.gains import check_name
from hexocp.exceptions import InvalidInputError
from hexocp.model.layout import RULE_FIELDS
from hexocp.presets import load_preset, load_variant
from hexocp.tune.space import PAPER_SPACES, SPACES, Dimension, defaults, gains, space


def test_every_scheme_has_a_space_and_wo_has_nothing():
    assert set(SPACES) == {"WO", "WF", "WV", "WT", "WFV", "WFT"}
    assert space("WO") == ()
    for dims in SPACES.values():
        for d in dims:
            check_name(d.name)


def test_the_defaults_are_todays_values(robot):
    """Checked against the layout's own defaults of the gain fields, not against the space's numbers."""
    from hexocp.control.gains import FIELD_OF
    from hexocp.model.layout import PARAMETERS

    layout = PARAMETERS.defaults()
    for scheme in ("WF", "WV"):
        for name, value in defaults(scheme).items():
            assert np.all(layout[FIELD_OF[name]] == value), (scheme, name)
    hexocp = load_variant("hexocp")
    for scheme in ("WT", "WFT"):  # the rule parameters: the hexocp variant's values
        rules = [d.name for d in space(scheme) if d.name in {f.name for f in RULE_FIELDS}]
        assert rules, scheme
        for name in rules:
            assert defaults(scheme)[name] == pytest.approx(hexocp[name], rel=1e-15), name
    assert defaults("WT")["T_r"] == load_preset("table2").T_r


def test_the_paper_variant_frees_no_rule_parameter():
    """Tuning a rule parameter in the paper variant would switch on a rule the paper does not have."""
    rules = {f.name for f in RULE_FIELDS}
    for scheme, dims in PAPER_SPACES.items():
        assert not rules & {d.name for d in dims}, scheme
    assert [d.name for d in space("WT", "paper")] == ["T_r"]
    assert gains("WT", {"T_r": 1.0}, "paper").variant == "paper"
    with pytest.raises(InvalidInputError, match="not free parameters of WT"):
        gains("WT", {"search_depth": 0.05}, "paper")


def test_points_are_clipped_into_the_box_and_names_checked():
    g = gains("WT", {"T_r": 99.0})
    assert g.as_dict() == {"T_r": 2.5}
    with pytest.raises(InvalidInputError, match="not free parameters of WT"):
        gains("WT", {"impedance.mass": 1.0})


def test_dimensions_are_validated():
    with pytest.raises(InvalidInputError, match="log range"):
        Dimension("T_r", 0.0, 1.0, True, 0.5, "s")
    with pytest.raises(InvalidInputError, match="outside"):
        Dimension("T_r", 0.5, 1.0, False, 2.0, "s")
