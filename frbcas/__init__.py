"""frbcas: rotordynamics and lubrication of turbocharger rotors on floating ring bearings.

The package follows the chain geometry -> grid -> discretised residuals -> DAE -> solver ->
solution object.  SI units throughout; the one place that scales to dimensionless form for the
solvers is :mod:`frbcas.scaling`.
"""

__version__ = "0.2.0"

from .config import ConfigError, Turbocharger, load_preset  # noqa: E402
from .film import FilmGeometry, FilmModel  # noqa: E402
from .grid import FilmGrid, Groove, Holes, NoFeed  # noqa: E402
from .options import ModelOptions, OptionsError  # noqa: E402
from .plain import plain_bearing_characteristics  # noqa: E402

__all__ = [
    "__version__", "ConfigError", "Turbocharger", "load_preset", "FilmGeometry", "FilmModel",
    "FilmGrid", "Groove", "Holes", "NoFeed", "plain_bearing_characteristics", "ModelOptions", "OptionsError",
    "TurbochargerModel", "simulate", "equilibrium", "linearise",
]


def __getattr__(name):
    # the coupled model and its solvers are imported on first use
    if name == "TurbochargerModel":
        from .system import TurbochargerModel
        return TurbochargerModel
    if name == "simulate":
        from .integrate import simulate
        return simulate
    if name in ("equilibrium", "linearise"):
        from . import steady
        return getattr(steady, name)
    raise AttributeError(f"module 'frbcas' has no attribute {name!r}")
