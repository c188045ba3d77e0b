"""The default transient: the Table 1 turbocharger at 110,000 rpm.

The Table 1 turbocharger (``frbcas.load_preset("table1")``: a finite-element rotor with the
compressor and turbine wheels, two floating ring bearings) runs at its configured 110,000 rpm
with the configured wheel unbalance.  Every bearing has two oil films: the *inner* film between
the journal and the free-spinning ring, and the *outer* film between the ring and the housing.
Both films are solved by the Reynolds equation on a coarse finite-difference grid (16 x 5 nodes
per film here; the scripts default to 32 x 9) with Gümbel cavitation and the lumped thermal
model of the preset.

The run starts from the static equilibrium and lasts 0.08 s (about 147 shaft revolutions).  What
to look at:

* ``orbits.png`` -- journal and ring centre orbits in the housing frame.  The orbits are much
  larger than the unbalance response alone would give: the floating ring bearing rotor whirls
  (the well-known sub-synchronous oil whirl of turbocharger rotors), and the ring follows the
  journal.  The dashed circle is the geometric limit of the centre.
* ``spectrum.png`` -- the amplitude spectrum of the journal motion over the second half of the
  run: the synchronous 1x line (unbalance) and a much larger *sub-synchronous* peak, the whirl
  of the outer film at roughly 0.1x the shaft speed.  Its frequency follows the ring: about half
  the ring speed, the mean speed of the oil in a film whose other wall (the housing) is at rest.
* ``histories.png`` -- eccentricity ratios, ring speed ratio, minimum film thickness and friction
  power against time.  The ring turns at roughly a quarter of the shaft speed: the inner film
  drives it and the outer film brakes it.

The numbers printed at the end are the ring speed ratio of each bearing (ring / shaft speed,
between 0 and 1), the dominant journal frequency as a multiple of the shaft speed, and the mean
friction power of the films.  A finer grid (``grid=(32, 9)``, the default of
``scripts/run_transient.py``) changes these numbers by a few per cent; the
coarse setting is for a quick look.

Run it with ``python examples/default_transient.py``; the figures go to the folder named by the
environment variable ``FRBCAS_EXAMPLE_OUT`` (default ``output/examples/default_transient``).
"""

import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import frbcas  # noqa: E402
from frbcas import plots  # noqa: E402

OUT = Path(os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/default_transient"))
OUT.mkdir(parents=True, exist_ok=True)

t0 = time.perf_counter()
tc = frbcas.load_preset("table1")
model = frbcas.TurbochargerModel(tc, grid=(16, 5))      # coarse FD grid of every film
print(model.describe())

# the static equilibrium (gravity only, no unbalance): the starting point of the transient and
# the cross in the orbit plots
eq = frbcas.equilibrium(model, model.default_parameters(unbalance_scale=0.0))

# 0.08 s at the configured 110,000 rpm with the configured unbalance
sol = frbcas.simulate(model, duration=0.08, outputs_per_rev=16)
print(f"{sol.revolutions:.0f} shaft revolutions simulated in {sol.wall_time:.1f} s of integration")

plots.orbits(sol, str(OUT / "orbits.png"), fraction=0.3, equilibrium=eq.outputs)
plots.spectrum(sol, str(OUT / "spectrum.png"), fraction=0.5)
plots.histories(sol, str(OUT / "histories.png"))

summary = sol.summary()
key = {"revolutions": sol.revolutions}
for b, e in summary["bearings"].items():
    dom = e["dominant_frequencies"][0] if e["dominant_frequencies"] else None
    ratio = dom["shaft_multiple"] if dom else float("nan")
    print(f"{b:10s}: ring speed ratio {e['ring_speed_ratio_mean']:.3f}, dominant journal frequency "
          f"{dom['hz'] if dom else float('nan'):.0f} Hz = {ratio:.3f} x shaft speed, "
          f"friction inner {e['power_inner_mean_W']:.0f} W / outer {e['power_outer_mean_W']:.0f} W, "
          f"max eccentricity inner {e['eps_inner_max']:.2f} / outer {e['eps_outer_max']:.2f}")
    key[f"{b}_ring_speed_ratio"] = e["ring_speed_ratio_mean"]
    key[f"{b}_whirl_ratio"] = ratio
    key[f"{b}_power_W"] = e["power_inner_mean_W"] + e["power_outer_mean_W"]
print(f"wall time {time.perf_counter() - t0:.1f} s; figures in {OUT}/")
print("key numbers:", json.dumps(key))
