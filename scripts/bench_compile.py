#!/usr/bin/env python
"""Compile cost of the model's functions: gcc's wall time against the size of the C code
(instructions, :func:`frbcas.compile.code_size`) at -O1 and -O2, on the functions that
``compiled="auto"`` decides about (right-hand side, time-series outputs, exact Jacobian;
:meth:`frbcas.functions.ModelFunctions.code_functions`) for a few model sizes: the Jeffcott and
Table 1 rotors on short-bearing films, Table 1 on FD films in the SX form (the banded LDL^T in the
graph) at small grids, and the loop form of the default grids.

Every function is compiled into a fresh temporary folder (nothing from the cache), one gcc at a
time (the machine's other jobs are reported as the load average).  Fits t = c (n / 1e4)^k per
optimisation level (least squares in log-log) and prints the fit, its largest relative residual and the
data points; ``--results`` writes them to ``results/compile_cost.json`` (the data behind
:data:`frbcas.compile.COMPILE_COST`).  Last line: one JSON object.
"""

from __future__ import annotations

import json
import os
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

from frbcas import cli  # noqa: E402

RESULTS = "results/compile_cost.json"


def fit(points):
    """Least-squares power law t = c (n / 1e4)^k in log-log (the compile time grows faster than
    the size at -O2: 5.7k -> 36k instructions took gcc 2.8 -> 38 s), and the largest relative
    residual.  Returns (c, k, residual)."""
    import numpy as np
    n = np.array([p["instructions"] for p in points], float)
    t = np.array([p["compile_s"] for p in points], float)
    A = np.column_stack([np.ones_like(n), np.log(n / 1e4)])
    (lc, k), *_ = np.linalg.lstsq(A, np.log(t), rcond=None)
    rel = np.abs(np.exp(lc) * (n / 1e4) ** k - t) / t
    return float(np.exp(lc)), float(k), float(rel.max())


def _models(which):
    from frbcas.config import load_preset
    from frbcas.system import TurbochargerModel
    out = []
    if "short" in which:
        out.append(("jeffcott short films", lambda: TurbochargerModel(load_preset("jeffcott"), film="short")))
        out.append(("table1 short films", lambda: TurbochargerModel(load_preset("table1"), film="short")))
    if "sx" in which:
        for g in ((12, 5), (16, 5), (24, 6)):
            def build(g=g):
                return TurbochargerModel(load_preset("table1"), grid=g, film_form="sx")
            out.append((f"table1 FD {g[0]}x{g[1]} SX form", build))
    if "loop" in which:
        out.append(("table1 FD default grids, loop form", lambda: TurbochargerModel(load_preset("table1"))))
    return out


def _main(argv=None):
    ap = cli.parser(__doc__)
    ap.add_argument("--models", default="short,sx,loop",
                    help="comma-separated: short (Jeffcott and Table 1 short films), sx (FD 12x5, 16x5, 24x6 SX form), "
                         "loop (FD default grids, loop form)")
    ap.add_argument("--max-instructions", type=cli.number(1, 10_000_000, integer=True), default=400_000,
                    help="skip functions larger than this (instructions), allowed [1, 1e7]")
    ap.add_argument("--levels", default="-O1,-O2", help="optimisation levels to measure, comma-separated")
    ap.add_argument("--results", action="store_true", help=f"write the data points and the fit to {RESULTS}")
    ap.add_argument("--refit", action="store_true", help=f"only fit the data points already in {RESULTS} again (default: measure)")
    args = ap.parse_args(argv)
    if args.refit:
        with open(RESULTS) as fh:
            rec = json.load(fh)
        rec["fit"] = {}
        for lev in ("-O1", "-O2"):
            pts = [p for p in rec["points"] if p["level"] == lev]
            c, k, r = fit(pts)
            rec["fit"][lev] = {"c_s": c, "k": k, "max_relative_residual": r, "points": len(pts)}
            print(f"{lev}: t = {c:.2f} s x (instructions / 1e4)^{k:.2f} (largest residual {100 * r:.0f}% over "
                  f"{len(pts)} points)")
        with open(RESULTS, "w") as fh:
            json.dump(rec, fh, indent=1)
        print(json.dumps({"fit": rec["fit"], "n_points": len(rec["points"])}))
        return cli.EXIT_OK
    which = set(args.models.split(","))
    bad = which - {"short", "sx", "loop"}
    if bad:
        raise cli.UsageError("--models", f"unknown {sorted(bad)}; allowed short, sx, loop")
    levels = args.levels.split(",")
    if set(levels) - {"-O1", "-O2"}:
        raise cli.UsageError("--levels", f"allowed -O1, -O2, got {args.levels!r}")
    from frbcas.compile import code_size, compile_functions
    points = []
    print(f"load average at start: {os.getloadavg()}")
    for label, build in _models(which):
        model = build()
        fns = model.functions
        for role, (f, _) in fns.code_functions(jacobian=True).items():
            n = code_size(f)
            if n > args.max_instructions:
                print(f"  {label} {role} ({f.name()}): {n:,} instructions, skipped (--max-instructions)")
                continue
            for lev in levels:
                with tempfile.TemporaryDirectory() as d:
                    t0 = time.perf_counter()
                    cf = compile_functions([(f, (lev, "-fPIC", "-shared"))], directory=d, jobs=1)[0]
                    total = time.perf_counter() - t0
                size = os.path.getsize(cf.path) if cf.path.exists() else None
                p = {"model": label, "role": role, "function": f.name(), "form": "MX" if f.is_a("MXFunction") else "SX",
                     "instructions": n, "level": lev, "compile_s": round(cf.compile_s, 3),
                     "codegen_s": round(cf.codegen_s, 3), "total_s": round(total, 3), "load": os.getloadavg()[0]}
                points.append(p)
                print(f"  {label:<38} {role:<9} {n:>9,} instr. {lev}: gcc {cf.compile_s:6.2f} s, "
                      f"codegen {cf.codegen_s:5.2f} s (load {p['load']:.1f})", flush=True)
    fits = {}
    for lev in levels:
        pts = [p for p in points if p["level"] == lev]
        if len(pts) >= 2:
            c, k, r = fit(pts)
            fits[lev] = {"c_s": c, "k": k, "max_relative_residual": r, "points": len(pts)}
            print(f"{lev}: t = {c:.2f} s x (instructions / 1e4)^{k:.2f} (largest residual {100 * r:.0f}% over "
                  f"{len(pts)} points)")
    if args.results:
        with open(RESULTS, "w") as fh:
            json.dump({"note": "gcc wall time against CasADi instructions (scripts/bench_compile.py); one gcc at a time "
                               "on a shared 2-core machine (load average at each point); fit t = c (n / 1e4)^k in "
                               "log-log", "fit": fits, "points": points}, fh, indent=1)
        print(f"written {RESULTS}")
    print(json.dumps({"fit": fits, "n_points": len(points)}))
    return cli.EXIT_OK


def main(argv=None) -> int:
    return cli.run(_main, argv)


if __name__ == "__main__":
    sys.exit(main())
