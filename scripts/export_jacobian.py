"""Export the symbolic turbocharger model, its exact Jacobians and C code for other solvers.

Writes into ``--out``: serialised CasADi functions (``*.casadi``), generated C source and header
(``frbcas_model.c/.h``) compiled to ``libfrbcas_model.so``, sparsity patterns (``*.mtx``), the
manifest (``manifest.json``: every index with name, SI unit and scale; the exported point;
versions), the evaluation point ``point.txt`` and the C program ``checksum`` that evaluates
residual and Jacobians there with the generated code only.  See :mod:`frbcas.export` and
the README section "Using the export from C and other tools".

    python scripts/export_jacobian.py [--config table1|FILE.toml] --out DIR [--grid 32x9]
        [--film fd|short] [--formulation algebraic|eliminated] [--speed-rpm RPM]
        [--opt-level 1] [--cc CC] [--no-compile]

The default formulation is ``algebraic``: its Jacobian is sparse and its C code 5x smaller than
that of the eliminated formulation, whose exact Jacobian differentiates the symbolic LDL^T solve
of every film.  ``--film short`` implies ``--formulation eliminated`` (no pressure unknowns).

Exit status: 0 success, 2 bad configuration or option, 3 C compiler missing or failing (every
other file is written), 4 no static equilibrium at the chosen speed.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from frbcas.compile import CompileError
from frbcas.config import ConfigError, Turbocharger, load_preset, preset_names
from frbcas.export import DEFAULT_CFLAGS, ExportError, export_model
from frbcas.steady import EquilibriumError
from frbcas.system import TurbochargerModel


def parse_grid(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"--grid {text!r}: expected NTHETAxNZ, e.g. 32x9")
    nt, nz = int(m.group(1)), int(m.group(2))
    if nt < 8 or nz < 3:
        raise argparse.ArgumentTypeError(f"--grid {text!r}: need n_theta >= 8 and n_z >= 3")
    return nt, nz


def load_config(spec: str) -> tuple[Turbocharger, dict]:
    """Preset name or TOML file -> (configuration, manifest record).  ConfigError names the key."""
    if spec in preset_names():
        return load_preset(spec), {"source": f"preset:{spec}"}
    path = Path(spec)
    if not path.is_file():
        raise ConfigError("", f"--config {spec!r}: neither a preset {preset_names()} nor an existing TOML file")
    try:
        tc = Turbocharger.from_toml(path)
    except ConfigError as err:
        raise ConfigError(err.key, f"{err.reason} (in {path})") from None
    return tc, {"source": str(path.resolve())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="table1", help="preset name or TOML file (default: table1)")
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--grid", type=parse_grid, default=TurbochargerModel.DEFAULT_GRID,
                    help="FD film grid NTHETAxNZ (default 32x9; ignored for --film short)")
    ap.add_argument("--film", choices=("fd", "short"), default="fd", help="film model (default fd)")
    ap.add_argument("--formulation", choices=("eliminated", "algebraic"), default=None,
                    help="film pressures as algebraic variables z (default: sparse Jacobian, 5.7 MB of C "
                         "at 32x9) or eliminated by the symbolic LDL solve (dense film Jacobians, 31 MB of C "
                         "at 32x9: use a coarse grid)")
    ap.add_argument("--speed-rpm", type=float, default=None,
                    help="shaft speed of the exported point (default: operation.speed_rpm of the configuration)")
    ap.add_argument("--opt-level", default=DEFAULT_CFLAGS[0][2:], choices=("0", "1", "2", "3", "s"),
                    help=f"C optimisation level of the shared library, -O<level> (default {DEFAULT_CFLAGS[0][2:]})")
    ap.add_argument("--cc", default=None, help="C compiler (default: $CC, else cc/gcc/clang on PATH)")
    ap.add_argument("--no-compile", action="store_true", help="write sources only; no library, no checksum program")
    args = ap.parse_args(argv)

    try:
        tc, cfg_record = load_config(args.config)
    except ConfigError as err:
        print(f"export_jacobian: bad configuration: {err}", file=sys.stderr)
        return 2
    try:
        t0 = time.perf_counter()
        formulation = args.formulation or ("eliminated" if args.film == "short" else "algebraic")
        model = TurbochargerModel(tc, film=args.film, grid=args.grid, formulation=formulation)
        t_build = time.perf_counter() - t0
        p = model.default_parameters(args.speed_rpm)
    except (ConfigError, ValueError) as err:
        print(f"export_jacobian: cannot build the model: {err}", file=sys.stderr)
        return 2
    cfg_record.update({"name": tc.name, "description": tc.description})
    print(f"model: {model.describe()} (built in {t_build:.2f} s)")
    try:
        res = export_model(model, args.out, p=p, compile=not args.no_compile, cc=args.cc, cflags=(f"-O{args.opt_level}",),
                           configuration=cfg_record)
    except CompileError as err:
        print(f"export_jacobian: {err}\n(all other files are in {args.out})", file=sys.stderr)
        return 3
    except EquilibriumError as err:
        print(f"export_jacobian: no static equilibrium for the exported point: {err}", file=sys.stderr)
        return 4
    except ExportError as err:
        print(f"export_jacobian: {err}", file=sys.stderr)
        return 2
    for k, v in res.timings.items():
        print(f"  {k:22s} {v:8.2f}")
    for k, v in res.sizes.items():
        print(f"  {k:34s} {v / 1e6:8.2f} MB")
    print(f"steady residual at the exported point: {res.point.steady_residual_inf:.3g} (inf norm, scaled units)")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
