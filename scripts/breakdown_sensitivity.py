#!/usr/bin/env python
"""Which modelled choices move the film breakdown of the default turbocharger at its design speed.

The default turbocharger (preset table1, converged default grids) is run from its static
equilibrium at 110,000 rpm for 0.08 s with the film-breakdown stop (minimum film below 5 % of the
clearance).  Each variant changes one modelled choice that the paper does not fix, and is its own
run (no interpolation): the bearing positions (and with them the weight split between the bearings),
the film temperatures (viscosities), the unbalance, gravity and the supply pressure.  For each run the table
gives the time of breakdown (or "none" when the run reaches 80 ms), where it happens, the smallest
film over the run, the largest eccentricities and the whirl frequency of the growing orbit.
Swift-Stieber cavitation is not run (see the table's last row).

Writes <out>/breakdown_sensitivity.md and .csv (default output/breakdown_sensitivity, git-ignored;
--results: the repository's results/).  About 5-10 minutes.
"""

from __future__ import annotations

import csv
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

import numpy as np  # noqa: E402

from frbcas import cli  # noqa: E402
from frbcas.convergence import breakdown_time, whirl_frequency  # noqa: E402
from frbcas.integrate import TransientError, simulate  # noqa: E402
from frbcas.steady import equilibrium  # noqa: E402
from frbcas.system import TurbochargerModel  # noqa: E402

RESULTS = "results"
DURATION = 0.08


def run_case(label, tc, *, sim_kw=None, model_kw=None, note=""):
    """One run; returns its table row."""
    t0 = time.time()
    sim_kw = dict(sim_kw or {})
    model = TurbochargerModel(tc, **(model_kw or {}))
    p = model.default_parameters(unbalance_scale=0.0, gravity=sim_kw.get("gravity"),
                                 supply_pressure=sim_kw.get("supply_pressure"))
    eq = equilibrium(model, p)
    o = dict(eq)
    fy = np.array([o[f"{b}_force_y_inner_N"] for b in model.bearing_names])
    g = tc.operation.gravity_mps2 if sim_kw.get("gravity") is None else sim_kw["gravity"]
    split = fy / fy.sum() if g > 0 else np.full(fy.size, np.nan)
    status = "none"
    try:
        sol = simulate(model, duration=DURATION, x0=eq.x, progress=False, **sim_kw)
    except TransientError as err:
        if err.reason != "film_breakdown" or err.solution is None:
            raise
        sol = err.solution
        status = "breakdown"
    names = model.bearing_names
    t_b = breakdown_time(sol, names) if status == "breakdown" else float("nan")
    where, hmin, eps = "", np.inf, {}
    for b in names:
        for f in ("inner", "outer"):
            h = sol[f"{b}_hmin_{f}_m"]
            e = sol[f"{b}_eps_{f}"]
            eps[f"{b}_{f}"] = float(np.max(e))
            if float(np.min(h)) < hmin:
                hmin, where = float(np.min(h)), f"{b} {f} film"
    sel = sol.t >= 0.002
    t_end = float(sol.t[-1])
    win = sel & (sol.t <= min(t_end, 0.012))
    whirl = {b: whirl_frequency(sol.t[win], sol[f"{b}_ring_x_m"][win], sol[f"{b}_ring_y_m"][win],
                                (sol[f"{b}_ring_x_m"][0], sol[f"{b}_ring_y_m"][0])) for b in names}
    row = dict(case=label, note=note, turbine_share=float(split[names.index("turbine")]) if "turbine" in names else float("nan"),
               breakdown_ms=1e3 * t_b, end_ms=1e3 * t_end, where=where, hmin_um=1e6 * hmin,
               **{f"eps_max_{k}": v for k, v in eps.items()}, **{f"whirl_hz_{b}": v for b, v in whirl.items()},
               wall_s=time.time() - t0)
    print(f"{label:45s} breakdown {row['breakdown_ms']:7.2f} ms  {where:22s} h_min {row['hmin_um']:.2f} um "
          f"(turbine share {100 * row['turbine_share']:.0f} %, {row['wall_s']:.0f} s)", flush=True)
    return row


