#!/usr/bin/env python
"""Clearance-ratio optimisation with Ipopt (frbcas.optimise): optimum, working characteristics,
active constraints and their prices.  Writes results/optimisation/<name>.json and <name>.png.

Examples::

    python scripts/optimise_clearance.py                       # defaults (grid 32x9, 50/80/110 krpm)
    python scripts/optimise_clearance.py --grid 24 7 --speeds 60000 110000 --weights 1 2
    python scripts/optimise_clearance.py --flow-max 1.5 --hmin-outer-frac none
    python scripts/optimise_clearance.py --design clearance_ratio inner_clearance --bounds inner_clearance 12e-6 25e-6
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from frbcas.optimise import (DEFAULT_SPEEDS_RPM, DESIGN_VARIABLES, L_PER_MIN, ClearanceOptimisation,
                             InfeasibleLimits, Limits, OptimisationError, result_json)

ROOT = Path(__file__).resolve().parents[1]


def _opt_float(s):
    return None if s.lower() == "none" else float(s)


def parse(argv=None):
    d = Limits()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="table1")
    ap.add_argument("--config", default=None, help="turbocharger TOML file (instead of --preset)")
    ap.add_argument("--grid", nargs="+", default=["32x9"], metavar="NTHETAxNZ",
                    help="film grid, e.g. 32x9 (or two numbers: 32 9)")
    ap.add_argument("--speeds", nargs="+", default=[",".join(str(v) for v in DEFAULT_SPEEDS_RPM)],
                    help="rpm, comma- or space-separated (e.g. 50000,80000,110000)")
    ap.add_argument("--weights", type=float, nargs="+", default=None, help="objective weight per speed")
    ap.add_argument("--hmin-abs", type=_opt_float, default=d.hmin_abs_m * 1e6, help="um, every film ('none' off)")
    ap.add_argument("--hmin-inner-frac", type=_opt_float, default=d.hmin_inner_frac, help="fraction of C_i ('none' off)")
    ap.add_argument("--hmin-outer-frac", type=_opt_float, default=d.hmin_outer_frac, help="fraction of C_o ('none' off)")
    ap.add_argument("--flow-max", type=_opt_float, default=d.flow_max_m3s / L_PER_MIN, help="L/min total supply limit")
    ap.add_argument("--flow-min", type=_opt_float, default=d.flow_min_m3s / L_PER_MIN, help="L/min total cooling limit")
    ap.add_argument("--ring-ratio-min", type=_opt_float, default=None)
    ap.add_argument("--ring-ratio-max", type=_opt_float, default=None)
    ap.add_argument("--design", nargs="+", default=["clearance_ratio"], choices=list(DESIGN_VARIABLES))
    ap.add_argument("--bounds", nargs=3, action="append", default=[], metavar=("NAME", "LOWER", "UPPER"),
                    help="bounds of a design variable (SI; repeatable)")
    ap.add_argument("--per-bearing", action="store_true", help="one design value per bearing")
    ap.add_argument("--start", type=float, nargs="+", default=None, help="start value(s) of the design variables")
    ap.add_argument("--sweep-points", type=int, default=25, help="plain-solver sweep points for the plot (0: none)")
    ap.add_argument("--name", default="clearance_ratio")
    ap.add_argument("--out", "--outdir", dest="outdir", default=str(ROOT / "results" / "optimisation"))
    return ap.parse_args(argv)


def _grid(words):
    try:
        vals = words[0].lower().split("x") if len(words) == 1 else words
        n_theta, n_z = (int(v) for v in vals)
        return n_theta, n_z
    except ValueError:
        raise SystemExit(f"error: --grid must look like 32x9 (n_theta x n_z), got {' '.join(words)!r}") from None


def main(argv=None):
    a = parse(argv)
    try:
        return _main(a)
    except ValueError as err:  # bad options or configuration: a clear message, exit 2
        print(f"error: {err}", file=sys.stderr)
        return 2


def _main(a):
    from frbcas.config import Turbocharger, load_preset
    limits = Limits(hmin_abs_m=None if a.hmin_abs is None else a.hmin_abs * 1e-6,
                    hmin_inner_frac=a.hmin_inner_frac, hmin_outer_frac=a.hmin_outer_frac,
                    flow_max_m3s=None if a.flow_max is None else a.flow_max * L_PER_MIN,
                    flow_min_m3s=None if a.flow_min is None else a.flow_min * L_PER_MIN,
                    ring_speed_ratio_min=a.ring_ratio_min, ring_speed_ratio_max=a.ring_ratio_max)
    design = {n: (None, None) for n in a.design}
    for n, lo, hi in a.bounds:
        if n not in design:
            raise SystemExit(f"--bounds {n}: not a chosen design variable ({', '.join(design)})")
        design[n] = (float(lo), float(hi))
    try:
        speeds = [float(v) for w in a.speeds for v in w.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--speeds must be numbers in rpm, got {' '.join(a.speeds)!r}") from None
    tc = Turbocharger.from_toml(a.config) if a.config else load_preset(a.preset)
    prob = ClearanceOptimisation(tc, speeds_rpm=speeds, weights=a.weights, limits=limits,
                                 design=design, per_bearing=a.per_bearing, grid=_grid(a.grid))
    start = None
    if a.start is not None:
        if len(a.start) != prob.n_d:
            raise SystemExit(f"--start needs {prob.n_d} values ({', '.join(prob.design_names)})")
        start = dict(zip(prob.design_names, a.start))
    out = Path(a.outdir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        res = prob.solve(start)
    except InfeasibleLimits as e:
        print(str(e))
        (out / f"{a.name}_infeasible.json").write_text(json.dumps(
            {"infeasible": True, "report": str(e), "violations": e.violations, "design": e.design}, indent=2))
        return 2
    except OptimisationError as e:
        print(f"optimisation failed: {e}")
        return 3
    print(prob.model_alg.describe())
    print(res.summary())
    print_points(prob, res)
    sweep = None
    if a.sweep_points > 0:
        j = 0
        lo, hi = prob.lbx_d[j], prob.ubx_d[j]
        vals = np.unique(np.r_[np.linspace(lo, hi, a.sweep_points), res.design[prob.design_names[j]]])
        sweep = prob.sweep(vals, prob.design_names[j])
        print(f"plain-solver sweep of {sweep['variable']} ({vals.size} values): best feasible {sweep['best']} "
              f"({sweep['seconds']:.1f} s)")
    extra = {}
    if sweep is not None:
        extra["sweep"] = {"variable": sweep["variable"], "values": sweep["values"], "objective_W": sweep["objective_W"],
                          "feasible": sweep["feasible"], "best": sweep["best"], "seconds": sweep["seconds"],
                          "constraints": [r["constraints"] for r in sweep["rows"]]}
    rec = result_json(res, prob, extra)
    (out / f"{a.name}.json").write_text(json.dumps(rec, indent=1))
    plot(prob, res, sweep, out / f"{a.name}.png")
    print(f"wrote {out / (a.name + '.json')} and {out / (a.name + '.png')}")
    return 0


def print_points(prob, res):
    bn = prob.model_alg.bearing_names
    print(f"{'speed rpm':>10s} {'friction W':>10s} {'flow L/min':>10s} " + " ".join(
        f"{b[:4] + ' ' + q:>14s}" for b in bn for q in ("hi um", "ho um", "ratio")))
    for rpm, pt in zip(prob.speeds_rpm, res.points):
        cells = []
        for b in bn:
            cells += [pt[f"{b}_hmin_inner_m"] * 1e6, pt[f"{b}_hmin_outer_m"] * 1e6, pt[f"{b}_ring_speed_ratio"]]
        print(f"{rpm:10.0f} {pt['friction_total_W']:10.2f} {pt['flow_total_m3s'] / L_PER_MIN:10.4f} "
              + " ".join(f"{c:14.4f}" for c in cells))


def plot(prob, res, sweep, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    bn = prob.model_alg.bearing_names
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    name = prob.design_names[0]
    xopt = res.design[name]
    if sweep is not None:
        v = sweep["values"]
        ok = sweep["feasible"]
        a = ax[0, 0]
        a.plot(v, sweep["objective_W"], "k-", label="plain solver sweep")
        a.plot(v[~ok], np.asarray(sweep["objective_W"])[~ok], "rx", label="infeasible")
        a.axvline(xopt, color="C0", ls="--", label=f"Ipopt optimum {xopt:.4f}")
        a.set_xlabel(name)
        a.set_ylabel("weighted friction power (W)")
        a.legend(fontsize=8)
        a.set_title("objective")
        # worst relative margin of each constraint family across speeds
        a = ax[0, 1]
        fam = {}
        for i, r in enumerate(sweep["rows"]):
            for c in r["constraints"]:
                key = c["name"].split("@")[0]
                if "_film_valid" in key:
                    continue
                m = c["margin"] / (c["limit"] if c["limit"] else 1.0)
                fam.setdefault(key, np.full(len(v), np.inf))
                fam[key][i] = min(fam[key][i], m)
        for key, m in fam.items():
            a.plot(v, m, label=key)
        a.axhline(0, color="k", lw=0.8)
        a.axvline(xopt, color="C0", ls="--")
        a.set_ylim(-1, 3)
        a.set_xlabel(name)
        a.set_ylabel("relative margin (margin / limit), worst speed")
        a.legend(fontsize=6)
        a.set_title("constraints (>= 0 is feasible)")
    # working characteristics at the optimum
    sp = prob.speeds_rpm / 1e3
    a = ax[1, 0]
    for b in bn:
        for f, ls in (("inner", "-"), ("outer", "--")):
            a.plot(sp, [pt[f"{b}_hmin_{f}_m"] * 1e6 for pt in res.points], ls, marker="o", label=f"{b} {f} h_min")
    for c in res.constraints:
        if c["quantity"].endswith("_m") and "_film_valid" not in c["name"] and c["active"]:
            a.plot(c["speed_rpm"] / 1e3, c["limit"] * 1e6, "r*", ms=12, label=f"active: {c['name']}")
    a.set_xlabel("speed (krpm)")
    a.set_ylabel("minimum film thickness (um)")
    a.legend(fontsize=6)
    a.set_title(f"at the optimum ({name} = {xopt:.4f})")
    a = ax[1, 1]
    a.plot(sp, [pt["friction_total_W"] for pt in res.points], "k-o", label="friction (W)")
    a.set_xlabel("speed (krpm)")
    a.set_ylabel("friction power (W)")
    a2 = a.twinx()
    for b in bn:
        a2.plot(sp, [pt[f"{b}_ring_speed_ratio"] for pt in res.points], "--s", label=f"{b} ring speed ratio")
    a2.plot(sp, [pt["flow_total_m3s"] / L_PER_MIN / 10 for pt in res.points], ":^", label="total flow / 10 (L/min)")
    a2.set_ylabel("ring speed ratio, flow/10 (L/min)")
    a.legend(loc="upper left", fontsize=7)
    a2.legend(loc="lower right", fontsize=7)
    act = "; ".join(f"{c['name']}: {c['price']:.3g} W/{c['price_unit']}" for c in res.active) or "none"
    fig.suptitle(f"{prob.tc.name}: optimum {', '.join(f'{k}={v:.4g}' for k, v in res.design.items())}, "
                 f"friction {res.objective_W:.1f} W\nactive (price): {act}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
