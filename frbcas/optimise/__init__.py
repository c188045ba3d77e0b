"""Clearance-ratio optimisation of floating ring bearings with Ipopt (simultaneous approach).

The paper's conclusion: the clearance ratio C_o/C_i is the dominant and most convenient design
parameter, bounded below by the inner film and above by the minimum outer film thickness and the
oil flow.  This module turns that into a nonlinear program (NLP) solved by Ipopt through CasADi::

    minimise    J(d) = sum_s w_s P_friction(d, s) / sum_s w_s          (weighted friction, W)
    over        d = design variables (default: C_o/C_i, one value for both bearings)
                and, for every operating speed s, the steady state: rotor coordinates, ring
                positions, ring spins and every film's nodal pressures
    subject to  equilibrium of every speed (force, moment and ring-torque balances, Reynolds
                residuals of every film: equality constraints),
                h_min(film, s) >= h_abs  and  h_min(film, s) >= f C_film   (every film and speed),
                Q_total(s) <= Q_supply,  Q_total(s) >= Q_cooling,
                optional bounds on every ring speed ratio,
                bounds on d.

The steady state is *embedded* (the simultaneous approach, ``formulation="algebraic"`` of
:class:`frbcas.system.TurbochargerModel`): the film pressures are NLP variables and the film
residuals are constraints, so no film is solved inside an objective evaluation.  CasADi builds
the whole NLP as one SX graph and hands Ipopt exact first and second derivatives (exact
Lagrangian Hessian, no quasi-Newton).

Design variables (:data:`DESIGN_VARIABLES`), each shared by both bearings unless
``per_bearing=True``:

* ``clearance_ratio`` C_o/C_i: outer clearance = ratio x inner clearance;
* ``inner_clearance`` C_i (m): journal diameter fixed, ring bore = journal + 2 C_i;
* ``length_ratio`` L_o/L_i: inner film length fixed;
* ``diameter_ratio`` D_o/D_i: ring outer diameter over ring bore diameter (the paper's 1.52).

Changing a ring dimension changes the ring: its mass scales with the annulus area times its axial
length (the outer film length, as in :mod:`frbcas.config`) and its polar inertia with
m (R_o^2 + R_b^2)/2; at the start design both equal the configured values exactly.

Scaling (the NLP is solved in these units; everything reported is SI):

* mechanical unknowns: the model's scaled state (lengths by the smallest clearance, spins by the
  reference speed), O(0.1-1);
* pressures: the film scaling of :mod:`frbcas.scaling`, O(1);
* equilibrium residuals: rotor and ring accelerations per 1 g, ring spin rate per 1e3 rad/s^2
  (as in :func:`frbcas.steady.equilibrium`); film residuals are O(1) by construction;
* objective: divided by its value at the start design (``objective_scale_W``);
* film-thickness constraints per 1 um, flow constraints per 1 L/min, speed ratios as they are.

Lagrange multipliers are reported as *prices*: the increase of the weighted friction power (W)
per unit tightening of the limit (W per um of film thickness, W per L/min of flow, W per 0.01
of ring speed ratio), i.e. -lambda * objective_scale / constraint_scale.  They are first-order
sensitivities of the optimum, checked against re-solves in ``tests/test_optimise.py``.

Stability margin: not offered.  The Table 1 rotor's equilibria are linearly unstable over the
whole speed range (FRB oil whirl: the largest real part of the linearisation is positive), so a
margin >= 0 constraint would make every design infeasible, and the spectral abscissa is not a
smooth function of the design (eigenvalues cross and coalesce); a smooth surrogate would need a
fixed eigenvalue branch, which is not well defined across the design range.  See
:func:`frbcas.steady.linearise` for checking the optimum a posteriori.

Infeasible limits: when Ipopt does not find a feasible point, :meth:`ClearanceOptimisation.solve`
runs a feasibility phase -- the same embedded equilibria with every inequality relaxed by a
non-negative slack, minimising the sum of scaled slacks -- and raises
:class:`InfeasibleLimits` naming every constraint that cannot be met and by how much (SI).

The subpackage:

================  ================================================================================
module            what lives there
================  ================================================================================
``limits``        :class:`Limits`, :class:`Constraint` and the inequality rows of one operating point
``space``         the design variables (:data:`DESIGN_VARIABLES`), their bounds and the model
                  parameters of a design (the ring rule of :mod:`frbcas.design`, in SX)
``nlp``           the NLP graphs, their exact derivatives, the state bounds and the Ipopt instances
``feasibility``   the feasibility phase and :class:`InfeasibleLimits`
``result``        :class:`OptimisationResult` (prices, report) and :func:`result_json`
``check``         the plain steady solver's view of a design: equilibria, objective and
                  constraints, the brute-force sweep (independent of the NLP)
``problem``       :class:`ClearanceOptimisation`: the parts joined, the start point, the solve
                  with its retries
================  ================================================================================
"""

from __future__ import annotations

from .feasibility import InfeasibleLimits
from .limits import EPS_VALID, L_PER_MIN, Constraint, Limits
from .problem import DEFAULT_SPEEDS_RPM, ClearanceOptimisation
from .result import OptimisationError, OptimisationResult, result_json
from .space import DESIGN_VARIABLES

__all__ = ["DEFAULT_SPEEDS_RPM", "DESIGN_VARIABLES", "EPS_VALID", "L_PER_MIN", "ClearanceOptimisation", "Constraint",
           "InfeasibleLimits", "Limits", "OptimisationError", "OptimisationResult", "result_json"]
