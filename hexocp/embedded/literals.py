"""C literals of the generated files (a leaf module of :mod:`hexocp.embedded`)."""

from __future__ import annotations

import numpy as np

#: Significant digits of the literals in committed C files: a last-ulp difference of a math library
#: between machines must not make ``hexocp codegen --check`` flap.
COMMITTED_DIGITS = 12


def c_number(x: float, digits: int = COMMITTED_DIGITS) -> str:
    """A C double literal of ``x`` (finite) with ``digits`` significant digits."""
    x = float(x)
    if not np.isfinite(x):
        raise ValueError(f"{x=} is not finite")
    text = f"{x:.{digits}g}"
    if "e" not in text and "." not in text and "inf" not in text:
        text += "."
    return text


__all__ = ["COMMITTED_DIGITS", "c_number"]
