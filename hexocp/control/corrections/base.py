"""The interface of a correction (:mod:`hexocp.control.corrections`), and what it reads."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass
class CorrectionContext:
    """What the corrections of one tick read and write (CasADi SX expressions; SI units).

    Read: ``mp`` the planned memory (MEMORY), ``sens`` the sensors, ``par`` the sanitised
    parameters, ``extra`` the corrected scheme's extra memory (SCHEME_MEMORY), ``gains`` the
    blocks' gain vectors (``_CorrectedTick.gains_expr``), ``dt`` [s], ``sup`` the support mask (6),
    ``s18`` the same per foot coordinate (18), ``feet_C`` the measured feet in C (18) [m],
    ``height`` of the body above the support plane [m] and ``plane_ok``, ``F_des`` the desired
    forces in C (18) [N], ``F_meas`` the measured ones and ``fin`` where they are finite,
    ``F_safe`` them with zeros where not, ``qp_ok`` 1 when the QP was solved, ``cycle_start``
    1 when WFT folds its corrections into the plan, ``tick`` the corrected tick builder, ``com``
    the CoM in C, ``impedance`` and ``contact_search`` the last tick's impedance state and
    contact-search extensions (of ``extra``).

    Written: ``dC_F`` (18) the force group's displacement of the feet in C [m] (the impedance and
    the contact search), ``dC_V`` (18) the virtual model's [m], ``state`` the impedance state
    (IMPEDANCE_STATE), ``search`` the contact search's extensions (6) [m].
    """

    mp: Any
    sens: Any
    par: Any
    extra: Any
    gains: dict
    dt: Any
    sup: Any
    s18: Any
    feet_C: Any
    height: Any
    plane_ok: Any
    F_des: Any
    F_meas: Any
    fin: Any
    F_safe: Any
    qp_ok: Any
    cycle_start: Any
    tick: Any
    com: Any
    regulate_height: bool
    impedance: Any
    contact_search: Any
    dC_F: Any = None
    dC_V: Any = None
    state: Any = None
    search: Any = None


class Correction:
    """One correction of the feet targets (a subclass per kind; module :mod:`hexocp.control.corrections`).

    Attributes:
        needs_qp: the force distribution QP runs in its tick (the C tick is composed around OSQP).
        folds: it folds into the plan at each cycle start (the plan's ``J_cmd`` from the joints sent).
    """

    needs_qp: bool = False
    folds: bool = False

    def apply(self, ctx: CorrectionContext) -> None:
        """Add this correction's displacement and state to ``ctx`` (in place)."""
        raise NotImplementedError

    def bits(self, ctx: CorrectionContext) -> list:
        """The status bits it may raise: ``[(SchemeStatus name, condition), ...]``."""
        return []

    def uses_plane(self, ctx: CorrectionContext) -> bool:
        """It reads the support plane (a degenerate one raises PLANE_DEGENERATE)."""
        return False
