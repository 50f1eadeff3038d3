"""Walking presets (paper Tables 2 and 5): values, packing, validation, shipping of the TOML."""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from hexocp.exceptions import InvalidInputError, OptionalDependencyError, TimeDomainError
from hexocp.model.layout import N_RULES_END, N_WALKING, PARAMETERS, RULE_FIELDS, WALKING_FIELDS
from hexocp.presets import (
    VARIANTS,
    WalkingParameters,
    description_dir,
    load_preset,
    load_variant,
    parameter_vector,
    preset_names,
    presets_path,
    variant_names,
    variant_of,
)

#: The paper's tables (mm and degrees converted to SI) plus hexocp's H, tau_dir, T_r (Section 4), dt.
PAPER = {
    "table2": {"S_x": 0.550, "S_y": 0.0, "S_theta": 0.0, "T": 10.0, "lam": 0.5, "h": 0.200},
    "table5": {"S_x": 0.350, "S_y": 0.0, "S_theta": 0.0, "T": 10.0, "lam": 0.5, "h": 0.150},
}
CHOSEN = {"H": 1.3, "tau_dir": (0.0, 0.0, 0.0), "T_r": 1.1, "dt": 0.001}


@pytest.mark.parametrize("name", ["table2", "table5"])
def test_presets_hold_the_paper_tables(name):
    p = load_preset(name)
    for key, value in {**PAPER[name], **CHOSEN}.items():
        assert getattr(p, key) == pytest.approx(value, abs=1e-15), key
    assert p.name == name
    assert p.support_time == 5.0 and p.swing_time == 5.0
    assert p.T_r <= p.support_time  # Eq. (19)
    np.testing.assert_allclose(p.twist, [PAPER[name]["S_x"] / 5.0, 0.0, 0.0], atol=1e-15)


def test_vector_packs_into_the_parameters_layout():
    p = load_preset("table2")
    v = p.vector()
    assert v.shape == (PARAMETERS.size,)
    for f in WALKING_FIELDS:
        np.testing.assert_array_equal(v[PARAMETERS.slice(f.name)], np.atleast_1d(getattr(p, f.name)))
    for f in RULE_FIELDS:  # the default variant, hexocp: the layout's defaults
        assert v[PARAMETERS.slice(f.name)][0] == f.default, f.name
    assert WalkingParameters.from_vector(v, name="table2") == p
    assert WalkingParameters.from_vector(v[:N_WALKING], name="table2") == p


def test_walking_fields_keep_their_offsets():
    """The rule fields come after the 12 walking values of hexocp 0.2, whose offsets stay."""
    names = [f.name for f in PARAMETERS.fields]
    assert names[: len(WALKING_FIELDS)] == ["S_x", "S_y", "S_theta", "T", "lam", "h", "H", "tau_dir", "T_r", "dt"]
    assert PARAMETERS.slice("dt") == slice(11, 12) and N_WALKING == 12
    assert PARAMETERS.slice(RULE_FIELDS[0].name).start == 12
    for f in RULE_FIELDS:
        assert f.unit and f.doc and f.default is not None and f.bounds is not None, f.name
        lo, hi = f.bounds
        assert lo <= f.default <= hi, f.name


def test_variants_paper_and_hexocp():
    """Both variants set every rule; hexocp is the layout's defaults; paper switches each rule off
    at its documented off value (0), never inf, except the two that the published rules need to
    start and to run (the half-speed start and the attitude filter, docs/beyond-the-paper.md)."""
    assert variant_names() == ["hexocp", "paper"] and set(VARIANTS) == {"hexocp", "paper"}
    hexocp, paper = load_variant("hexocp"), load_variant("paper")
    assert hexocp == {f.name: f.default for f in RULE_FIELDS}
    off = {
        "touchdown_force": 0.0,
        "release_force": 0.0,
        "search_depth": 0.0,
        "replan_residual": 0.0,
        "rate_filter_time": 0.0,
        "contact_force": 0.0,
        "wft_internal_only": 0.0,
        "wft_fold": 0.0,
    }
    for name, value in off.items():
        assert paper[name] == value, name
        assert hexocp[name] != value, name
    assert all(np.isfinite(v) for v in paper.values())
    for name in ("startup_speed", "attitude_filter_time"):
        assert paper[name] == hexocp[name], name
    with pytest.raises(InvalidInputError, match=r"unknown variant 'published'"):
        load_variant("published")


def test_parameter_vector_and_variant_of():
    p = load_preset("table2")
    v_paper, v_hexocp = parameter_vector(p, "paper"), parameter_vector(p)
    assert variant_of(v_paper) == "paper" and variant_of(v_hexocp) == "hexocp"
    np.testing.assert_array_equal(v_paper[:N_WALKING], v_hexocp[:N_WALKING])
    # a walking-only vector gets the default variant; a whole one keeps its rules unless one is named
    np.testing.assert_array_equal(parameter_vector(v_hexocp[:N_WALKING]), v_hexocp)
    np.testing.assert_array_equal(parameter_vector(v_paper), v_paper)
    np.testing.assert_array_equal(parameter_vector(v_paper, "hexocp"), v_hexocp)
    mixed = v_paper.copy()
    mixed[PARAMETERS.slice("search_depth")] = 0.06
    assert variant_of(mixed) is None
    with pytest.raises(InvalidInputError, match="is not one of"):
        parameter_vector(p, "nope")
    # a vector of the walking parameters and the rules keeps them and gets the default gains
    np.testing.assert_array_equal(parameter_vector(v_paper[:N_RULES_END]), v_paper)
    with pytest.raises(InvalidInputError, match="54 values"):
        parameter_vector(np.zeros(5))


