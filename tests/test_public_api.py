"""The public API of ``hexocp/__init__.py``: every name resolves, and the 0.1 module names still work."""

import importlib
import warnings

import pytest

import hexocp


def test_every_public_name_resolves():
    missing = [name for name in hexocp.__all__ if not hasattr(hexocp, name)]
    assert missing == []
    assert len(set(hexocp.__all__)) == len(hexocp.__all__)


@pytest.mark.parametrize("old, new", sorted(hexocp._MOVED_MODULES.items()))
def test_moved_modules_are_deprecated_aliases(old, new):
    with pytest.warns(DeprecationWarning, match=f"hexocp.{old} moved to {new}"):
        module = getattr(hexocp, old)
    assert module is importlib.import_module(new)


def test_the_readme_import_of_the_generated_library_still_works():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from hexocp import codegen
    from hexocp import embedded

    assert codegen.load is embedded.load


def test_an_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="'no_such_module'"):
        hexocp.no_such_module  # noqa: B018


def test_the_version_is_the_one_of_pyproject():
    import re
    from pathlib import Path

    text = (Path(hexocp.__file__).parents[1] / "pyproject.toml").read_text()
    assert re.search(r'^version = "([^"]+)"', text, re.M).group(1) == hexocp.__version__
