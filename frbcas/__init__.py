"""frbcas: rotordynamics and lubrication of turbocharger rotors on floating ring bearings.

The package follows the chain geometry -> grid -> discretised residuals -> DAE -> solver ->
solution object.  SI units throughout; the one place that scales to dimensionless form for the
solvers is :mod:`frbcas.scaling`.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
