"""Finite-difference grid of one oil film: nodes, control volumes, feed regions.

The film is unrolled on the rectangle theta in [0, 2 pi) (periodic) times z in [0, L].  Nodes are
vertex-centred on a tensor-product grid: angles theta_i (i < ``n_theta``) and axial stations z_j,
z = 0 and z = L lying on the two sides of the film, where the pressure is ambient (paper eqs. 8-9,
A_sid).  Every node owns the control volume between the mid-points to its neighbours, so the flux
(conservative) form of the Reynolds equation balances fluxes through faces shared by two nodes and
the discrete flow balance is exact.

Feed regions (A_in, paper eq. 8) are exact at any grid: their edges are grid lines.

* A circumferential **groove** of width w is a pressure boundary: the grid has node rows on both
  groove edges, held at the feed pressure, and the groove itself is not part of the film (no nodes,
  no faces across it, no shear in a deep groove).  Each land between a film side and a groove edge
  is meshed on its own.  ``Groove.depth_m`` (default ``inf``, a deep groove) gives the groove strip
  a Couette shear mu U / (h + depth) in the film integrals (:mod:`frbcas.film`); its pressure is the
  feed pressure either way.
* Round **holes** of diameter d are square pressure patches of the hole's true area, side
  a = d sqrt(pi) / 2, centred on the hole: grid lines at theta_h +- a / (2R) and z_c +- a/2, every
  node on or inside the patch at the feed pressure.  A square and a circle of equal area differ in
  logarithmic capacity (the effective radius of a pressure spot in a 2-D film, which sets the flow it
  feeds) by 4.6 % (0.5902 a against 0.5642 a; Polya & Szego 1951), and the flow depends on it only
  logarithmically.  The patch carries the feed pressure in the force integrals and no shear (a hole
  is deep).

Node counts.  ``n_theta`` is the number of angles.  Without holes they are equally spaced,
theta_i = 2 pi i / n_theta; with holes the ``n_theta`` intervals are shared among the patches and the
gaps between them in proportion to their length (at least one each), equally spaced within each.
``n_z`` sets the axial resolution: ``n_z - 1`` intervals across the film.  Without a feed they are
equal, z_j = L j / (n_z - 1); with a feed they are shared among the meshed segments (lands, hole
spans) in proportion to their length, at least one each; a groove takes none.

Where the film and its feed are symmetric about the mid-plane z = L/2, only the half z <= L/2 is
kept (``symmetric=True``): a node row on the mid-plane (odd ``n_z`` without a feed, always with
holes) keeps half its control volume and no flux crosses the plane; with a centred groove the kept
half ends at the groove edge.  Film integrals are then doubled.  This is exact for the films of this
package, whose walls stay parallel (no journal tilt in the film model), and halves the cost.

Node status: FREE (unknown pressure), AMBIENT (p = 0: the sides, and ``ambient_columns``), FEED
(p = p_feed).  ``ambient_columns`` holds whole node columns (grid-frame angles theta_i) at ambient
pressure: the inlet line of a plain bearing whose film starts at the maximum film thickness
(:func:`frbcas.plain.plain_bearing_characteristics`).

The unknowns are the free nodes, ordered with theta interleaved as 0, n-1, 1, n-2, ... and z
fastest.  With this ordering the periodic Reynolds matrix is banded (bandwidth about twice the
number of free nodes in a column), which the sparse LDL^T factorisation exploits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

FREE, AMBIENT, FEED = 0, 1, 2

MIN_N_THETA = 8
MIN_N_Z = 3

#: relative tolerance (of the film length or of 2 pi) for a node to lie on a grid line
_ON_LINE = 1e-9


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

    def validate(self, radius: float, length: float) -> None:
        return None

    def axial_regions(self, radius: float, length: float) -> list:
        """Feed spans along z/L: (lo, hi, kind) with kind 'groove' (a pressure boundary, not meshed)
        or 'patch' (meshed, with pressure patches in it)."""
        return []

    def patches(self, radius: float, length: float) -> list:
        """Pressure patches (theta_lo, theta_hi, zeta_lo, zeta_hi) in the grid frame (rad, z/L)."""
        return []


@dataclass(frozen=True)
class Groove:
    """Circumferential feed groove of axial ``width_m`` centred at ``position`` (fraction of L).

    ``depth_m``: groove depth below the land for the Couette shear in the groove strip; ``inf``
    (default) is a deep groove, which carries no shear.
    """

    width_m: float
    position: float = 0.5
    depth_m: float = math.inf

    def symmetric(self) -> bool:
        return abs(self.position - 0.5) < 1e-12

    def validate(self, radius: float, length: float) -> None:
        if not self.width_m > 0:
            raise ValueError(f"feed groove width_m must be > 0, got {self.width_m!r}")
        if not self.depth_m > 0:
            raise ValueError(f"feed groove depth_m must be > 0 (inf: a deep groove), got {self.depth_m!r}")
        _check_inside("groove", "width_m", self.width_m, self.position, length)

    def axial_regions(self, radius: float, length: float) -> list:
        w = self.width_m / length
        return [(self.position - 0.5 * w, self.position + 0.5 * w, "groove")]

    def patches(self, radius: float, length: float) -> list:
        return []


@dataclass(frozen=True)
class Holes:
    """Round feed holes of ``diameter_m`` at angles ``angles_deg`` (grid frame), axial ``position``.

    On the grid each hole is a square pressure patch of the hole's area (see the module docstring).
    """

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

    @property
    def patch_side_m(self) -> float:
        """Side of the square patch with the hole's area, d sqrt(pi) / 2."""
        return 0.5 * self.diameter_m * math.sqrt(math.pi)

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
        a = np.sort(np.mod(np.deg2rad(self.angles_deg), 2 * np.pi))
        gaps = np.diff(np.r_[a, a[0] + 2 * np.pi])
        if np.min(gaps) * radius <= self.patch_side_m:
            raise ValueError(f"feed holes overlap: angles_deg={self.angles_deg!r} put two holes of "
                             f"diameter_m={self.diameter_m!r} closer than their diameter")

    def axial_regions(self, radius: float, length: float) -> list:
        h = 0.5 * self.patch_side_m / length
        return [(self.position - h, self.position + h, "patch")]

    def patches(self, radius: float, length: float) -> list:
        dth = 0.5 * self.patch_side_m / radius
        h = 0.5 * self.patch_side_m / length
        return [(np.deg2rad(a) - dth, np.deg2rad(a) + dth, self.position - h, self.position + h)
                for a in self.angles_deg]


