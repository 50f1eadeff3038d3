"""The version of hexocp (also in pyproject.toml; tests/test_public_api.py checks that they agree)."""

__version__ = "0.2.0"
