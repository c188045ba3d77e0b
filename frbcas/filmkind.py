"""The interface every film kind offers the coupled model: inputs ``u``
(:data:`frbcas.reynolds.INPUTS`) -> outputs (:data:`frbcas.reynolds.OUTPUTS`), SI, the sign
conventions of :mod:`frbcas.film`.

Implemented by the FD film (:class:`frbcas.film.FilmModel`, eliminated Gumbel pressures; its
Swift-Stieber and JFO forms own unknowns beyond this interface: ``symbolic_residual`` and the
content states of :mod:`frbcas.jfo`), the short-bearing film (:class:`frbcas.short.ShortBearingFilm`)
and the film map (:class:`frbcas.filmmap.MapFilm`); ``tests/test_filmmap.py`` checks all three
against it.  :class:`frbcas.system.TurbochargerModel` reaches every eliminated film through
``symbolic_outputs`` (the SX form) and ``f_value_and_jacobian`` (the chain-rule Jacobian of
:mod:`frbcas.functions`); what still dispatches on the film kind by name is listed in README
("Film maps", what is left).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable


@runtime_checkable
class FilmKind(Protocol):
    """A film: geometry, reference speed, cavitation model and the u -> outputs functions."""

    geometry: object          #: :class:`frbcas.film.FilmGeometry`
    omega_ref: float          #: rad/s, the reference speed of the pressure scale
    cavitation: object        #: :class:`frbcas.cavitation.CavitationModel`

    def inputs(self, **kw):
        """The input vector ``u`` from keywords (names of INPUTS), the geometry as defaults."""

    def solve(self, u=None, **kw):
        """Steady outputs at ``u`` (a :class:`frbcas.film.FilmOutputs` with named outputs)."""

    def symbolic_outputs(self, u):
        """SX outputs for SX inputs: the film's part of the coupled model's right-hand side."""

    @property
    def f_value_and_jacobian(self):
        """Function u -> (outputs, d outputs / d u), exact."""

    def solve_load(self, load_x: float, load_y: float, **kw):
        """The position at which the film carries a given load."""

    def describe(self) -> str:
        """One line: the kind and its discretisation."""