Feed = NoFeed | Groove | Holes


def _share(lengths: Sequence[float], n: int, what: str) -> list[int]:
    """Split ``n`` intervals among segments in proportion to their lengths, at least one each
    (largest remainder)."""
    lengths = np.asarray(lengths, float)
    if n < len(lengths):
        raise ValueError(f"grid {what}: {n} intervals cannot mesh {len(lengths)} segments (feed edges "
                         f"are grid lines); use at least {len(lengths)}")
    share = lengths / lengths.sum() * n
    k = np.maximum(1, np.floor(share).astype(int))
    while k.sum() > n:                     # the minimum of one took intervals from the long segments
        j = np.argmax(np.where(k > 1, k - share, -np.inf))
        k[j] -= 1
    rest = share - k
    for j in np.argsort(-rest)[: n - k.sum()]:
        k[j] += 1
    return [int(v) for v in k]


def _mesh_segments(breaks: Sequence[float], counts: Sequence[int]) -> np.ndarray:
    """Nodes on consecutive segments [breaks[s], breaks[s+1]] with counts[s] equal intervals each
    (the shared end nodes once)."""
    pts = [breaks[0]]
    for s, k in enumerate(counts):
        a, b = breaks[s], breaks[s + 1]
        pts += list(a + (b - a) * np.arange(1, k + 1) / k)
    return np.asarray(pts, float)


def _quadratic_weights(x: np.ndarray, a: float, b: float) -> np.ndarray:
    """Weights of the rule on [a, b] that integrates the quadratic through the nodes x exactly."""
    x = np.asarray(x, float)
    s = 0.5 * (x[-1] - x[0]) or 1.0
    c = 0.5 * (x[-1] + x[0])
    t = (x - c) / s
    k = np.arange(x.size)
    V = t[None, :] ** k[:, None]
    ta, tb = (a - c) / s, (b - c) / s
    mom = (tb ** (k + 1) - ta ** (k + 1)) / (k + 1)
    return np.linalg.solve(V, mom) * s


