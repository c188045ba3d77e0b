"""The default turbocharger with mass-conserving (JFO) cavitation against the Gümbel films.

1. The study's speed curve (as ``frbcas.study.working_point`` in steady mode: the equilibrium from
   the study's start state and its least stable eigenvalue) at ``--speeds`` for both cavitation models: ring speed ratio, inner
   eccentricity and minimum film, the oil the ring holes deliver to the inner film, stability.
2. The transient at ``--rpm`` from each model's equilibrium, up to ``--duration`` s or film
   breakdown: final-cycle ring speed ratio, journal orbit amplitude, dominant whirl frequency,
   minimum films, the breakdown time.

Writes ``speed_curve.csv`` and ``transient.json`` to ``--out`` (default ``output/jfo``; with
``--results`` to ``results/jfo``) and prints one JSON line per part.
"""

from __future__ import annotations

import csv
import json
import os
import time

from frbcas import cli
from frbcas.cavitation import JFO, TURBOCHARGER_JFO_SMOOTHING
from frbcas.integrate import TransientError, simulate
from frbcas.steady import EquilibriumError, equilibrium, linearise
from frbcas.study import start_state
from frbcas.system import TurbochargerModel



def models(tc, grid):
    gi, go = grid
    yield "gumbel", TurbochargerModel(tc, inner_grid=gi, outer_grid=go)
    yield "jfo", TurbochargerModel(tc, inner_grid=gi, outer_grid=go, cavitation=JFO(smoothing=TURBOCHARGER_JFO_SMOOTHING))


def speed_curve(tc, grid, speeds):
    """The steady working points of the study (frbcas.study.working_point: the equilibrium from
    the study's start state and the least stable eigenvalue of its linearisation), with the film
    outputs of the equilibrium."""
    rows = []
    for name, m in models(tc, grid):
        for rpm in speeds:
            t0 = time.perf_counter()
            p = m.default_parameters(rpm, unbalance_scale=0.0)
            r = {"cavitation": name, "speed_rpm": rpm}
            try:
                eq = equilibrium(m, p, x0=start_state(m, p))
            except EquilibriumError as err:
                r.update(status="no_equilibrium", reason=str(err)[:300])
            else:
                ev, whirl, zeta = linearise(m, eq).least_stable()
                r.update(status="ok", max_real_1s=float(ev.real), whirl_ratio=float(whirl),
                         damping_ratio=float(zeta), stable=float(ev.real < 0))
                o = dict(eq)
                for b in m.bearing_names:
                    for k in ("ring_speed_ratio", "flow_supply_inner_m3s", "hmin_inner_m", "eps_inner",
                              "hmin_outer_m", "eps_outer", "power_inner_W", "power_outer_W"):
                        r[f"{b}_{k}"] = o[f"{b}_{k}"]
            r["wall_s"] = time.perf_counter() - t0
            rows.append(r)
            print(json.dumps({k: r.get(k) for k in ("cavitation", "speed_rpm", "status", "stable", "whirl_ratio",
                                                     "compressor_ring_speed_ratio", "turbine_ring_speed_ratio",
                                                     "turbine_eps_inner", "turbine_flow_supply_inner_m3s",
                                                     "wall_s")}), flush=True)
    return rows


def transient(tc, grid, rpm, duration):
    out = {}
    for name, m in models(tc, grid):
        t0 = time.perf_counter()
        try:
            sol = simulate(m, speed_rpm=rpm, duration=duration)
            stop = None
        except TransientError as err:
            sol, stop = err.solution, str(err)
        s = sol.summary()
        out[name] = {"wall_s": time.perf_counter() - t0, "stop": stop, "simulated_time_s": s["simulated_time_s"],
                     "revolutions": s["revolutions"], "revs_per_wall_s": s["revs_per_wall_s"],
                     "solver_steps": s["solver_steps"], "bearings": s["bearings"]}
        print(json.dumps({name: out[name]}), flush=True)
    return out


def main(argv=None):
    ap = cli.parser(__doc__)
    cli.add_config(ap)
    cli.add_grid(ap)
    ap.add_argument("--speeds", default="20000,50000,80000,110000,130000,150000",
                    help="speeds of the speed curve, rpm, comma-separated (default 20000,...,150000)")
    ap.add_argument("--rpm", type=cli.number(0.0, 3e5, False), default=110000.0,
                    help="speed of the transient, rpm (default 110000)")
    ap.add_argument("--duration", type=cli.number(0.0, 10.0, False), default=0.02,
                    help="simulated time of the transient, s (default 0.02)")
    ap.add_argument("--skip", default="", help="comma-separated parts to skip: curve, transient (default none)")
    cli.add_out(ap, "output/jfo", results="results/jfo")
    args = ap.parse_args(argv)
    from frbcas.system import normalise_grid
    grid = normalise_grid(args.grid)
    out = str(cli.resolve_out(args, "results/jfo"))
    os.makedirs(out, exist_ok=True)
    tc = cli.load_config(args.config, thermal=args.thermal)
    skip = set(args.skip.split(",")) - {""}
    with open(os.path.join(out, "settings.json"), "w") as fh:
        json.dump({"config": args.config, "thermal": tc.thermal.model, "grid": [list(g) for g in grid],
                   "jfo_smoothing": TURBOCHARGER_JFO_SMOOTHING, "speeds_rpm": args.speeds, "transient_rpm": args.rpm,
                   "duration_s": args.duration}, fh, indent=1)
    if "curve" not in skip:
        rows = speed_curve(tc, grid, [float(s) for s in args.speeds.split(",")])
        keys = sorted({k for r in rows for k in r})
        with open(os.path.join(out, "speed_curve.csv"), "w", newline="") as fh:
            w = csv.DictWriter(fh, keys)
            w.writeheader()
            w.writerows(rows)
    if "transient" not in skip:
        res = transient(tc, grid, args.rpm, args.duration)
        with open(os.path.join(out, "transient.json"), "w") as fh:
            json.dump(res, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    raise SystemExit(cli.run(main))