def _main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_out(ap, "output/breakdown_sensitivity", results=RESULTS)
    cli.add_config(ap)
    args = ap.parse_args(argv)
    out = cli.resolve_out(args, RESULTS)
    out.mkdir(parents=True, exist_ok=True)
    tc = cli.load_config(args.config, thermal=args.thermal)
    cases = [
        ("baseline (Table 1 preset)", tc, {}, {}),
        ("turbine bearing 10 mm toward the centre (152 mm)", tc.with_bearing("turbine", position_m=0.152), {}, {}),
        ("compressor bearing 10 mm toward the centre (88 mm)", tc.with_bearing("compressor", position_m=0.088), {}, {}),
        ("films 20 K hotter (inner 140, outer 120 C)", tc.updated({"oil.inner_film_temperature_C": 140.0,
                                                                  "oil.outer_film_temperature_C": 120.0}), {}, {}),
        ("films 20 K cooler (inner 100, outer 80 C)", tc.updated({"oil.inner_film_temperature_C": 100.0,
                                                                 "oil.outer_film_temperature_C": 80.0}), {}, {}),
        ("no unbalance", tc, {"unbalance_scale": 0.0}, {}),
        ("unbalance x 10 (G25)", tc, {"unbalance_scale": 10.0}, {}),
        ("no gravity", tc, {"gravity": 0.0}, {}),
        ("supply pressure 2 bar", tc, {"supply_pressure": 2e5}, {}),
        ("supply pressure 5 bar", tc, {"supply_pressure": 5e5}, {}),
    ]
    rows = []
    for label, cfg, skw, mkw in cases:
        try:
            rows.append(run_case(label, cfg, sim_kw=skw, model_kw=mkw))
        except Exception as err:  # a variant that cannot run is reported in the table, not hidden
            print(f"{label}: failed: {type(err).__name__}: {err}", flush=True)
            rows.append(dict(case=label, note=f"failed: {type(err).__name__}: {err}"))
    keys = sorted({k for r in rows for k in r}, key=lambda k: (k != "case", k))
    with open(out / "breakdown_sensitivity.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    base = rows[0]
    lines = ["# Film breakdown of the default turbocharger at 110,000 rpm: sensitivity to modelled choices", "",
             "Generated by `python scripts/breakdown_sensitivity.py --results`.  Each row is its own run: the "
             "default turbocharger (preset `table1`, converged default grids) from its static equilibrium, "
             f"{1e3 * DURATION:.0f} ms with the breakdown stop (minimum film below 5 % of the clearance), one "
             "choice changed.  Breakdown time is interpolated to the first output where an eccentricity ratio "
             "reaches 0.95; whirl frequency is the rings' mean whirl (angle rate about the starting position) over "
             "2-12 ms.  The turbine share of the weight is the turbine journal's static film force over both (above "
             "100 %: the compressor bearing is pulled down).",
             "", "| case | turbine share of the weight | breakdown (ms) | change (ms) | where | smallest film (µm) | "
             "whirl compressor / turbine ring (Hz) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if "breakdown_ms" not in r:
            lines.append(f"| {r['case']} | – | – | – | {r.get('note', '')} | – | – |")
            continue
        bt = r["breakdown_ms"]
        d = bt - base["breakdown_ms"] if np.isfinite(bt) and np.isfinite(base.get("breakdown_ms", np.nan)) else np.nan
        share = f"{100 * r['turbine_share']:.0f} %" if np.isfinite(r["turbine_share"]) else "no weight"
        lines.append(f"| {r['case']} | {share} | "
                     + (f"{bt:.2f}" if np.isfinite(bt) else f"none in {r['end_ms']:.0f} ms") + " | "
                     + (f"{d:+.2f}" if np.isfinite(d) else "–") + f" | {r['where']} | {r['hmin_um']:.2f} | "
                     f"{r.get('whirl_hz_compressor', np.nan):.0f} / {r.get('whirl_hz_turbine', np.nan):.0f} |")
    lines.append("| Swift-Stieber cavitation | – | not run | – | the smoothed-complementarity DAE (pressures as "
                 "algebraic states) needed more than 5 min for 4 ms of simulated time at 32x9 (Guembel in the same "
                 "formulation: 6 s); the cavitation model's effect awaits a mass-conserving film | – | – |")
    moved = [r for r in rows[1:] if "breakdown_ms" in r]
    lines += ["", "What the runs show:", ""]
    none = [r["case"] for r in moved if not np.isfinite(r["breakdown_ms"])]
    if none:
        lines.append(f"* No breakdown within {1e3 * DURATION:.0f} ms: " + "; ".join(none) + ".")
    fin = [r for r in moved if np.isfinite(r["breakdown_ms"])]
    if fin and np.isfinite(base.get("breakdown_ms", np.nan)):
        fin.sort(key=lambda r: -abs(r["breakdown_ms"] - base["breakdown_ms"]))
        lines.append("* Largest shifts of the breakdown time: " + "; ".join(
            f"{r['case']} {r['breakdown_ms'] - base['breakdown_ms']:+.2f} ms" for r in fin[:4]) + ".")
        lines.append("* Smallest shifts: " + "; ".join(
            f"{r['case']} {r['breakdown_ms'] - base['breakdown_ms']:+.2f} ms" for r in fin[-3:]) + ".")
    (out / "breakdown_sensitivity.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'breakdown_sensitivity.md'} and .csv")
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
