"""Regression reference of the model layer (tests/test_layer_regression.py).

Records, with the code of the commit it is run on, numbers that a refactoring of the model layer
(state layout, cached functions, events) must reproduce to the tolerances of the test (which
explains each; a regression, not a validation):

(a) a short IDAS transient and a short Newmark transient of the default turbocharger (Table 1
    preset) at a coarse 32x9 grid on every film, Gumbel cavitation, eliminated pressures, the
    virtual machine (``compiled=False``), every option pinned;
(b) the static equilibrium and the linearisation's eigenvalues at the same model;
(c) one row of the parameter study (``frbcas.study.evaluate_point``, 24x7 grid, steady);
(d) one clearance optimum (``frbcas.optimise.ClearanceOptimisation``, 12x5 grid, two speeds).

Film temperatures are those configured in the preset (``film temperature_C`` or the oil table's
inner / outer film temperatures); no thermal model.  Run from the repository root:

    PYTHONPATH=$PWD python tests/data/make_layer_reference.py

writes ``tests/data/layer_reference.npz`` (float64, full precision; states in SI, so that a change
of the model's scales -- they were the operating speed's, now the film scaling's reference speed --
leaves the reference valid).  These are regression values
(the code against an earlier version of itself), not a validation of the physics.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "layer_reference.npz"

#: every option of the reference model and runs, pinned
MODEL_OPTIONS = dict(film="fd", grid=(32, 9), reduction="craig-bampton", n_modes=8, formulation="eliminated",
                     cavitation="gumbel", film_form="sx")
IDAS_SOLVER = dict(rtol=1e-5, atol=1e-5, max_steps=20000, compiled=False)
IDAS_OPTIONS = dict(speed_rpm=110e3, revolutions=2, outputs_per_rev=16, chunk_revs=1, breakdown_fraction=0.05,
                    unbalance_scale=1.0)
NEWMARK_SOLVER = dict(steps_per_rev=64, iteration="fixed-point", compiled=False)
NEWMARK_OPTIONS = dict(speed_rpm=110e3, revolutions=0.5, outputs_per_rev=16, breakdown_fraction=0.05,
                       unbalance_scale=1.0)
STUDY_GRID = (24, 7)
STUDY_POINT = dict(mode="steady", diameter_ratio=1.6, length_ratio=1.3, clearance_ratio=2.4, speed_rpm=90e3,
                   supply_pressure_Pa=3e5, unbalance_scale=0.0)
OPT_OPTIONS = dict(grid=(12, 5), speeds_rpm=(60e3, 110e3), cavitation="gumbel")


def compute(fine: bool = False) -> dict:
    """Every reference array, by name, with the FD films in their SX form (the banded LDL^T in
    the graph, ``film_form="sx"``; the study's and the optimisation's coarse grids are in SX form
    under ``"auto"``), the form the reference was recorded with; ``fine``: also the IDAS run at
    rtol 1e-8 (``idas_fine_*``, recorded with the reference, not computed by the test)."""
    return _compute(fine)


def _compute(fine: bool) -> dict:
    from frbcas import study
    from frbcas.config import load_preset
    from frbcas.integrate import simulate
    from frbcas.solvers import IDASSolver, NewmarkSolver
    from frbcas.optimise import ClearanceOptimisation
    from frbcas.steady import equilibrium, linearise
    from frbcas.system import TurbochargerModel

    tc = load_preset("table1")
    if hasattr(tc, "thermal"):   # recorded before the thermal model: its films at fixed temperatures
        tc = tc.updated({"thermal": "isothermal"})
    model = TurbochargerModel(tc, **MODEL_OPTIONS)
    out = {}
    p = model.default_parameters(unbalance_scale=0.0)
    eq = equilibrium(model, p)
    # states in SI (the scaled states' units are the model's choice: x_SI = x * model.state_scale)
    si = model.state_scale
    out["eq_x"] = eq.x * si
    out["eq_iterations"] = np.array(eq.iterations, float)
    out["eq_residual"] = np.array(eq.residual)
    out["eq_outputs"] = np.array([eq[n] for n in model.output_names])
    ev = linearise(model, eq).eigenvalues
    ev = ev[np.lexsort((ev.imag, ev.real))]
    out["lin_eig_real"], out["lin_eig_imag"] = ev.real, ev.imag
    sol = simulate(model, solver=IDASSolver(**IDAS_SOLVER), **IDAS_OPTIONS)
    out["idas_t"], out["idas_x"], out["idas_series"] = sol.t, sol.x * si, sol.ys
    out["idas_steps"] = np.array([sol.solver_steps, sol.rhs_evals], float)
    if fine:
        # the same run at rtol = atol = 1e-8: its difference from the run above is the run's own
        # integration error, from which the test sets its tolerance (another CPU, BLAS or library
        # version takes other steps, and lands anywhere within that error)
        fine_sol = simulate(model, solver=IDASSolver(**{**IDAS_SOLVER, "rtol": 1e-8, "atol": 1e-8}), **IDAS_OPTIONS)
        out["idas_fine_x"], out["idas_fine_series"] = fine_sol.x * si, fine_sol.ys
    sol = simulate(model, solver=NewmarkSolver(**NEWMARK_SOLVER), **NEWMARK_OPTIONS)
    out["newmark_t"], out["newmark_x"], out["newmark_series"] = sol.t, sol.x * si, sol.ys
    spec = study.ModelSpec(tc, grid=STUDY_GRID)
    row = study.evaluate_point(spec, study.StudyPoint(**STUDY_POINT))
    if row["status"] != "ok":
        raise RuntimeError(f"reference study point failed: {row['status']} {row['reason']}")
    keys = sorted(k for k, v in row.items() if isinstance(v, float))
    out["study_keys"] = np.array(keys)
    out["study_values"] = np.array([row[k] for k in keys])
    res = ClearanceOptimisation(tc, **OPT_OPTIONS).solve()
    if res.status != "Solve_Succeeded":
        raise RuntimeError(f"reference optimisation ended with {res.status}")
    out["opt_design"] = np.array([res.design[k] for k in sorted(res.design)])
    out["opt_objective"] = np.array(res.objective_W)
    out["opt_iterations"] = np.array(res.iterations, float)
    out["opt_constraints"] = np.array([c["value"] for c in res.constraints])
    return out


def main():
    out = compute(fine=True)
    np.savez(OUT, **out)
    print(json.dumps({k: list(np.shape(v)) for k, v in out.items()}))


if __name__ == "__main__":
    sys.exit(main())
