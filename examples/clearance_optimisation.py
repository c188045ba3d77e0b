"""The clearance optimisation: the best clearance ratio C_o/C_i by Ipopt.

The parameter study (``examples/parameter_study.py``) shows the trade-off of the clearance
ratio; :class:`frbcas.optimise.ClearanceOptimisation` states it as a nonlinear program:

* minimise the friction power of both bearings, averaged over the operating speeds
  (60,000 and 110,000 rpm here, equal weights),
* over the clearance ratio C_o/C_i (one value for both bearings, bounds 1.2 ... 4.0; the inner
  clearance is fixed, so the ratio sets the outer clearance),
* subject to the static equilibrium at every speed -- embedded in the program: the rotor and
  ring positions, the ring speeds and every film's nodal pressures are variables of the NLP and
  the equilibrium and Reynolds equations are equality constraints (the *simultaneous* approach,
  solved by Ipopt with exact CasADi derivatives) -- and to the limits
  :class:`frbcas.optimise.Limits`: every film at least 5 um thick, every outer film at least
  0.6 of its clearance (outer eccentricity ratio <= 0.4, the ring must not float too far out and
  lose film stiffness), and the total oil flow within 0.2 ... 3 L/min.

Here the films are coarse (12 x 5 FD grid) with Gümbel cavitation.  What to look at:

* the optimum and the **active constraints** printed by ``result.summary()``: a larger outer
  clearance lowers the friction a little, so the optimiser opens the outer clearance until the
  outer film of the heavier turbine bearing reaches its eccentricity limit at the lower speed
  (where the film is weakest).  The *price* of an active constraint is its Lagrange multiplier in
  physical units: how many watts of friction one micrometre of that limit costs;
* ``optimum.png`` -- the same problem by brute force: the plain steady solver
  (``problem.sweep``) evaluates the objective and the constraints on a grid of ratios.  The
  optimum of Ipopt sits where the feasible part of the sweep ends, where the turbine outer film
  thickness at 60,000 rpm meets its 0.6 C_o limit line.

Run it with ``python examples/clearance_optimisation.py``; output goes to ``$FRBCAS_EXAMPLE_OUT``
(default ``output/examples/clearance_optimisation``).  ``scripts/optimise_clearance.py`` is the
full job (finer grid, more speeds, the checks of the prices by re-solves).
"""

import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import frbcas  # noqa: E402
from frbcas.optimise import ClearanceOptimisation  # noqa: E402

OUT = Path(os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/clearance_optimisation"))
OUT.mkdir(parents=True, exist_ok=True)

t0 = time.perf_counter()
tc = frbcas.load_preset("table1")
problem = ClearanceOptimisation(tc, grid=(12, 5), speeds_rpm=(60e3, 110e3), cavitation="gumbel")
result = problem.solve()
print(result.summary())

lo, hi = float(problem.space.lower[0]), float(problem.space.upper[0])
ratio = result.design["clearance_ratio"]
ci = tc.bearings[0].inner_film.clearance_m
print(f"\noptimum C_o/C_i = {ratio:.4f} within the bounds [{lo:g}, {hi:g}] "
      f"(Table 1: {tc.bearings[0].outer_film.clearance_m / ci:.3f}); outer clearance {ratio * ci * 1e6:.1f} um")
for pt, rpm in zip(result.points, problem.speeds_rpm):
    print(f"  at {rpm:.0f} rpm: friction {pt['friction_total_W']:.1f} W, "
          f"oil flow {pt['flow_total_m3s'] * 6e4:.3f} L/min, "
          f"ring speed ratios {pt['compressor_ring_speed_ratio']:.3f} / {pt['turbine_ring_speed_ratio']:.3f}")

# the brute-force view: objective and the active constraint on a grid of ratios
values = np.linspace(1.6, 3.0, 8)
sw = problem.sweep(values)
active = result.active
fig, axes = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
J = np.asarray(sw["objective_W"])
feas = np.asarray(sw["feasible"])
axes[0].plot(values, J, "-", color="0.6")
axes[0].plot(values[feas], J[feas], "o", color="tab:green", label="feasible (plain steady solver)")
axes[0].plot(values[~feas], J[~feas], "x", color="tab:red", label="violates a limit")
axes[0].plot([ratio], [result.objective_W], "*", color="k", ms=14, label="Ipopt optimum")
axes[0].set_ylabel("weighted friction power (W)")
axes[0].legend(fontsize=8)
for c in active:
    k = [i for i, cc in enumerate(sw["rows"][0]["constraints"]) if cc["name"] == c["name"]][0]
    v = [row["constraints"][k]["value"] * 1e6 for row in sw["rows"]]
    lim = [row["constraints"][k]["limit"] * 1e6 for row in sw["rows"]]
    axes[1].plot(values, v, "o-", label=f"{c['name']}: value")
    axes[1].plot(values, lim, "--", label="its limit")
    axes[1].plot([ratio], [c["value"] * 1e6], "*", color="k", ms=14)
axes[1].set_ylabel("film thickness (um)")
axes[1].set_xlabel("clearance ratio C_o/C_i")
axes[1].legend(fontsize=8)
for ax in axes:
    ax.axvline(ratio, color="k", lw=0.6, ls=":")
    ax.grid(alpha=0.3)
fig.suptitle("Clearance optimisation: Ipopt against a brute-force sweep (FD 12x5, 60 and 110 krpm)", fontsize=10)
fig.tight_layout()
fig.savefig(OUT / "optimum.png", dpi=100)
plt.close(fig)
print(f"sweep: best feasible grid value {sw['best']}, {sw['seconds']:.1f} s")

key = {"clearance_ratio": ratio, "lower": lo, "upper": hi, "objective_W": result.objective_W,
       "status": result.status, "active": [c["name"] for c in active],
       "prices_W_per_unit": [c["price"] for c in active], "sweep_best": sw["best"]}
print(f"wall time {time.perf_counter() - t0:.1f} s; figure in {OUT}/")
print("key numbers:", json.dumps(key))
