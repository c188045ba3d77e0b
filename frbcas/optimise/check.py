"""The plain steady solver's view of a design, independent of the NLP: the equilibria of every
speed (:func:`frbcas.steady.equilibrium`, pressures eliminated), the objective and the constraints
from them, and the brute-force sweep of one design variable (the check of an optimum)."""

from __future__ import annotations

import time

import numpy as np

from ..steady import EquilibriumError, equilibrium


def plain_equilibrium(problem, dv, rpm, x0=None):
    """Plain steady equilibrium (gravity, no unbalance) of design ``dv`` of ``problem`` (a
    :class:`~frbcas.optimise.ClearanceOptimisation`) at ``rpm``: Newton from ``x0`` (default: the
    start of :func:`frbcas.steady.equilibrium`); when that fails (it does at some large outer
    clearances), by continuation from the configuration's design in 8 steps."""
    try:
        return equilibrium(problem.model_elim, problem.parameters(dv, rpm), x0=x0)
    except EquilibriumError:
        base = problem.space.vector(None)
        x = None
        for t in np.linspace(0.0, 1.0, 9):
            eq = equilibrium(problem.model_elim, problem.parameters(base + t * (dv - base), rpm), x0=x)
            x = eq.x
        return eq


def evaluate(problem, design, x0s=None, result=None):
    """Objective and constraint values of ``design`` from the plain steady solver: see
    :meth:`frbcas.optimise.ClearanceOptimisation.evaluate`."""
    if result is not None:   # re-solve an NLP result, Newton started from its states
        design = result.design
        x0s = [np.asarray(pt["state_scaled"]) for pt in result.points]
    dv = problem.space.vector(design)
    eqs = []
    for s, rpm in enumerate(problem.speeds_rpm):
        eqs.append(plain_equilibrium(problem, dv, rpm, None if x0s is None else x0s[s]))
    return evaluate_equilibria(problem, eqs) + (eqs,)


def evaluate_equilibria(problem, eqs):
    """Objective (W) and the constraints of ``problem.constraints`` (same order: dicts of name,
    value, limit, margin, SI, margin >= 0 when met) from the plain equilibria ``eqs`` of every speed."""
    m = problem.model_elim
    films = [(b, f) for b in m.bearing_names for f in ("inner", "outer")]
    J = 0.0
    outs = {}
    for s, (rpm, eq) in enumerate(zip(problem.speeds_rpm, eqs)):
        o = dict(eq)
        J += problem.weights[s] * sum(o[f"{b}_power_{f}_W"] for b, f in films)
        o["flow_total_m3s"] = sum(o[f"{b}_flow_supply_{f}_m3s"] for b, f in films)
        outs[float(rpm)] = (o, eq.p)
    out = []
    for c in problem.constraints:
        o, p = outs[c.speed_rpm]
        v = o[c.quantity]
        if c.limit_frac is not None:
            b, f = c.film.rsplit("_", 1)
            lim = c.limit_frac * p[m.parameters.bearing_index(b, f"{f}_clearance")]
        else:
            lim = c.limit_abs
        out.append({"name": c.name, "value": float(v), "limit": float(lim),
                    "margin": float(v - lim if c.kind == "lower" else lim - v)})
    return float(J), out


def sweep(problem, values, variable=None):
    """Brute-force sweep of one design variable: see :meth:`frbcas.optimise.ClearanceOptimisation.sweep`."""
    names = problem.space.names
    variable = names[0] if variable is None else variable
    if variable not in names:
        raise ValueError(f"unknown design variable {variable!r}; this problem has {names}")
    j = names.index(variable)
    t0 = time.perf_counter()
    vals = np.asarray(values, float)
    obj, feas, rows = [], [], []
    x0s = None
    for v in vals:
        dv = problem.space.vector(None)
        dv[j] = v
        try:
            J, cons, eqs = problem.evaluate(dv, x0s)
            x0s = [eq.x for eq in eqs]
        except EquilibriumError:
            J, cons, eqs = float("nan"), [], None
            x0s = None
        obj.append(J)
        ok = bool(eqs is not None and all(c["margin"] >= 0 for c in cons))
        feas.append(ok)
        rows.append({"value": float(v), "objective_W": J, "feasible": ok,
                     "constraints": cons,
                     "points": [dict(eq) for eq in eqs] if eqs is not None else None})
    obj = np.asarray(obj)
    feas = np.asarray(feas)
    best = None
    if feas.any():
        k = int(np.nanargmin(np.where(feas, obj, np.inf)))
        best = float(vals[k])
    return {"variable": variable, "values": vals, "objective_W": obj, "feasible": feas, "rows": rows,
            "best": best, "seconds": time.perf_counter() - t0}


def fd_check(problem, result) -> dict:
    """The optimum of an NLP on other films (film maps) re-evaluated on the plain solver's FD films
    (Newton started from the NLP's states): per speed every film's minimum thickness and the
    total supply flow on both and their differences, the constraints on FD films (name, value,
    limit, margin), and whether every limit holds on FD films (``limits_hold``).  Differences
    are FD minus NLP, relative to the FD value."""
    m = problem.model_elim
    films = [f"{b}_hmin_{f}_m" for b in m.bearing_names for f in ("inner", "outer")]
    J, cons, eqs = evaluate(problem, None, None, result)
    points, worst_h, worst_q = [], 0.0, 0.0
    for rpm, pt, eq in zip(problem.speeds_rpm, result.points, eqs):
        o = dict(eq)
        q_fd = sum(o[f"{b}_flow_supply_{f}_m3s"] for b in m.bearing_names for f in ("inner", "outer"))
        row = {"speed_rpm": float(rpm), "flow_total_m3s": [float(pt["flow_total_m3s"]), float(q_fd)]}
        for n in films:
            row[n] = [float(pt[n]), float(o[n])]
            worst_h = max(worst_h, abs(o[n] - pt[n]) / abs(o[n]))
        worst_q = max(worst_q, abs(q_fd - pt["flow_total_m3s"]) / abs(q_fd))
        points.append(row)
    return {"model": m.describe(), "points": points, "hmin_rel_difference_max": float(worst_h),
            "flow_rel_difference_max": float(worst_q),
            "objective_W": [float(result.objective_W), float(J)],
            "constraints": cons, "limits_hold": bool(all(c["margin"] >= 0 for c in cons))}
