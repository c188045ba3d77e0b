"""Benchmark of the parameter study: steady working points per second, serial and on 2 workers.

    python scripts/bench_study.py [--points 40] [--grid 32x9] [--workers 2]

Both executors get the same points (a clearance x length sweep of the Table 1 turbocharger at
110,000 rpm, default film grid) and are timed after their models are built and warmed up (the
one-off build of the symbolic model and of its Newton and linearisation functions is reported
separately).  A point is the full steady working point: equilibrium, outputs and eigenvalues.
The last line is JSON: points_per_s_serial, points_per_s_parallel, parallel_efficiency
(= parallel rate / (workers x serial rate)).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time

from frbcas import study
from frbcas.config import load_preset


def bench_points(tc, n):
    k = max(2, int(math.ceil(math.sqrt(n))))
    pts = study.study_points(tc, ratio=["clearance", "length"], points=k, factorial=True, curve_speeds=())
    return pts[:n]


def main(argv=None):
    from frbcas import cli
    ap = cli.parser(__doc__)
    ap.add_argument("--points", type=cli.number(1, 10000, integer=True), default=40, help="study points timed")
    cli.add_workers(ap, default=2, help="local processes")
    cli.add_grid(ap, default=(32, 9))
    a = ap.parse_args(argv)
    if a.points < 2 or a.workers < 1:
        ap.error("--points must be >= 2 and --workers >= 1")
    grid = tuple(a.grid)
    tc = load_preset("table1")
    spec = study.ModelSpec(tc, grid=grid)
    pts = bench_points(tc, a.points)
    print(f"{len(pts)} steady points, grid {grid}, {os.cpu_count()} cores", file=sys.stderr)
    t = time.perf_counter()
    study.worker_init(spec)               # build + warm-up, as each pool worker does
    t_build = time.perf_counter() - t
    t = time.perf_counter()
    serial = [study.evaluate_point(spec, p) for p in pts]
    t_serial = time.perf_counter() - t
    t = time.perf_counter()
    pool = study.make_pool(spec, a.workers)
    t_pool_start = time.perf_counter() - t
    rows = []
    try:
        t = time.perf_counter()
        study.run_pool(spec, pts, study.PointOptions(), a.workers, rows.append, pool=pool)
        t_par = time.perf_counter() - t
    finally:
        pool.shutdown()
    key = study.row_key
    ok = sum(r["status"] == "ok" for r in serial)
    its = sum(r["newton_iterations"] for r in serial if r["status"] == "ok") / max(ok, 1)
    s_rate, p_rate = len(pts) / t_serial, len(pts) / t_par
    print(f"model build + warm-up {t_build:.2f} s; pool start (workers build their models) {t_pool_start:.2f} s",
          file=sys.stderr)
    print(f"serial:   {t_serial:.2f} s, {t_serial / len(pts) * 1e3:.1f} ms per point ({ok} ok, "
          f"{its:.1f} Newton iterations on average)", file=sys.stderr)
    print(f"parallel: {t_par:.2f} s on {a.workers} workers", file=sys.stderr)
    sr = sorted(serial, key=key)
    pr = sorted(rows, key=key)
    identical = all(study.format_cell(x[c]) == study.format_cell(y[c]) for x, y in zip(sr, pr) for c in x)
    print(f"serial and parallel rows identical: {identical}", file=sys.stderr)
    print(json.dumps({"points_per_s_serial": round(s_rate, 3), "points_per_s_parallel": round(p_rate, 3),
                      "parallel_efficiency": round(p_rate / (a.workers * s_rate), 3),
                      "seconds_per_point_serial": round(1 / s_rate, 4), "workers": a.workers, "points": len(pts),
                      "grid": list(grid), "rows_identical": identical}))


if __name__ == "__main__":
    main()
