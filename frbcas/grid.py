"""Finite-difference grid of one oil film: nodes, control volumes, feed regions.

The film is unrolled on the rectangle theta in [0, 2 pi) (periodic) times z in [0, L].  Nodes are
vertex-centred: ``n_theta`` equally spaced angles theta_i = 2 pi i / n_theta and ``n_z`` axial
stations z_j = L j / (n_z - 1), j = 0 and j = n_z - 1 lying on the two sides of the film, where the
pressure is ambient (paper eqs. 8-9, A_sid).  Every node owns the control volume between the
mid-points to its neighbours, so the flux (conservative) form of the Reynolds equation balances
fluxes through faces shared by two nodes and the discrete flow balance is exact.

Where the film and its feed are symmetric about the mid-plane z = L/2, only the half z <= L/2 is
kept (``symmetric=True``): a node on the mid-plane (odd ``n_z``) keeps half its control volume and
no flux crosses the plane.  Film integrals are then doubled.  This is exact for the films of this
package, whose walls stay parallel (no journal tilt in the film model), and halves the cost.

Feed regions hold the supply pressure (A_in): a circumferential groove (all nodes whose axial
position lies inside the groove) or round holes (nodes inside each hole's circle on the unrolled
surface).  A region narrower than the grid spacing takes the nearest node (row), so a feed is never
lost on a coarse grid.  Node status: FREE (unknown pressure), AMBIENT (p = 0), FEED (p = p_feed).

The unknowns are the free nodes, ordered with theta interleaved as 0, n-1, 1, n-2, ... and z
fastest.  With this ordering the periodic Reynolds matrix is banded (bandwidth about twice the
number of free nodes in a column), which the sparse LDL^T factorisation exploits.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

FREE, AMBIENT, FEED = 0, 1, 2

MIN_N_THETA = 8
MIN_N_Z = 3


def _check_inside(kind: str, size_name: str, size: float, position: float, length: float) -> None:
    """Raise unless a feed region of axial ``size`` centred at ``position`` (fraction of L) lies
    strictly inside the film (0, L)."""
    lo = position * length - 0.5 * size
    hi = position * length + 0.5 * size
    if lo <= 0.0 or hi >= length:
        raise ValueError(
            f"feed region outside the film: {kind} with {size_name}={size!r} at position {position!r} "
            f"(fraction of L) spans [{lo:.4g}, {hi:.4g}] m, must lie inside (0, L={length:.4g} m)")


@dataclass(frozen=True)
class NoFeed:
    """A film with no supply region (a plain bearing with ambient sides only)."""

    def symmetric(self) -> bool:
        return True

    def mask(self, theta: np.ndarray, zeta: np.ndarray, radius: float, length: float) -> np.ndarray:
        return np.zeros((theta.size, zeta.size), dtype=bool)

    def validate(self, radius: float, length: float) -> None:
        return None


@dataclass(frozen=True)
class Groove:
    """Circumferential feed groove of axial ``width_m`` centred at ``position`` (fraction of L)."""

    width_m: float
    position: float = 0.5

    def symmetric(self) -> bool:
        return abs(self.position - 0.5) < 1e-12

    def validate(self, radius: float, length: float) -> None:
        if not self.width_m > 0:
            raise ValueError(f"feed groove width_m must be > 0, got {self.width_m!r}")
        _check_inside("groove", "width_m", self.width_m, self.position, length)

    def mask(self, theta: np.ndarray, zeta: np.ndarray, radius: float, length: float) -> np.ndarray:
        z = zeta * length
        zc = self.position * length
        rows = np.abs(z - zc) <= 0.5 * self.width_m + 1e-12 * length
        if not rows.any():
            rows[np.argmin(np.abs(z - zc))] = True
        return np.broadcast_to(rows[None, :], (theta.size, zeta.size)).copy()


@dataclass(frozen=True)
class Holes:
    """Round feed holes of ``diameter_m`` at angles ``angles_deg`` (grid frame), axial ``position``."""

    angles_deg: tuple[float, ...]
    diameter_m: float
    position: float = 0.5

    def __post_init__(self):
        object.__setattr__(self, "angles_deg", tuple(float(a) for a in self.angles_deg))

    @classmethod
    def equally_spaced(cls, count: int, diameter_m: float, position: float = 0.5, first_deg: float = 0.0):
        if int(count) < 1:
            raise ValueError(f"feed hole count must be >= 1, got {count!r}")
        return cls(tuple(first_deg + 360.0 * k / int(count) for k in range(int(count))), diameter_m, position)

    def symmetric(self) -> bool:
        return abs(self.position - 0.5) < 1e-12

    def validate(self, radius: float, length: float) -> None:
        if not self.diameter_m > 0:
            raise ValueError(f"feed hole diameter_m must be > 0, got {self.diameter_m!r}")
        if len(self.angles_deg) == 0:
            raise ValueError("feed holes: angles_deg must name at least one hole")
        _check_inside("holes", "diameter_m", self.diameter_m, self.position, length)
        if self.diameter_m >= 2 * np.pi * radius / len(self.angles_deg):
            raise ValueError(
                f"feed holes overlap: diameter_m={self.diameter_m!r} must be < the hole pitch "
                f"2 pi R / n = {2 * np.pi * radius / len(self.angles_deg):.4g} m"
            )

    def mask(self, theta: np.ndarray, zeta: np.ndarray, radius: float, length: float) -> np.ndarray:
        m = np.zeros((theta.size, zeta.size), dtype=bool)
        z = zeta * length
        zc = self.position * length
        for a in self.angles_deg:
            dth = np.angle(np.exp(1j * (theta - np.deg2rad(a))))  # periodic distance
            d2 = (radius * dth)[:, None] ** 2 + (z - zc)[None, :] ** 2
            inside = d2 <= (0.5 * self.diameter_m) ** 2 * (1 + 1e-9)
            if not inside.any():
                inside = d2 == d2.min()
            m |= inside
        return m


Feed = NoFeed | Groove | Holes


@dataclass(frozen=True)
class FilmGrid:
    """Nodes, control volumes and unknown numbering of one film grid.

    Parameters
    ----------
    n_theta, n_z:
        Nodes around the circumference and across the full axial length (both sides included).
    feed:
        The supply region (:class:`NoFeed`, :class:`Groove`, :class:`Holes`).
    radius_m, length_m:
        Nominal geometry used only to place the feed nodes (the Reynolds functions take the
        geometry as symbolic inputs; feed regions are fixed in the normalised coordinate z/L).
    symmetric:
        ``None`` (default) keeps the half domain when the feed is symmetric about the mid-plane,
        ``False`` always solves the full film, ``True`` demands the half domain.
    ambient_columns:
        Grid column indices i (0 <= i < n_theta, i.e. the axial lines at theta_i = 2 pi i /
        n_theta of the grid frame) whose nodes are all held at ambient pressure (status AMBIENT,
        p = 0 gauge), over the whole length; they override feed nodes.  Used for an oil inlet line
        along the bearing, e.g. Raimondi & Boyd's p = 0 at the maximum film thickness.
    """

    n_theta: int
    n_z: int
    feed: Feed = field(default_factory=NoFeed)
    radius_m: float = 1.0
    length_m: float = 1.0
    symmetric: bool | None = None
    ambient_columns: tuple[int, ...] = ()

    def __post_init__(self):
        if int(self.n_theta) != self.n_theta or self.n_theta < MIN_N_THETA:
            raise ValueError(f"grid n_theta must be an integer >= {MIN_N_THETA}, got {self.n_theta!r}")
        if int(self.n_z) != self.n_z or self.n_z < MIN_N_Z:
            raise ValueError(f"grid n_z must be an integer >= {MIN_N_Z} (both sides included), got {self.n_z!r}")
        if not self.radius_m > 0:
            raise ValueError(f"radius_m must be > 0, got {self.radius_m!r}")
        if not self.length_m > 0:
            raise ValueError(f"length_m must be > 0, got {self.length_m!r}")
        self.feed.validate(self.radius_m, self.length_m)
        cols = tuple(self.ambient_columns)
        if not all(isinstance(i, (int, np.integer)) and 0 <= i < self.n_theta for i in cols):
            raise ValueError(f"grid ambient_columns must be column indices in [0, n_theta={self.n_theta}), "
                             f"got {self.ambient_columns!r}")
        object.__setattr__(self, "ambient_columns", tuple(sorted(set(int(i) for i in cols))))
        sym = self.feed.symmetric() if self.symmetric is None else bool(self.symmetric)
        if sym and not self.feed.symmetric():
            raise ValueError("grid symmetric=True needs a feed symmetric about the mid-plane (position 0.5)")
        object.__setattr__(self, "_half", sym)
        self._build()

    # ------------------------------------------------------------------ construction
    def _build(self):
        nt, nz = int(self.n_theta), int(self.n_z)
        theta = 2 * np.pi * np.arange(nt) / nt
        zeta_full = np.linspace(0.0, 1.0, nz)  # z / L
        if self._half:
            if nz % 2 == 1:
                rows = np.arange((nz - 1) // 2 + 1)
                mid_row = rows[-1]  # on the plane: half control volume
            else:
                rows = np.arange(nz // 2)
                mid_row = None
        else:
            rows = np.arange(nz)
            mid_row = None
        zeta = zeta_full[rows]
        # axial control-volume weight of each kept row (in units of dZ = 1/(n_z-1))
        wz = np.ones(rows.size)
        wz[0] = 0.5
        if not self._half:
            wz[-1] = 0.5
        if mid_row is not None:
            wz[-1] = 0.5
        status = np.full((nt, rows.size), FREE, dtype=np.int8)
        feed_mask = self.feed.mask(theta, zeta_full, self.radius_m, self.length_m)[:, rows]
        status[feed_mask] = FEED
        status[list(self.ambient_columns), :] = AMBIENT
        status[:, 0] = AMBIENT
        if not self._half:
            status[:, -1] = AMBIENT
        # unknown numbering: theta interleaved 0, n-1, 1, n-2, ... ; z fastest
        order = np.empty(nt, dtype=int)
        order[0::2] = np.arange((nt + 1) // 2)
        order[1::2] = nt - 1 - np.arange(nt // 2)
        index = -np.ones((nt, rows.size), dtype=int)
        k = 0
        for i in order:
            for j in range(rows.size):
                if status[i, j] == FREE:
                    index[i, j] = k
                    k += 1
        # faces: theta faces (i,j)-(i+1,j) with axial weight; z faces (i,j)-(i,j+1)
        ti, tj = np.meshgrid(np.arange(nt), np.arange(rows.size), indexing="ij")
        th_faces = np.stack([ti.ravel(), tj.ravel(), ((ti + 1) % nt).ravel(), tj.ravel()], axis=1)
        zi, zj = np.meshgrid(np.arange(nt), np.arange(rows.size - 1), indexing="ij")
        z_faces = np.stack([zi.ravel(), zj.ravel(), zi.ravel(), (zj + 1).ravel()], axis=1)
        # a face between two fixed-pressure nodes carries no unknown; keep all (flows use them)
        for name, val in dict(
            theta=theta, zeta=zeta, rows=rows, wz=wz, status=status, index=index, n_free=k,
            theta_faces=th_faces, z_faces=z_faces, mid_row=mid_row,
            sym_factor=2.0 if self._half else 1.0,
        ).items():
            object.__setattr__(self, name, val)

    # ------------------------------------------------------------------ properties
    @property
    def half(self) -> bool:
        """True when only the half film z <= L/2 is solved."""
        return self._half

    @property
    def dtheta(self) -> float:
        return 2 * np.pi / self.n_theta

    @property
    def dZ(self) -> float:
        """Axial spacing in units of the film length."""
        return 1.0 / (self.n_z - 1)

    @property
    def n_rows(self) -> int:
        return int(self.rows.size)

    @property
    def n_nodes(self) -> int:
        return self.n_theta * self.n_rows

    def free_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """(i, j) of the free nodes in unknown order."""
        i, j = np.nonzero(self.index >= 0)
        k = self.index[i, j]
        o = np.argsort(k)
        return i[o], j[o]

    def nodes_with(self, status: int) -> tuple[np.ndarray, np.ndarray]:
        return np.nonzero(self.status == status)

    def full_field(self, field_kept: np.ndarray) -> np.ndarray:
        """Mirror a field on the kept rows to the whole film (n_theta x n_z)."""
        f = np.asarray(field_kept)
        if not self._half:
            return f
        if self.mid_row is not None:
            return np.concatenate([f, f[:, -2::-1]], axis=1)
        return np.concatenate([f, f[:, ::-1]], axis=1)

    def describe(self) -> str:
        return (f"{self.n_theta}x{self.n_z} film grid ({'half' if self._half else 'full'} domain, "
                f"{self.n_free} unknown pressures, {int((self.status == FEED).sum())} feed nodes)")


def feed_from_spec(kind: str, *, width_m: float | None = None, angles_deg: Sequence[float] | None = None,
                   count: int | None = None, diameter_m: float | None = None, position: float = 0.5) -> Feed:
    """Build a feed region from configuration words (``"none"``, ``"groove"``, ``"holes"``)."""
    if kind == "none":
        return NoFeed()
    if kind == "groove":
        if width_m is None:
            raise ValueError("feed 'groove' needs feed_width_m (> 0)")
        return Groove(float(width_m), float(position))
    if kind == "holes":
        if diameter_m is None:
            raise ValueError("feed 'holes' needs a hole diameter (> 0)")
        if angles_deg is not None:
            return Holes(tuple(angles_deg), float(diameter_m), float(position))
        if count is None:
            raise ValueError("feed 'holes' needs feed_angles_deg or a hole count")
        return Holes.equally_spaced(int(count), float(diameter_m), float(position))
    raise ValueError(f"feed must be one of 'none', 'groove', 'holes', got {kind!r}")
