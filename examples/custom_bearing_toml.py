"""A custom bearing from a TOML file: tighter clearances, the static equilibrium, film characteristics.

Every frbcas configuration is a TOML file (see the configuration reference for every key, its
unit and its allowed range).  The simplest way to a custom design is to start from a preset:
``load_preset("table1").to_dict()`` is the whole configuration as a dictionary, which
``tomli_w`` writes as TOML.  Here the radial clearances of both bearings are changed -- inner
film 18.5 -> 15 um, outer film 40.5 -> 30 um (clearance ratio C_o/C_i 2.19 -> 2.0) -- and the
file is loaded back with :meth:`frbcas.config.Turbocharger.from_toml`, which checks every value
(a clearance out of its range is refused with the key path and the range).  The first attempt
is refused on purpose: the inner clearance ties the ring bore to the journal diameter (a section
of the rotor), so changing it alone is inconsistent; the example then widens the ring bore,
``ring.inner_diameter_m`` = journal diameter + 2 C_i, and the file loads.  The same file works
with every script: ``python scripts/run_transient.py --config custom_bearing.toml``.

The *static equilibrium* (:func:`frbcas.equilibrium`) is the rest position of journals and rings
under gravity with the rings spinning freely at the speed where the inner-film drive torque
balances the outer-film drag (no unbalance).  It is solved by Newton's method on the coupled
residuals of rotor, rings and all four films (16 x 5 FD grid per film here).  Its named outputs,
``eq[...]``, are the film characteristics a bearing designer looks at:

* eccentricity ratio ``B_eps_F`` and minimum film thickness ``B_hmin_F_m`` (film ``F`` of
  bearing ``B``): how close the surfaces come;
* friction power ``B_power_F_W``: the heat the film makes (the inner film, with the larger
  sliding speed and smaller clearance, makes most of it);
* the oil flow fed into the film, ``B_flow_supply_F_m3s``, and the peak pressure ``B_pmax_F_Pa``;
* the ring speed ratio ``B_ring_speed_ratio``.

What to look at: tighter clearances mean thinner films and more shear, so more friction power and
less oil flow; the ring turns at a different speed because both torques change.  The figure
``characteristics.png`` sets the custom design beside the Table 1 design.

Run it with ``python examples/custom_bearing_toml.py``; the TOML file and the figure go to
``$FRBCAS_EXAMPLE_OUT`` (default ``output/examples/custom_bearing_toml``).
"""

import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import tomli_w  # noqa: E402

import frbcas  # noqa: E402
from frbcas.config import ConfigError, Turbocharger  # noqa: E402

