"""The paper's parameter study: working characteristics against speed (Figure 5) and against the
design ratios D_o/D_i, L_o/L_i, C_o/C_i (Figure 6), with the comparison against the paper.

    python scripts/parameter_study.py                        # full default study, all cores
    python scripts/parameter_study.py --ratio clearance --points 9 --workers 2
    python scripts/parameter_study.py --mode transient --revolutions 150
    python scripts/parameter_study.py --scheduler tcp://head:8786 --factorial --points 5

Writes into --out (default results/study/): ``study_<mode>.csv`` (one tidy row per design point
and speed; resumable: rerunning skips the points already in it), ``figure5_<mode>.png``,
``figure6_<mode>.png``, ``summary_<mode>.csv``; and the comparison with the paper
(``results/paper_comparison.md`` for the default --out, else ``<out>/paper_comparison.md``) from
the steady CSV and, when present, the transient one.  Held fixed when a ratio changes: journal
diameter, ring bore, inner clearance, inner film length (see :mod:`frbcas.study`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from frbcas import study
from frbcas.config import Turbocharger, load_preset

DEFAULT_OUT = Path("results/study")


def _speeds(text):
    if text.strip().lower() == "none":
        return ()
    if ":" in text:   # start:stop:step
        a, b, s = (float(v) for v in text.split(":"))
        if not s > 0 or not b >= a:
            raise argparse.ArgumentTypeError(f"speeds {text!r}: expected start:stop:step with step > 0, stop >= start")
        n = int(round((b - a) / s)) + 1
        return tuple(a + k * s for k in range(n))
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"speeds {text!r}: expected rpm values 'a,b,c', 'start:stop:step' or 'none'")
    if any(not v > 0 for v in vals):
        raise argparse.ArgumentTypeError(f"speeds {text!r}: every speed must be > 0 rpm")
    return vals


def _grid(text):
    try:
        a, b = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"grid {text!r}: expected N_THETAxN_Z, e.g. 32x9")
    return a, b


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ratio", default="all", choices=("clearance", "length", "diameter", "all", "none"),
                    help="ratio swept one at a time around the configuration (default all three)")
    ap.add_argument("--speeds", type=_speeds, default=(study.WORKING_SPEED_RPM,),
                    help="speeds (rpm) of the ratio sweeps: 'a,b,c' or 'start:stop:step' (default 110000)")
    ap.add_argument("--curve-speeds", type=_speeds, default=study.DEFAULT_CURVE_SPEEDS_RPM,
                    help="speeds (rpm) of the speed curve of the configured design, Figure 5 "
                         "(default 20000:160000:10000; 'none' to skip)")
    ap.add_argument("--points", type=int, default=7, help="values per ratio range (plus the configured value)")
    ap.add_argument("--factorial", action="store_true", help="full factorial of the selected ratios")
    ap.add_argument("--mode", default="steady", choices=study.MODES)
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: all cores; 1 = serial)")
    ap.add_argument("--scheduler", default=None, help="address of a Dask distributed scheduler (tcp://host:port)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--preset", default="table1")
    ap.add_argument("--config", type=Path, default=None, help="TOML configuration instead of --preset")
    ap.add_argument("--film", default="fd", choices=("fd", "short"))
    ap.add_argument("--grid", type=_grid, default=(32, 9), help="film grid N_THETAxN_Z (default 32x9)")
    ap.add_argument("--revolutions", type=float, default=150.0, help="transient length (shaft revolutions)")
    ap.add_argument("--average-fraction", type=float, default=0.5, help="final fraction averaged (transient)")
    ap.add_argument("--retry-failed", action="store_true", help="recompute points whose row has a failure status")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--comparison", type=Path, default=None, help="path of the comparison with the paper")
    args = ap.parse_args(argv)
    if args.points < 2:
        ap.error(f"--points {args.points}: allowed an integer >= 2")
    if args.workers is not None and args.workers < 1:
        ap.error(f"--workers {args.workers}: allowed an integer >= 1")
    if not args.revolutions > 0:
        ap.error(f"--revolutions {args.revolutions}: allowed > 0")
    if not 0 < args.average_fraction <= 1:
        ap.error(f"--average-fraction {args.average_fraction}: allowed (0, 1]")
    return args


def figures_and_comparison(out: Path, tc, mode, speeds, comparison: Path | None):
    """Figures of ``mode`` and the comparison from whatever CSVs ``out`` holds."""
    base = study.design_ratios(tc)
    rows = study.read_csv(out / f"study_{mode}.csv")
    written = [study.plot_speed_curves(rows, base, out / f"figure5_{mode}.png", mode=mode)]
    speed = study.WORKING_SPEED_RPM if study.WORKING_SPEED_RPM in speeds or not speeds else speeds[0]
    if any(r["speed_rpm"] == speed for r in rows):
        written.append(study.plot_ratio_curves(rows, base, out / f"figure6_{mode}.png", speed_rpm=speed, mode=mode))
        study.write_summary(rows, base, out / f"summary_{mode}.csv", speed_rpm=speed, mode=mode)
        written.append(out / f"summary_{mode}.csv")
    steady_csv, trans_csv = out / "study_steady.csv", out / "study_transient.csv"
    if comparison is not None and steady_csv.exists():
        srows = study.read_csv(steady_csv)
        trows = study.read_csv(trans_csv) if trans_csv.exists() else None
        comparison.parent.mkdir(parents=True, exist_ok=True)
        src = ", ".join(str(p) for p in (steady_csv, trans_csv) if p.exists())
        comparison.write_text(study.comparison_markdown(srows, base, trows, speed_rpm=speed, source=src))
        written.append(comparison)
    return [w for w in written if w is not None]


def main(argv=None):
    args = parse_args(argv)
    try:
        if args.config is not None and not Path(args.config).is_file():
            raise ValueError(f"--config: no such file {str(args.config)!r}")
        tc = Turbocharger.from_toml(args.config) if args.config else load_preset(args.preset)
        spec = study.ModelSpec(tc, film=args.film, grid=args.grid)
        study.cached_model(spec)  # builds (and so validates) the model once, before any worker starts
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    points = study.study_points(tc, ratio=args.ratio, speeds=args.speeds, points=args.points,
                                curve_speeds=args.curve_speeds, factorial=args.factorial, mode=args.mode)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / f"study_{args.mode}.csv"
    options = study.PointOptions(revolutions=args.revolutions, average_fraction=args.average_fraction)
    where = (f"Dask scheduler {args.scheduler}" if args.scheduler else
             "serial" if args.workers == 1 else f"{args.workers or 'all'} local processes")
    print(f"{len(points)} points ({args.mode}), {where}, CSV {csv_path}", file=sys.stderr)
    res = study.run_study(spec, points, csv_path, workers=args.workers, scheduler=args.scheduler, options=options,
                          progress=not args.no_progress, retry_failed=args.retry_failed)
    print(f"computed {res.computed}, skipped {res.skipped} already in the CSV, {len(res.failures)} failed, "
          f"{res.wall_time_s:.1f} s", file=sys.stderr)
    for r in res.failures:
        print(f"  D {r['diameter_ratio']:.4g} L {r['length_ratio']:.4g} C {r['clearance_ratio']:.4g} "
              f"{r['speed_rpm']:.0f} rpm: {r['status']}: {r['reason'][:160]}", file=sys.stderr)
    comparison = args.comparison
    if comparison is None:
        comparison = Path("results/paper_comparison.md") if out == DEFAULT_OUT else out / "paper_comparison.md"
    for p in figures_and_comparison(out, tc, args.mode, args.speeds, comparison):
        print(f"wrote {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
