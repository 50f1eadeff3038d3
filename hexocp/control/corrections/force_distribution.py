"""The force distribution and the foot impedance (WF, WFV; internal forces only for WFT).

The QP's desired forces ``F_des`` (in C) against the measured ones give the error
``e = F_des - F_meas`` on the support legs (0 on swing legs, where a measured component is not
finite, and when the QP fell back). ``internal`` (WFT) keeps its internal part only, the projection
on the null space of the support legs' force and moment balance, and restarts the impedance at
each cycle start, when the corrections are folded into the plan. The impedance
``M x'' + D x' + K x = -e`` per foot and axis of C (:func:`hexocp.control.impedance.impedance_step_expr`)
gives the feet's displacement ``x``; a swing leg's state is zero. Status: FORCE_NONFINITE,
FORCE_QP_FALLBACK. See docs/schemes.md.
"""

from __future__ import annotations

import casadi as ca

from ...model.layout import PARAMETERS
from ..controller import _any
from ..impedance import IMPEDANCE_STATE, impedance_step_expr
from .base import Correction, CorrectionContext

N_FOOT = 18


class ForceDistribution(Correction):
    """The force correction (module docstring); ``internal=True`` is WFT's."""

    needs_qp = True

    def __init__(self, internal: bool):
        self.internal = bool(internal)
        self.folds = self.internal

    def apply(self, ctx: CorrectionContext) -> None:
        fin, s18 = ctx.fin, ctx.s18
        use = ca.if_else(ctx.qp_ok > 0.5, 1, 0) * s18 * ca.vertcat(*[ca.if_else(fin[k], 1, 0) for k in range(N_FOOT)])
        err, state = use * (ctx.F_des - ctx.F_safe), ctx.impedance
        search = ctx.contact_search
        if self.internal:  # WFT: internal forces only; restart from the folded plan at a cycle start
            internal = PARAMETERS.get(ctx.par, "wft_internal_only") > 0.5
            err = ca.if_else(internal, ctx.tick._internal_part(err, ctx.feet_C, s18), err)
            state = ca.if_else(ctx.cycle_start, ca.DM.zeros(IMPEDANCE_STATE.size), state)
            search = ca.if_else(ctx.cycle_start, ca.DM.zeros(6), search)
        state_new, _, _ = impedance_step_expr(state, err, ctx.dt, ctx.gains["impedance"])
        state_new = ca.vertcat(s18 * state_new[:N_FOOT], s18 * state_new[N_FOOT:])  # swing legs: zero state
        ctx.state = state_new
        ctx.dC_F = state_new[:N_FOOT]
        ctx.search = search if self.internal else ca.DM.zeros(6)

    def bits(self, ctx: CorrectionContext) -> list:
        return [("FORCE_NONFINITE", _any(ca.logic_not(ctx.fin))), ("FORCE_QP_FALLBACK", ctx.qp_ok < 0.5)]

    def uses_plane(self, ctx: CorrectionContext) -> bool:
        return True
