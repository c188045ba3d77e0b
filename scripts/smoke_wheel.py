#!/usr/bin/env python
"""Smoke test of the package as a user installs it: build the wheel, install it into a fresh
virtual environment outside the checkout, and run there, with the checkout out of reach:

1. every module of the installed package imports (a module or subpackage missing from the wheel
   fails here), and every module file comes from the virtual environment, not the checkout;
2. the shipped data: both presets load, the Raimondi-Boyd table reads;
3. the default job on a coarse grid (``scripts/run_transient.py``, copied out of the checkout so
   that it cannot import the checkout's ``frbcas``): a short transient of the Table 1 turbocharger;
4. one parameter-study point (``frbcas.study.evaluate_point``) and one export of the symbolic model
   and its Jacobian (``scripts/export_jacobian.py`` without C code).

``.ci/run`` runs it after the tests.  The virtual environment installs the dependencies from the
package index (pip's cache makes a second run fast).  Exit status 0 when every step passes; the
first failing step's output is printed and the status is 1.

    python scripts/smoke_wheel.py [--keep DIR]
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHECK = textwrap.dedent(r'''
    import importlib, json, pkgutil, sys
    from pathlib import Path
    import frbcas
    root = Path(frbcas.__file__).resolve().parent
    venv = Path(sys.prefix).resolve()
    assert venv in root.parents, f"frbcas imported from {root}, not from the virtual environment {venv}"
    names = sorted(m.name for m in pkgutil.walk_packages(frbcas.__path__, "frbcas."))
    for name in names:
        mod = importlib.import_module(name)
        f = Path(mod.__file__).resolve()
        assert venv in f.parents, f"{name} imported from {f}"
    for sub in ("frbcas.study", "frbcas.optimise"):
        assert sub in names, f"{sub} missing from the installed package"
    from frbcas.config import load_preset
    from frbcas.reference import raimondi_boyd
    assert [load_preset(p).name for p in ("table1", "jeffcott")] == ["table1", "jeffcott"]
    assert sorted(raimondi_boyd()) == [0.25, 0.5, 1.0]
    from frbcas import study
    tc = load_preset("table1")
    row = study.evaluate_point(study.ModelSpec(tc, grid=(16, 5)),
                               study.StudyPoint(mode="steady", diameter_ratio=1.6, length_ratio=1.3, clearance_ratio=2.4,
                                                speed_rpm=90e3, supply_pressure_Pa=3e5, unbalance_scale=0.0))
    assert row["status"] == "ok", row
    print(json.dumps({"modules": len(names), "version": frbcas.__version__,
                      "study_point_ratio": row.get("compressor_ring_speed_ratio")}))
''')


def _run(cmd, cwd, env, what):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        print(f"smoke: {what} failed (exit {r.returncode}, {dt:.1f} s): {' '.join(map(str, cmd))}")
        print(r.stdout[-4000:])
        print(r.stderr[-4000:])
        raise SystemExit(1)
    print(f"smoke: {what}: ok ({dt:.1f} s)")
    return r.stdout


def main(argv=None):
    from frbcas import cli     # the driver's options and exit codes (the smoke itself imports the wheel's frbcas)
    ap = cli.parser(__doc__)
    ap.add_argument("--keep", type=Path, default=None, metavar="DIR",
                    help="work in DIR and keep it, outside the checkout (default: a temporary folder, removed)")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="frbcas-smoke-")) if args.keep is None else args.keep.resolve()
    work.mkdir(parents=True, exist_ok=True)
    if ROOT in work.parents or work == ROOT:
        raise SystemExit(f"smoke: --keep {work} must be outside the checkout {ROOT}")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    env["FRBCAS_CACHE"] = str(work / "cache")
    try:
        wheels = work / "wheel"
        _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
              str(ROOT)], work, env, "build the wheel")
        wheel = sorted(wheels.glob("frbcas-*.whl"))[-1]
        venv = work / "venv"
        _run([sys.executable, "-m", "venv", str(venv)], work, env, "create a virtual environment")
        py = venv / "bin" / "python"
        _run([str(py), "-m", "pip", "install", "-q", str(wheel)], work, env, f"install {wheel.name}")
        # the scripts, copied out of the checkout: they must find frbcas in the environment
        shutil.copytree(ROOT / "scripts", work / "scripts", dirs_exist_ok=True)
        out = _run([str(py), "-c", CHECK], work, env, "import every module, the data, one study point")
        print("smoke:", out.strip().splitlines()[-1])
        job = work / "job"
        _run([str(py), "scripts/run_transient.py", "--grid", "16x5", "--duration", "0.002", "--out", str(job),
              "--no-progress"], work, env, "the default job on a coarse grid")
        for f in ("summary.json", "timeseries.csv"):
            if not (job / f).is_file():
                print(f"smoke: the default job wrote no {f}")
                raise SystemExit(1)
        _run([str(py), "scripts/export_jacobian.py", "--grid", "16x5", "--no-compile", "--out", str(work / "export")],
             work, env, "export the model and its Jacobian")
        print(f"smoke: passed in {work}")
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
