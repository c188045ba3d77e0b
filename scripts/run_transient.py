#!/usr/bin/env python
"""Transient of a turbocharger on floating ring bearings (default: the Table 1 turbocharger at
110,000 rpm).  Writes timeseries.csv, summary.json and the figures (orbits = the paper's Figure 4,
histories, spectrum with labelled synchronous/sub-synchronous peaks, waterfall for a run-up)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time


def parse_grid(s):
    try:
        a, b = s.lower().split("x")
        return int(a), int(b)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--grid must look like 32x9 (n_theta x n_z), got {s!r}") from None


def parse_runup(s):
    try:
        a, b, c = (float(v) for v in s.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--runup must be START:END:SECONDS (rpm, rpm, s), got {s!r}") from None
    return a, b, c


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--config", help="turbocharger TOML file or preset name (default: the Table 1 preset)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--speed", type=float, help="constant speed, rpm (default: the config's)")
    g.add_argument("--runup", type=parse_runup, help="START:END:SECONDS, rpm, rpm, s")
    ap.add_argument("--duration", type=float, default=None, help="simulated time, s (default 0.08, or the run-up time)")
    ap.add_argument("--grid", type=parse_grid, default=None, help="FD film grid NTHETAxNZ (default 32x9)")
    ap.add_argument("--film", choices=("fd", "short"), default="fd")
    ap.add_argument("--integrator", choices=("idas", "newmark"), default="idas")
    ap.add_argument("--rtol", type=float, default=1e-5)
    ap.add_argument("--out", default="output/transient",
                    help="data folder: timeseries.csv, summary.json, figures (default output/transient, git-ignored)")
    ap.add_argument("--figures", default=None,
                    help="second folder for the figures and summary.json (default: results/transient for the "
                         "default job, which the repository keeps; none for any other run)")
    ap.add_argument("--compiled", choices=("auto", "yes", "no", "full"), default="auto",
                    help="compile the model's right-hand side to C (auto: when a compiler exists; full: the "
                         "Jacobian too)")
    ap.add_argument("--points-per-rev", type=int, default=16,
                    help="output points per shaft revolution, following the speed through a run-up (default 16)")
    ap.add_argument("--resume", metavar="DIR",
                    help="continue the stored run in DIR (run.h5, after Ctrl-C, a crash or a solver failure) to its "
                         "requested end, with its own settings; results go to DIR")
    ap.add_argument("--verbose", action="store_true", help="let IDAS print its messages and statistics")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    resume = args.resume
    if resume is not None:
        # the stored run's own options (saved when it started); only progress/verbosity are taken from now
        try:
            with open(os.path.join(resume, "run_args.json")) as fh:
                stored = json.load(fh)
        except (OSError, ValueError) as err:
            print(f"error: --resume: {resume!r} holds no readable run_args.json ({err})", file=sys.stderr)
            return 2
        for k, v in stored.items():
            if k not in ("no_progress", "verbose", "resume"):
                setattr(args, k, tuple(v) if isinstance(v, list) else v)
        args.config = os.path.join(resume, "config.toml")
        args.out = resume
    if args.points_per_rev < 4:
        print(f"error: --points-per-rev must be >= 4, got {args.points_per_rev}", file=sys.stderr)
        return 2
    default_job = all(getattr(args, k) is None for k in ("config", "speed", "runup", "duration", "grid")) and \
        args.film == "fd" and args.integrator == "idas" and args.rtol == 1e-5
    figures = args.figures if args.figures is not None else ("results/transient" if default_job else None)

    from frbcas.config import ConfigError, Turbocharger, load_preset, preset_names
    from frbcas.integrate import TransientError, simulate
    from frbcas.plots import transient_figures
    from frbcas.system import TurbochargerModel

    try:
        if args.config is None:
            tc = load_preset("table1")
        elif args.config in preset_names():
            tc = load_preset(args.config)
        else:
            if not os.path.isfile(args.config):
                raise ValueError(f"--config: no such file or preset {args.config!r} (presets: {', '.join(preset_names())})")
            tc = Turbocharger.from_toml(args.config)
        t0 = time.perf_counter()
        model = TurbochargerModel(tc, film=args.film, grid=args.grid)
    except (ConfigError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.film == "short":
        print("note: short-bearing theory is meant for L/D <~ 0.25; these films have L/D = "
              + ", ".join(f"{f.geometry.length_m / (2 * f.geometry.radius_m):.2f}" for f in model.films[:2]))
    build_s = time.perf_counter() - t0
    print(model.describe(), f"(built in {build_s:.1f} s)")
    if resume is None and args.out:
        # what --resume needs: the options and the configuration as run
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "run_args.json"), "w") as fh:
            json.dump({k: v for k, v in vars(args).items() if k not in ("resume",)}, fh, indent=1)
        tc.to_toml(os.path.join(args.out, "config.toml"))
    duration = args.duration if args.duration is not None else (args.runup[2] if args.runup else 0.08)
    compiled = {"auto": "auto", "yes": True, "no": False, "full": "full"}[args.compiled]
    try:
        sol = simulate(model, speed_rpm=args.speed, runup=args.runup, duration=duration,
                       integrator=args.integrator, rtol=args.rtol, atol=args.rtol,
                       progress=not args.no_progress, out_dir=args.out, compiled=compiled,
                       outputs_per_rev=args.points_per_rev, resume=resume, verbose=args.verbose)
        code = 0
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except TransientError as err:
        print(f"stopped: {err}", file=sys.stderr)
        sol = err.solution
        code = 130 if err.reason == "interrupted" else 2
    s = sol.summary()
    s["build_s"] = build_s
    if args.runup is None:
        # linear stability of the static equilibrium at this speed (exact Jacobian, pressures eliminated)
        from frbcas.steady import EquilibriumError, equilibrium, linearise
        try:
            lin = linearise(model, equilibrium(model, model.default_parameters(args.speed, unbalance_scale=0.0)))
            s["linearised_modes"] = [{"whirl_ratio": w, "damping_ratio": z, "real_1s": re, "imag_rad_s": im}
                                     for w, z, re, im in lin.table()[:8]]
            print("linearised at the equilibrium (least stable first): "
                  + ", ".join(f"{w:.3f}x (zeta {z:+.3f})" for w, z, _, _ in lin.table()[:4]))
        except EquilibriumError as err:
            s["linearised_modes"] = f"no equilibrium: {err}"
    for folder in dict.fromkeys([f for f in (args.out, figures) if f]):
        transient_figures(sol, folder, runup=args.runup is not None)
        with open(os.path.join(folder, "summary.json"), "w") as fh:
            json.dump(s, fh, indent=2, default=str)
    print(f"{sol.revolutions:.0f} revolutions in {sol.wall_time:.1f} s wall "
          f"({s['revs_per_wall_s'] or 0:.1f} rev/s, {sol.solver_steps} steps); results in {args.out}/")
    for b, e in s["bearings"].items():
        doms = ", ".join(f"{d['shaft_multiple']:.3f}x" for d in e["dominant_frequencies"]
                         if d["shaft_multiple"] is not None) or "none"
        print(f"  {b}: ring speed ratio {e['ring_speed_ratio_mean']:.3f}, eps_inner max {e['eps_inner_max']:.3f}, "
              f"eps_outer max {e['eps_outer_max']:.3f}, journal peaks {doms}")
    return code


if __name__ == "__main__":
    sys.exit(main())