OUT = Path(os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/custom_bearing_toml"))
OUT.mkdir(parents=True, exist_ok=True)
INNER_CLEARANCE_M, OUTER_CLEARANCE_M = 15e-6, 30e-6

t0 = time.perf_counter()
# 1. write the custom configuration: the Table 1 preset with changed clearances
data = frbcas.load_preset("table1").to_dict()
data["name"] = "custom"
data["description"] = "Table 1 turbocharger with tighter bearing clearances (15 / 30 um)"
journal_d = {b["name"]: b["ring"]["inner_diameter_m"] - 2 * b["inner_film"]["clearance_m"]   # 14.463 mm
             for b in data["bearings"]}
for bearing in data["bearings"]:
    bearing["inner_film"]["clearance_m"] = INNER_CLEARANCE_M
    bearing["outer_film"]["clearance_m"] = OUTER_CLEARANCE_M
toml_path = OUT / "custom_bearing.toml"
with open(toml_path, "wb") as fh:
    tomli_w.dump(data, fh)
# the journal diameter is the rotor's section under the film and the ring bore is a ring key:
# a new inner clearance alone contradicts them, and loading the file says so
try:
    Turbocharger.from_toml(toml_path)
except ConfigError as err:
    print(f"refused as expected: {err}\n")
# keep the journal, widen the ring bore: bore = journal diameter + 2 C_i
for bearing in data["bearings"]:
    bearing["ring"]["inner_diameter_m"] = round(journal_d[bearing["name"]] + 2 * INNER_CLEARANCE_M, 9)
with open(toml_path, "wb") as fh:
    tomli_w.dump(data, fh)
print(f"wrote {toml_path}")

# 2. load it (validated like any configuration file) and solve both designs' equilibria
designs = {"table1": frbcas.load_preset("table1"), "custom": Turbocharger.from_toml(toml_path)}
QUANTITIES = (  # (output name without the bearing, label, factor to the printed unit)
    ("ring_speed_ratio", "ring speed ratio", 1.0),
    ("eps_inner", "eccentricity ratio, inner film", 1.0),
    ("eps_outer", "eccentricity ratio, outer film", 1.0),
    ("hmin_inner_m", "min film thickness inner (um)", 1e6),
    ("hmin_outer_m", "min film thickness outer (um)", 1e6),
    ("power_inner_W", "friction power inner (W)", 1.0),
    ("power_outer_W", "friction power outer (W)", 1.0),
    ("flow_supply_inner_m3s", "oil flow into inner film (L/min)", 6e4),
    ("flow_supply_outer_m3s", "oil flow into outer film (L/min)", 6e4),
    ("pmax_inner_Pa", "peak pressure inner (MPa)", 1e-6),
    ("pmax_outer_Pa", "peak pressure outer (MPa)", 1e-6),
)
results = {}
for name, tc in designs.items():
    b = tc.bearings[0]
    model = frbcas.TurbochargerModel(tc, grid=(16, 5))
    eq = frbcas.equilibrium(model)          # the configured 110,000 rpm, gravity, no unbalance
    results[name] = dict(eq)
    print(f"\n{name}: C_i = {b.inner_film.clearance_m * 1e6:.1f} um, C_o = {b.outer_film.clearance_m * 1e6:.1f} um, "
          f"{tc.operation.speed_rpm:.0f} rpm; equilibrium in {eq.iterations} Newton iterations")
    print(f"  {'':34s}" + "".join(f"{bn:>12s}" for bn in model.bearing_names))
    for q, label, f in QUANTITIES:
        print(f"  {label:34s}" + "".join(f"{eq[f'{bn}_{q}'] * f:12.4g}" for bn in model.bearing_names))

# 3. the figure: every quantity of the compressor bearing, custom relative to Table 1
bearing = "turbine"        # the more heavily loaded bearing
fig, ax = plt.subplots(figsize=(8, 4.8))
labels = [label for _, label, _ in QUANTITIES]
rel = [results["custom"][f"{bearing}_{q}"] / results["table1"][f"{bearing}_{q}"] for q, _, _ in QUANTITIES]
ax.barh(np.arange(len(rel)), rel, color="tab:blue")
ax.axvline(1.0, color="k", lw=0.8)
ax.set_yticks(np.arange(len(rel)), labels, fontsize=8)
ax.invert_yaxis()
ax.set_xlabel("custom design / Table 1 design")
ax.set_title(f"{bearing} bearing at equilibrium: clearances 15/30 um against 18.5/40.5 um", fontsize=9)
ax.grid(axis="x", alpha=0.3)
fig.tight_layout()
fig.savefig(OUT / "characteristics.png", dpi=100)
plt.close(fig)

key = {f"{n}_{bn}_{q}": results[n][f"{bn}_{q}"] for n in results for bn in ("compressor", "turbine")
       for q in ("ring_speed_ratio", "hmin_inner_m", "hmin_outer_m", "power_inner_W", "flow_supply_inner_m3s")}
key["custom_inner_clearance_m"] = INNER_CLEARANCE_M
key["custom_outer_clearance_m"] = OUTER_CLEARANCE_M
print(f"\nwall time {time.perf_counter() - t0:.1f} s; figure in {OUT}/")
print("key numbers:", json.dumps(key))
