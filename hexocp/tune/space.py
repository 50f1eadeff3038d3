"""The search space of each scheme: its free parameters (:mod:`hexocp.control.gains` names) and ranges.

Every scheme gets the same kind of box: each gain spans about one to two decades around its
default (log-uniform for stiffnesses, dampings and frequencies, uniform otherwise), wide enough to
contain gains that saturate the drives and gains that do nothing. The defaults of
:mod:`hexocp.control.schemes` lie inside every box, and the study evaluates them first, so a tuned
scheme is never worse on the training seeds than its defaults.

=======  ==========================================================================================
scheme   free parameters
=======  ==========================================================================================
WO       none (the paper's baseline without attitude regulation)
WF       impedance M [kg], D [N s/m], K [N/m]
WV       virtual model f_n [Hz], zeta [-], k_leg [N/m], correction limit [m]
WFV      the WF and the WV parameters
WT       T_r [s]; in the hexocp variant also the early-touchdown force [N], the search depth
         below the planned touchdown [m] and the drift-restart threshold [rad]
WFT      impedance M, D, K; in the hexocp variant also the contact search's force [N] and speed
         [m/s]
=======  ==========================================================================================

In the ``paper`` variant (the method as published) the rule parameters are not free: tuning them
would switch on rules that the paper does not have. WT is tuned in T_r only, WFT in its impedance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..control.gains import Gains, check_name
from ..exceptions import InvalidInputError


@dataclass(frozen=True)
class Dimension:
    """One free parameter: its gain name, range and scale, and its default.

    Attributes:
        name: the :mod:`hexocp.control.gains` name.
        low: lower bound (> 0 when ``log``).
        high: upper bound.
        log: sample log-uniformly.
        default: today's value (inside ``[low, high]``).
        unit: for reports.
    """

    name: str
    low: float
    high: float
    log: bool
    default: float
    unit: str

    def __post_init__(self):
        check_name(self.name)
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise InvalidInputError(f"{self.name}: range [{self.low}, {self.high}] is not a finite interval")
        if self.log and self.low <= 0:
            raise InvalidInputError(f"{self.name}: a log range needs low > 0, got {self.low}")
        if not self.low <= self.default <= self.high:
            raise InvalidInputError(f"{self.name}: default {self.default} is outside [{self.low}, {self.high}]")


_IMPEDANCE = (
    Dimension("impedance.mass", 0.0, 2000.0, False, 0.0, "kg"),
    Dimension("impedance.damping", 2e3, 2e5, True, 2e4, "N s/m"),
    Dimension("impedance.stiffness", 1e4, 1e6, True, 1e5, "N/m"),
)
_VIRTUAL_MODEL = (
    Dimension("virtual_model.frequency_hz", 0.3, 6.0, True, 3.0, "Hz"),
    Dimension("virtual_model.damping_ratio", 0.3, 2.0, False, 1.0, "-"),
    Dimension("virtual_model.leg_stiffness", 1e5, 5e6, True, 5e5, "N/m"),
    Dimension("virtual_model.max_correction", 0.01, 0.1, False, 0.05, "m"),
)
_CONTACT_SEARCH = (
    Dimension("contact_force", 100.0, 3000.0, True, 500.0, "N"),
    Dimension("contact_search_speed", 0.02, 0.3, True, 0.1, "m/s"),
)
_T_R = (Dimension("T_r", 0.4, 2.5, False, 1.1, "s"),)
_WT_RULES = (
    Dimension("touchdown_force", 1000.0, 12000.0, True, 4000.0, "N"),
    Dimension("search_depth", 0.01, 0.15, False, 0.06, "m"),
    Dimension("replan_residual", 2e-4, 5e-3, True, 8.726646259971648e-4, "rad"),
)

#: scheme -> its free parameters in the ``hexocp`` variant.
SPACES: dict[str, tuple[Dimension, ...]] = {
    "WO": (),
    "WF": _IMPEDANCE,
    "WV": _VIRTUAL_MODEL,
    "WFV": _IMPEDANCE + _VIRTUAL_MODEL,
    "WT": _T_R + _WT_RULES,
    "WFT": _IMPEDANCE + _CONTACT_SEARCH,
}
#: scheme -> its free parameters in the ``paper`` variant (no rule parameter).
PAPER_SPACES: dict[str, tuple[Dimension, ...]] = {**SPACES, "WT": _T_R, "WFT": _IMPEDANCE}


def space(scheme: str, variant: str = "hexocp") -> tuple[Dimension, ...]:
    """The free parameters of ``scheme`` in ``variant`` (:data:`SPACES`, :data:`PAPER_SPACES`)."""
    from ..presets import check_variant

    check_variant(variant)
    if scheme not in SPACES:
        raise InvalidInputError(f"scheme {scheme!r} is not one of {tuple(SPACES)}")
    return (PAPER_SPACES if variant == "paper" else SPACES)[scheme]


def defaults(scheme: str, variant: str = "hexocp") -> dict[str, float]:
    """Today's values of the free parameters."""
    return {d.name: d.default for d in space(scheme, variant)}


def gains(scheme: str, values: dict[str, float], variant: str = "hexocp") -> Gains:
    """The :class:`Gains` of a point of the space (values clipped into the box).

    Raises:
        InvalidInputError: a name that is not a free parameter of the scheme.
    """
    dims = {d.name: d for d in space(scheme, variant)}
    unknown = sorted(set(values) - set(dims))
    if unknown:
        raise InvalidInputError(f"{unknown} are not free parameters of {scheme}: {sorted(dims)}")
    clipped = {k: min(max(float(v), dims[k].low), dims[k].high) for k, v in values.items()}
    return Gains(scheme, tuple(clipped.items()), variant)


__all__ = ["PAPER_SPACES", "SPACES", "Dimension", "defaults", "gains", "space"]