def axial_quadrature(zeta: np.ndarray, chain: np.ndarray) -> np.ndarray:
    """Composite quadrature weights along z (units of L) on the rows of every chain (a land, or
    lands joined by meshed feed spans): quadratic interpolation on consecutive pairs of intervals
    (Simpson's rule on equal spacing), the last interval of a chain with an odd count on the
    quadratic through its last three nodes, a one-interval chain by the trapezoid.  Exact for
    axial profiles up to quadratic -- the short-bearing pressure profile on a land is one -- where
    the control-volume (trapezoidal) sum errs by 1/N^2 with N intervals."""
    q = np.zeros(zeta.size)
    for c in np.unique(chain):
        idx = np.nonzero(chain == c)[0]
        z = zeta[idx]
        n = idx.size - 1
        if n <= 0:
            continue
        if n == 1:
            q[idx] += 0.5 * (z[1] - z[0])
            continue
        last = n if n % 2 == 0 else n - 1
        for s in range(0, last, 2):
            q[idx[s:s + 3]] += _quadratic_weights(z[s:s + 3], z[s], z[s + 2])
        if last < n:
            q[idx[n - 2:n + 1]] += _quadratic_weights(z[n - 2:n + 1], z[n - 1], z[n])
    return q


@dataclass(frozen=True)
class FilmGrid:
    """Nodes, control volumes and unknown numbering of one film grid.

    Parameters
    ----------
    n_theta, n_z:
        Angles around the circumference; axial resolution (``n_z - 1`` intervals across the film,
        see the module docstring).
    feed:
        The supply region (:class:`NoFeed`, :class:`Groove`, :class:`Holes`).
    radius_m, length_m:
        Nominal geometry used only to place the feed regions (the Reynolds functions take the
        geometry as symbolic inputs; feed regions are fixed in the normalised coordinates z/L and
        theta, so a variant with another length or radius scales them).
    symmetric:
        ``None`` (default) keeps the half domain when the feed is symmetric about the mid-plane,
        ``False`` always solves the full film, ``True`` demands the half domain.
    ambient_columns:
        Grid column indices i (0 <= i < n_theta: the axial lines at theta_i of the grid frame) whose
        nodes are all held at ambient pressure (status AMBIENT, p = 0 gauge), over the whole length;
        they override feed nodes.  Used for an oil inlet line along the bearing, e.g. Raimondi &
        Boyd's p = 0 at the maximum film thickness.

    Notes
    -----
    Arrays (kept rows only): ``theta`` (n_theta), ``theta_face`` (theta_{i+1/2}), ``dtheta_cv``
    (control-volume widths), ``dtheta_face`` (theta_{i+1} - theta_i); ``zeta`` (z/L of the rows),
    ``dz_cv`` (axial control-volume widths / L), ``qz`` (axial quadrature weights / L of the
    pressure integrals, :func:`axial_quadrature`); ``cv_area`` and ``land_area`` (n_theta x n_rows,
    in rad x (z/L) -- the whole control volume, and its part on the film lands outside feed patches).
    """

    n_theta: int
    n_z: int
    feed: Feed = field(default_factory=NoFeed)
    radius_m: float = 1.0
    length_m: float = 1.0
    symmetric: bool | None = None
    ambient_columns: tuple[int, ...] = ()

    def __post_init__(self):
        if isinstance(self.n_theta, bool) or int(self.n_theta) != self.n_theta or self.n_theta < MIN_N_THETA:
            raise ValueError(f"grid n_theta must be an integer >= {MIN_N_THETA}, got {self.n_theta!r}")
        if isinstance(self.n_z, bool) or int(self.n_z) != self.n_z or self.n_z < MIN_N_Z:
            raise ValueError(f"grid n_z must be an integer >= {MIN_N_Z} (both sides included), got {self.n_z!r}")
        if not self.radius_m > 0:
            raise ValueError(f"radius_m must be > 0, got {self.radius_m!r}")
        if not self.length_m > 0:
            raise ValueError(f"length_m must be > 0, got {self.length_m!r}")
        cols = tuple(self.ambient_columns)
        if not all(isinstance(i, (int, np.integer)) and not isinstance(i, bool) and 0 <= i < self.n_theta
                   for i in cols):
            raise ValueError(f"grid ambient_columns must be column indices in [0, n_theta={self.n_theta}), "
                             f"got {self.ambient_columns!r}")
        object.__setattr__(self, "ambient_columns", tuple(sorted(set(int(i) for i in cols))))
        self.feed.validate(self.radius_m, self.length_m)
        sym = self.feed.symmetric() if self.symmetric is None else bool(self.symmetric)
        if sym and not self.feed.symmetric():
            raise ValueError("grid symmetric=True needs a feed symmetric about the mid-plane (position 0.5)")
        object.__setattr__(self, "_half", sym)
        self._build()

    # ------------------------------------------------------------------ construction
    def _theta_nodes(self):
        nt = int(self.n_theta)
        patches = self.feed.patches(self.radius_m, self.length_m)
        if not patches:
            return 2 * np.pi * np.arange(nt) / nt
        # grid lines at the patch edges; patches and gaps meshed on their own
        edges = sorted(np.mod([e for (a, b, _, _) in patches for e in (a, b)], 2 * np.pi))
        breaks = np.r_[edges, edges[0] + 2 * np.pi]
        counts = _share(np.diff(breaks), nt, "n_theta")
        th = _mesh_segments(breaks, counts)[:-1]
        return np.sort(np.mod(th, 2 * np.pi))

    def _axial_rows(self):
        """(zeta of the kept rows, chain id of each row, mid-plane row or None)."""
        nz = int(self.n_z)
        regions = self.feed.axial_regions(self.radius_m, self.length_m)
        if not regions:
            zeta_full = np.linspace(0.0, 1.0, nz)
            if self._half:
                if nz % 2 == 1:
                    rows = np.arange((nz - 1) // 2 + 1)
                    return zeta_full[rows], np.zeros(rows.size, int), rows[-1]
                rows = np.arange(nz // 2)
                return zeta_full[rows], np.zeros(rows.size, int), None
            return zeta_full, np.zeros(nz, int), None
        top = 0.5 if self._half else 1.0
        breaks = [0.0]
        kinds = []
        for lo, hi, kind in sorted(regions):
            if self._half and kind == "patch" and hi > 0.5:
                hi = 0.5          # a centred patch: the kept half ends on the mid-plane
            breaks += [lo, hi]
            kinds += ["land", "groove" if kind == "groove" else "patch"]
            if self._half and hi >= 0.5 - _ON_LINE:
                break
        else:
            breaks.append(top)
            kinds.append("land")
        if self._half and kinds[-1] == "groove":
            breaks, kinds = breaks[:-1], kinds[:-1]   # the kept half ends at the groove edge
        breaks = np.asarray(breaks)
        seg_len = np.diff(breaks)
        meshed = [k != "groove" for k in kinds]
        n_int = nz - 1
        if self._half:
            n_int = (n_int + 1) // 2
        counts = iter(_share(seg_len[meshed], n_int, "n_z"))
        zeta, chain = [], []
        cid = 0
        for s, kind in enumerate(kinds):
            if kind == "groove":
                cid += 1
                continue
            k = next(counts)
            pts = breaks[s] + seg_len[s] * np.arange(k + 1) / k
            if zeta and abs(zeta[-1] - pts[0]) < _ON_LINE and chain[-1] == cid:
                pts = pts[1:]
            zeta += list(pts)
            chain += [cid] * len(pts)
        zeta = np.asarray(zeta)
        mid = None
        if self._half and abs(zeta[-1] - 0.5) < _ON_LINE:
            mid = zeta.size - 1
        return zeta, np.asarray(chain), mid

    def _build(self):
        nt = int(self.n_theta)
        theta = self._theta_nodes()
        th_next = np.r_[theta[1:], theta[0] + 2 * np.pi]
        dtheta_face = th_next - theta
        theta_face = theta + 0.5 * dtheta_face
        dtheta_cv = 0.5 * (dtheta_face + np.roll(dtheta_face, 1))
        zeta, chain, mid_row = self._axial_rows()
        nr = zeta.size
        # axial control volumes: half the distance to each neighbour in the same chain
        dz_cv = np.zeros(nr)
        same = chain[1:] == chain[:-1]
        gaps = np.diff(zeta)
        dz_cv[:-1] += np.where(same, 0.5 * gaps, 0.0)
        dz_cv[1:] += np.where(same, 0.5 * gaps, 0.0)
        if self._half and mid_row is None and not self.feed.axial_regions(self.radius_m, self.length_m):
            dz_cv[-1] += 0.5 - zeta[-1]   # even n_z, plain film: the last row's volume reaches the plane
        status = np.full((nt, nr), FREE, dtype=np.int8)
        for lo, hi, kind in self.feed.axial_regions(self.radius_m, self.length_m):
            if kind == "groove":
                on_edge = (np.abs(zeta - lo) < _ON_LINE) | (np.abs(zeta - hi) < _ON_LINE)
                status[:, on_edge] = FEED
        patches = self.feed.patches(self.radius_m, self.length_m)
        # land share of every control volume: the part outside the pressure patches
        th_lo = theta - 0.5 * np.roll(dtheta_face, 1)
        th_hi = theta + 0.5 * dtheta_face
        z_lo = zeta - np.where(np.r_[False, same], 0.5 * np.r_[0.0, gaps], 0.0)
        z_hi = z_lo + dz_cv
        cv_area = dtheta_cv[:, None] * dz_cv[None, :]
        covered = np.zeros((nt, nr))
        for (a, b, zl, zh) in patches:
            c = 0.5 * (a + b)
            d = np.angle(np.exp(1j * (theta - c)))         # periodic offset from the patch centre
            inside_t = np.abs(d) <= 0.5 * (b - a) + _ON_LINE
            inside_z = (zeta >= zl - _ON_LINE) & (zeta <= zh + _ON_LINE)
            status[np.ix_(inside_t, inside_z)] = FEED
            lo_t = np.maximum(d - (theta - th_lo), -0.5 * (b - a))
            hi_t = np.minimum(d + (th_hi - theta), 0.5 * (b - a))
            ot = np.maximum(hi_t - lo_t, 0.0)
            oz = np.maximum(np.minimum(z_hi, zh) - np.maximum(z_lo, zl), 0.0)
            covered += ot[:, None] * oz[None, :]
        land_area = np.maximum(cv_area - covered, 0.0)
        status[:, 0] = AMBIENT
        if not self._half:
            status[:, -1] = AMBIENT
        for c in self.ambient_columns:
            status[c, :] = AMBIENT
        # groove strips (kept part, fraction of L) for a finite groove depth
        strips = []
        for lo, hi, kind in self.feed.axial_regions(self.radius_m, self.length_m):
            if kind == "groove" and math.isfinite(self.feed.depth_m):
                w = (min(hi, 0.5) - lo) if self._half else (hi - lo)
                strips.append((w, self.feed.depth_m))
        # unknown numbering: theta interleaved 0, n-1, 1, n-2, ... ; z fastest
        order = np.empty(nt, dtype=int)
        order[0::2] = np.arange((nt + 1) // 2)
        order[1::2] = nt - 1 - np.arange(nt // 2)
        index = -np.ones((nt, nr), dtype=int)
        k = 0
        for i in order:
            for j in range(nr):
                if status[i, j] == FREE:
                    index[i, j] = k
                    k += 1
        # faces: theta faces (i,j)-(i+1,j) on every row; z faces (i,j)-(i,j+1) within a chain
        ti, tj = np.meshgrid(np.arange(nt), np.arange(nr), indexing="ij")
        th_faces = np.stack([ti.ravel(), tj.ravel(), ((ti + 1) % nt).ravel(), tj.ravel()], axis=1)
        jz = np.nonzero(same)[0]
        zi, zj = np.meshgrid(np.arange(nt), jz, indexing="ij")
        z_faces = np.stack([zi.ravel(), zj.ravel(), zi.ravel(), (zj + 1).ravel()], axis=1)
        qz = self._fold_quadrature(zeta, chain, mid_row)
        for name, val in dict(
            qz=qz, theta=theta, theta_face=theta_face, dtheta_cv=dtheta_cv, dtheta_face=dtheta_face,
            zeta=zeta, dz_cv=dz_cv, chain=chain, rows=np.arange(nr), status=status, index=index, n_free=k,
            theta_faces=th_faces, z_faces=z_faces, mid_row=mid_row, cv_area=cv_area, land_area=land_area,
            groove_strips=tuple(strips), sym_factor=2.0 if self._half else 1.0,
        ).items():
            object.__setattr__(self, name, val)

    def _fold_quadrature(self, zeta, chain, mid_row):
        """Axial quadrature weights of the kept rows: the rule of :func:`axial_quadrature` on the
        whole film, folded onto the kept half of a symmetric film (so that doubling the half-film
        sum gives the whole-film rule)."""
        if not self._half:
            return axial_quadrature(zeta, chain)
        n = zeta.size
        if mid_row is not None:
            zf = np.r_[zeta, 1.0 - zeta[-2::-1]]
            cf = np.r_[chain, chain[-2::-1]]
        elif self.feed.axial_regions(self.radius_m, self.length_m):      # ends at a groove edge
            zf = np.r_[zeta, 1.0 - zeta[::-1]]
            cf = np.r_[chain, chain.max() + 1 + (chain.max() - chain[::-1])]
        else:                                                            # plain film, even n_z
            zf = np.r_[zeta, 1.0 - zeta[::-1]]
            cf = np.r_[chain, chain[::-1]]
        qf = axial_quadrature(zf, cf)
        mirror = zf.size - 1 - np.arange(n)
        return np.where(mirror == np.arange(n), 0.5 * qf[:n], 0.5 * (qf[:n] + qf[mirror]))

    # ------------------------------------------------------------------ properties
    @property
    def half(self) -> bool:
        """True when only the half film z <= L/2 is solved."""
        return self._half

    @property
    def dtheta(self) -> float:
        """The angular spacing of a grid with equally spaced angles (no feed holes)."""
        if not np.allclose(self.dtheta_face, self.dtheta_face[0], rtol=1e-12, atol=0.0):
            raise ValueError("this grid's angles are not equally spaced (feed holes): use dtheta_cv / dtheta_face")
        return 2 * np.pi / self.n_theta

    @property
    def mean_dtheta(self) -> float:
        return 2 * np.pi / self.n_theta

    @property
    def mean_dzeta(self) -> float:
        """Mean axial spacing over the whole film, in units of the film length."""
        return 1.0 / (self.n_z - 1)

    @property
    def uniform(self) -> bool:
        """True for equally spaced angles and rows (a plain film)."""
        return not self.feed.axial_regions(self.radius_m, self.length_m)

    @property
    def n_rows(self) -> int:
        return int(self.zeta.size)

    @property
    def n_nodes(self) -> int:
        return self.n_theta * self.n_rows

    @property
    def land_fraction(self) -> float:
        """Share of the film area that is land (outside feed grooves and patches)."""
        return float(self.sym_factor * self.land_area.sum() / (2 * np.pi))

    def free_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """(i, j) of the free nodes in unknown order."""
        i, j = np.nonzero(self.index >= 0)
        k = self.index[i, j]
        o = np.argsort(k)
        return i[o], j[o]

    def nodes_with(self, status: int) -> tuple[np.ndarray, np.ndarray]:
        return np.nonzero(self.status == status)

    def full_field(self, field_kept: np.ndarray) -> np.ndarray:
        """Mirror a field on the kept rows to the whole film (n_theta x all rows)."""
        f = np.asarray(field_kept)
        if not self._half:
            return f
        if self.mid_row is not None:
            return np.concatenate([f, f[:, -2::-1]], axis=1)
        return np.concatenate([f, f[:, ::-1]], axis=1)

    def full_zeta(self) -> np.ndarray:
        """z/L of the rows of :meth:`full_field`."""
        if not self._half:
            return self.zeta
        if self.mid_row is not None:
            return np.r_[self.zeta, 1.0 - self.zeta[-2::-1]]
        return np.r_[self.zeta, 1.0 - self.zeta[::-1]]

    def describe(self) -> str:
        return (f"{self.n_theta}x{self.n_z} film grid ({'half' if self._half else 'full'} domain, "
                f"{self.n_rows} rows, {self.n_free} unknown pressures, {int((self.status == FEED).sum())} feed nodes)")


def feed_from_spec(kind: str, *, width_m: float | None = None, angles_deg: Sequence[float] | None = None,
                   count: int | None = None, diameter_m: float | None = None, position: float = 0.5,
                   depth_m: float | None = None) -> Feed:
    """Build a feed region from configuration words (``"none"``, ``"groove"``, ``"holes"``)."""
    if kind == "none":
        return NoFeed()
    if kind == "groove":
        if width_m is None:
            raise ValueError("feed 'groove' needs feed_width_m (> 0)")
        return Groove(float(width_m), float(position), math.inf if depth_m is None else float(depth_m))
    if kind == "holes":
        if diameter_m is None:
            raise ValueError("feed 'holes' needs a hole diameter (> 0)")
        if angles_deg is not None:
            return Holes(tuple(angles_deg), float(diameter_m), float(position))
        if count is None:
            raise ValueError("feed 'holes' needs feed_angles_deg or a hole count")
        return Holes.equally_spaced(int(count), float(diameter_m), float(position))
    raise ValueError(f"feed must be one of 'none', 'groove', 'holes', got {kind!r}")