def test_bad_variant_file(tmp_path):
    bad = tmp_path / "variants.toml"
    rules = load_variant("paper")
    text = "\n".join(f"{k} = {v!r}" for k, v in {**rules, "search_depth": 5.0}.items())
    bad.write_text("[paper]\n" + text + "\n")
    with pytest.raises(InvalidInputError, match=r"search_depth = 5.0 \[m\] is outside"):
        load_variant("paper", bad)
    bad.write_text("[paper]\nsearch_depth = 0.0\n")
    with pytest.raises(InvalidInputError, match="missing keys"):
        load_variant("paper", bad)


def test_preset_names_and_unknown_preset():
    assert preset_names() == ["table2", "table5"]
    with pytest.raises(InvalidInputError, match=r"unknown preset 'table3'; available: \['table2', 'table5'\]"):
        load_preset("table3")


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"T_r": 6.0}, TimeDomainError, r"T_r = 6\.0 s exceeds the support time .* = 5\.0 s"),
        ({"T_r": 0.0005}, TimeDomainError, r"T_r = 0\.0005 s is below the sample time dt = 0\.001 s"),
        ({"lam": 1.0}, InvalidInputError, r"lam = 1\.0 must lie in \(0, 1\)"),
        ({"lam": 0.0}, InvalidInputError, r"lam = 0\.0 must lie in \(0, 1\)"),
        ({"T": -10.0}, InvalidInputError, r"T = -10\.0 s must be > 0"),
        ({"H": 0.0}, InvalidInputError, r"H = 0\.0 m must be > 0"),
        ({"h": -0.1}, InvalidInputError, r"h = -0\.1 m must be >= 0"),
        ({"S_x": float("nan")}, InvalidInputError, r"S_x = nan is not finite"),
        ({"S_theta": 4.0}, InvalidInputError, r"S_theta = 4\.0 rad must satisfy \|S_theta\| < pi"),
        ({"tau_dir": (0.0, 2.0, 0.0)}, InvalidInputError, r"pitch = 2\.0 rad"),
        ({"tau_dir": (0.0, 0.0)}, InvalidInputError, r"tau_dir .* must be 3 finite angles"),
        ({"dt": 6.0, "T_r": 6.0}, InvalidInputError, r"dt = 6\.0 s must be below the swing time"),
    ],
)
def test_validation_names_value_and_limit(change, error, message):
    with pytest.raises(error, match=message):
        dataclasses.replace(load_preset("table2"), **change)


def test_custom_file_missing_and_unknown_keys(tmp_path):
    good = presets_path().read_text()
    path = tmp_path / "p.toml"
    path.write_text(
        good + "\n[mine]\nS_x = 0.4\nS_y = 0.0\nS_theta = 0.1\nT = 8.0\nlam = 0.75\nh = 0.1\nH = 1.2\n"
        "tau_dir = [0.0, 0.0, 0.0]\nT_r = 0.5\ndt = 0.002\n"
    )
    mine = load_preset("mine", path)
    assert (mine.S_theta, mine.lam, mine.dt) == (0.1, 0.75, 0.002)
    path.write_text("[bad]\nS_x = 0.4\nspeed = 3\n")
    with pytest.raises(InvalidInputError, match=r"preset 'bad': missing keys \['S_y'.*unknown keys \['speed'\]"):
        load_preset("bad", path)
    path.write_text("[bad\n")
    with pytest.raises(InvalidInputError, match=r"is not valid TOML"):
        load_preset("bad", path)
    with pytest.raises(InvalidInputError, match=r"presets file not found"):
        load_preset("table2", tmp_path / "missing.toml")


def test_toml_is_shipped_as_package_data():
    """presets.toml sits beside the URDF in robot_description/, which the wheel ships as
    hexocp.robot_description with '*.toml' in its package data."""
    assert presets_path().is_file()
    assert presets_path().parent == description_dir()
    assert (description_dir() / "hexapod.urdf").is_file()
    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
    if sys.version_info >= (3, 11):
        import tomllib

        config = tomllib.loads(pyproject.read_text())
        assert "*.toml" in config["tool"]["setuptools"]["package-data"]["hexocp.robot_description"]
        assert config["tool"]["setuptools"]["package-dir"]["hexocp.robot_description"] == "robot_description"


def test_python310_without_tomli_names_the_fix(monkeypatch):
    monkeypatch.setitem(sys.modules, "tomllib", None)
    monkeypatch.setitem(sys.modules, "tomli", None)
    with pytest.raises(OptionalDependencyError, match=r"pip install tomli"):
        load_preset("table2")
