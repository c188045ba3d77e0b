"""Published reference data shipped with the package (``frbcas/data/``), each file with its citation
in its header, read here so that the scripts and the tests compare against one copy.

* :func:`raimondi_boyd` -- Raimondi & Boyd (1958): the dimensionless performance table of the full
  journal bearing (``frbcas/data/raimondi_boyd_1958.csv``).

>>> from frbcas.reference import raimondi_boyd
>>> table = raimondi_boyd()
>>> sorted(table)
[0.25, 0.5, 1.0]
>>> table[1.0][0.6]          # S, attitude (deg), (R/c) f, Q/(RcNL), Qs/Q, P/pmax at L/D = 1, eps = 0.6
(0.121, 50.58, 3.22, 4.33, 0.68, 0.415)
"""

from __future__ import annotations

import csv
import io
from functools import lru_cache
from importlib import resources

__all__ = ["raimondi_boyd", "data_text", "RAIMONDI_BOYD_COLUMNS"]

#: the columns of each entry of :func:`raimondi_boyd`, in order
RAIMONDI_BOYD_COLUMNS = ("sommerfeld", "attitude_deg", "friction_variable", "flow_variable", "side_flow_ratio",
                         "pressure_ratio")


def data_text(name: str) -> str:
    """The text of the shipped data file ``frbcas/data/<name>`` (from the installed package, not the
    checkout)."""
    path = resources.files("frbcas").joinpath("data", name)
    if not path.is_file():
        raise FileNotFoundError(f"frbcas/data/{name} is not in the installed package")
    return path.read_text(encoding="utf-8")


@lru_cache(maxsize=None)
def _raimondi_boyd() -> tuple:
    rows = csv.DictReader(line for line in io.StringIO(data_text("raimondi_boyd_1958.csv")) if not line.startswith("#"))
    out: dict = {}
    for r in rows:
        out.setdefault(float(r["l_over_d"]), {})[float(r["eps"])] = tuple(float(r[c]) for c in RAIMONDI_BOYD_COLUMNS)
    return tuple((ld, tuple(sorted(pts.items()))) for ld, pts in out.items())


def raimondi_boyd() -> dict:
    """Raimondi & Boyd (1958), full journal bearing, Swift-Stieber boundary, inlet at h_max:
    ``{L/D: {eps: (S, attitude_deg, (R/c) f, Q/(RcNL), Qs/Q, P/pmax)}}`` for L/D = 1, 1/2, 1/4 and
    eps = 0.1, 0.2, 0.4, 0.6, 0.8, 0.9 (columns :data:`RAIMONDI_BOYD_COLUMNS`; the file's header
    cites the source and defines them).  A new dict on every call."""
    return {ld: dict(pts) for ld, pts in _raimondi_boyd()}
