"""Regression reference of the isothermal model (thermal = "isothermal"), recorded with the code
before the thermal model (main at d633f86): ``PYTHONPATH=<that checkout> python
tests/data/make_isothermal_reference.py tests/data/isothermal_reference.npz``.  The Table 1
preset at 16x5 films: the equilibrium state and outputs, its eigenvalues, a 2-revolution IDAS run
(compiled=False) and a 1-revolution Newmark run (32 steps/rev).  tests/test_thermal.py checks that
the isothermal model reproduces it bit for bit."""
import sys, numpy as np
from frbcas.solvers import IDASSolver, NewmarkSolver
from frbcas.config import load_preset
from frbcas.system import TurbochargerModel
from frbcas.steady import equilibrium, linearise
from frbcas.integrate import simulate
import frbcas


def main():
    tc = load_preset("table1")
    if hasattr(tc, "thermal"):
        tc = tc.updated({"thermal": "isothermal"})
    m = TurbochargerModel(tc, grid=(16, 5))
    eq = equilibrium(m)
    ev = linearise(m, eq).eigenvalues
    a = simulate(m, solver=IDASSolver(compiled=False), revolutions=2)
    b = simulate(m, solver=NewmarkSolver(steps_per_rev=32), revolutions=1)
    np.savez(sys.argv[1], x=eq.x, y=np.array(list(dict(eq).values())), ev=np.sort_complex(ev), ya=a.y if hasattr(a,'y') else a["turbine_journal_x_m"], xa=a.x, xb=b.x)
    print(frbcas.__file__, len(dict(eq)))


if __name__ == "__main__":   # a script: importing it (pytest's doctest collection) runs nothing
    main()
