"""Using the C export: the model and its exact Jacobians for other solvers and languages.

frbcas builds the whole turbocharger -- rotor, rings, and the discretised Reynolds equations of
all four films -- as one symbolic CasADi expression.  :func:`frbcas.export.export_model` writes
that model out so that another integrator, an optimiser or a C/C++/Fortran code can use it
without Python:

* ``*.casadi`` -- every function serialised; ``casadi.Function.load`` reads them back in any
  CasADi (Python, MATLAB, C++);
* ``frbcas_model.c`` / ``frbcas_model.h`` -- C source of all functions (CasADi code generation),
  compiled to ``libfrbcas_model.so`` when a C compiler is found;
* ``*.mtx`` -- the sparsity pattern of every Jacobian (Matrix Market);
* ``manifest.json`` -- what every index means: name, SI unit and scale of each state, algebraic
  variable, parameter, output and residual row, and the exported evaluation point.

The model is the *implicit DAE* F(xdot, x, z, p, t) = 0 in scaled variables (lengths in units
of the smallest clearance, time tau = omega_ref t); here with ``formulation="algebraic"``: the
film pressures are algebraic variables z, so the Jacobians are sparse (the eliminated
formulation would differentiate a symbolic LDL^T solve of every film and give dense, much
larger code).  The exported point is the static equilibrium at 110,000 rpm.

What the example does and what to look at:

1. exports the Table 1 model on a coarse 12 x 5 grid per film into ``export/``;
2. loads ``frb_dae_residual.casadi`` and ``frb_dae_iteration_matrix.casadi`` back with
   ``casadi.Function.load`` and evaluates them at the exported point: the residual is ~0 there
   (the equilibrium, with xdot the consistent rates of the ring angles); the iteration matrix
   J = alpha dF/dxdot + dF/dx | dF/dz is what an implicit integrator (IDAS, a BDF or Radau code)
   factorises every step -- ``sparsity.png`` shows its pattern: the rotor block, the ring rows and
   the banded blocks of the four films' Reynolds equations;
3. when a C compiler is present (it says which), compiles the C code, loads the shared library
   with ``casadi.external`` and checks it against the serialised function, and runs the
   standalone C program ``checksum`` (generated header and library only, no Python) against the
   checksums recorded in the manifest.  Without a compiler the sources are still written and
   the example says so.

Run it with ``python examples/c_export.py``; output goes to ``$FRBCAS_EXAMPLE_OUT`` (default
``output/examples/c_export``).  ``scripts/export_jacobian.py`` is the command-line version.
"""

import json
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import casadi  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import frbcas  # noqa: E402
from frbcas import export  # noqa: E402
from frbcas.compile import CompileError  # noqa: E402

OUT = Path(os.environ.get("FRBCAS_EXAMPLE_OUT", "output/examples/c_export"))
OUT.mkdir(parents=True, exist_ok=True)
FOLDER = OUT / "export"

t0 = time.perf_counter()
tc = frbcas.load_preset("table1")
model = frbcas.TurbochargerModel(tc, grid=(12, 5), formulation="algebraic")
print(model.describe())

try:
    cc = export.find_compiler()
    print(f"C compiler found: {cc}; the C code is compiled")
except CompileError as err:
    cc = None
    print(f"no C compiler ({str(err).splitlines()[0]}): writing the sources only")
res = export.export_model(model, FOLDER, compile=cc is not None)
for name, size in res.sizes.items():
    print(f"  {name:34s} {size / 1e6:7.2f} MB")
manifest = json.loads((FOLDER / "manifest.json").read_text())
print(f"  {manifest['model']['n_x']} states, {manifest['model']['n_z']} algebraic (film pressures), "
      f"{manifest['model']['n_p']} parameters; first state: {manifest['states'][0]['name']} = "
      f"{manifest['states'][0]['description']} (SI = value x {manifest['states'][0]['scale']:g} "
      f"{manifest['states'][0]['unit']})")

# load the serialised functions back and evaluate them at the exported point
pt = res.point
F = casadi.Function.load(str(FOLDER / "frb_dae_residual.casadi"))
J = casadi.Function.load(str(FOLDER / "frb_dae_iteration_matrix.casadi"))
print(f"\nloaded {F.name()}: inputs {F.name_in()}, outputs {F.name_out()}")
r = np.asarray(F(pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t)).ravel()
Jm = J(pt.alpha, pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t)
sp = Jm.sparsity()
print(f"residual at the exported point (equilibrium): |F|_inf = {np.max(np.abs(r)):.2e} (scaled units)")
print(f"iteration matrix: {sp.size1()} x {sp.size2()}, {sp.nnz()} nonzeros "
      f"({100 * sp.nnz() / sp.numel():.1f} % dense), "
      f"condition number {np.linalg.cond(np.asarray(casadi.DM(Jm))):.2e}")

key = {"residual_inf": float(np.max(np.abs(r))), "n_x": manifest["model"]["n_x"], "n_z": manifest["model"]["n_z"],
       "jacobian_nnz": sp.nnz(), "compiled": cc is not None}
if cc is not None:
    # the compiled library through CasADi, against the serialised function
    lib = casadi.external("frb_dae_residual", str(res.library))
    r_c = np.asarray(lib(pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t)).ravel()
    # a perturbed state, where the residual is not zero
    x1 = pt.x * (1 + 1e-3)
    r1 = np.asarray(F(pt.xdot_consistent, x1, pt.z, pt.p, pt.t)).ravel()
    diff = float(np.max(np.abs(np.asarray(lib(pt.xdot_consistent, x1, pt.z, pt.p, pt.t)).ravel() - r1)))
    print(f"compiled library {res.library.name}: residual |F|_inf {np.max(np.abs(r_c)):.2e} at the point; at the "
          f"state x (1 + 1e-3) |F|_inf = {np.max(np.abs(r1)):.2e}, differing from the serialised function "
          f"by {diff:.1e}")
    # the standalone C program: only the generated header and library
    chk = export.run_checksum_program(FOLDER)
    ref = manifest["reference_checksums"]
    worst = max(abs(chk[k][1] - ref[k]["sum"]) / max(abs(ref[k]["sum_abs"]), 1e-300) for k in ref)
    print(f"C program 'checksum': {len(ref)} outputs, largest relative difference to Python {worst:.1e}")
    key.update(library_difference=diff, checksum_rel_difference=worst)
else:
    print("no C compiler: the library and the checksum program were not built "
          f"(compile {FOLDER}/frbcas_model.c yourself, e.g. cc -O1 -shared -fPIC)")

fig, ax = plt.subplots(figsize=(6.5, 6.5))
rows, cols = sp.get_triplet()
ax.plot(cols, rows, "s", ms=1.6, color="k")
ax.set_xlim(-0.5, sp.size2() - 0.5)
ax.set_ylim(sp.size1() - 0.5, -0.5)
ax.axvline(model.n_x - 0.5, color="tab:red", lw=0.8)
ax.axhline(model.n_x - 0.5, color="tab:red", lw=0.8)
ax.set_xlabel(f"column: states x (0-{model.n_x - 1}) | film pressures z")
ax.set_ylabel("row: ODE rows | Reynolds equations of the films")
ax.set_title(f"iteration matrix alpha dF/dxdot + dF/dx | dF/dz: {sp.nnz()} nonzeros", fontsize=9)
fig.tight_layout()
fig.savefig(OUT / "sparsity.png", dpi=100)
plt.close(fig)

print(f"wall time {time.perf_counter() - t0:.1f} s; export in {FOLDER}/, figure in {OUT}/")
print("key numbers:", json.dumps(key))
