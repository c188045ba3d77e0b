"""Finite-difference (finite-volume) discretisation of the Reynolds equation, built in CasADi SX.

Implements paper eqs. (5)-(7) with the film thickness and squeeze terms of eqs. (10)-(13) and
(17)-(18), in flux (conservative) form on a :class:`~frbcas.grid.FilmGrid`.  Every quantity is
dimensionless by :mod:`frbcas.scaling`.  For the free node k = (i, j) the discrete balance is

    W_k = [ sum_faces kappa_f (P_k - P_nbr) + S_k ] / (dtheta dzeta)

with face conductances kappa = H^3 (face length) / (distance), H^3 taken at the face (exact film
thickness at theta_{i+1/2} on circumferential faces; H does not vary axially), and the source

    S_k = (2 / omega_ref) [ Omega_m (H_{i+1/2} - H_{i-1/2}) + int_{theta_{i-1/2}}^{theta_{i+1/2}} dH/dt dtheta ] w_j dzeta,

the net Couette outflow plus the rate of change of the control volume (w_j dzeta is the axial size
of the control volume).  W = A P - b with A symmetric positive definite (an M-matrix), because the
wedge term sits entirely in b.  The same balance evaluated at fixed-pressure nodes gives the flow
supplied at a feed node and, summed along a side, the side leakage, so the discrete flow balance
is exact (see :mod:`frbcas.film`).

Inputs are packed in one vector ``u`` (:data:`INPUTS`), kinematics in the fixed frame: the grid may
rotate (angle ``phi``, speed ``omega_frame``, e.g. the ring of an FRB carrying its feed holes), and
the transformation to the grid frame is part of the graph:

    x' = R(-phi) x,   x'dot = R(-phi) xdot + omega_frame (y', -x'),   Omega_m' = (Omega_a+Omega_b)/2 - omega_frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import scaling
from .grid import AMBIENT, FEED, FREE, FilmGrid

#: Names of the entries of the input vector ``u`` of every film function, in order (SI units).
INPUTS = (
    "x",            # m, displacement of the inner surface's centre relative to the outer one (fixed frame)
    "y",            # m
    "xdot",         # m/s
    "ydot",         # m/s
    "omega_a",      # rad/s, speed of the inner surface (journal, or ring for an outer film)
    "omega_b",      # rad/s, speed of the outer surface (ring bore, or housing = 0)
    "phi",          # rad, angle of the grid frame (feed positions) in the fixed frame
    "omega_frame",  # rad/s, rotation speed of the grid frame
    "mu",           # Pa s, dynamic viscosity
    "p_feed",       # Pa, pressure at the feed nodes (gauge)
    "p_cav",        # Pa, cavitation pressure (gauge)
    "radius",       # m, film radius (journal radius for an inner film, ring outer radius for an outer one)
    "length",       # m, film length
    "clearance",    # m, radial clearance
)
N_INPUTS = len(INPUTS)
IDX = {n: k for k, n in enumerate(INPUTS)}


@dataclass
class Discretisation:
    """Symbolic pieces of the discrete Reynolds equation for one grid (all SX)."""

    grid: FilmGrid
    u: ca.SX
    omega_ref: float
    A: ca.SX              # n_free x n_free, symmetric
    b: ca.SX              # n_free
    H_node: ca.SX         # n_theta, film thickness at nodes (grid frame)
    H_face: ca.SX         # n_theta, at theta_{i+1/2}
    Hdot_node: ca.SX      # n_theta, dH/dt at nodes (grid frame)
    omega_m: ca.SX        # mean surface speed relative to the grid
    P_fixed: ca.DM | ca.SX  # n_theta*n_rows (column-major i fastest): fixed pressures (0 at free nodes)
    P_feed: ca.SX
    P_cav: ca.SX
    p_ref: ca.SX
    dzeta: ca.SX
    cos_phi: ca.SX
    sin_phi: ca.SX
    xg: ca.SX             # position in the grid frame
    yg: ca.SX

    def full_pressure(self, P_free):
        """Pressure at every kept node (flattened with i fastest) from the free-node pressures."""
        return self._scatter @ P_free + self.P_fixed

    def nodal_balance(self, P_all):
        """Net outflow of every control volume (dimensionless, before division by dtheta dzeta)."""
        kt, kz = self._kappa_theta, self._kappa_z
        dP_t = self._Dt @ P_all  # P(i+1,j) - P(i,j) for every theta face
        dP_z = self._Dz @ P_all
        out = (self._Dt.T @ (kt * dP_t)) + (self._Dz.T @ (kz * dP_z))
        return out + self._source_all

    def theta_flux(self, P_all):
        """Dimensionless circumferential flow through every theta face (Couette - Poiseuille)."""
        couette = (2.0 / self.omega_ref) * self.omega_m * (self._Ft @ self.H_face) * self._wt_faces * self.dzeta
        return couette - self._kappa_theta * (self._Dt @ P_all)

    def side_leakage(self, P_all):
        """Dimensionless flows out through the sides z = 0 and z = L (equal in a half domain)."""
        kz, dP = self._kappa_z, self._Dz @ P_all
        q0 = ca.dot(self._side0, kz * dP)  # flux from row 1 into row 0 = kappa (P1 - P0)
        if self.grid.half:
            return q0, q0
        q1 = -ca.dot(self._side1, kz * dP)
        return q0, q1


def grid_frame_kinematics(u):
    """Position, velocity and mean surface speed in the grid frame from the fixed-frame inputs.

    x' = R(-phi) x, x'dot = R(-phi) xdot + omega_frame (y', -x'), Omega_m' = (Omega_a + Omega_b)/2 -
    omega_frame.  Returns (xg, yg, xgd, ygd, omega_m, cos phi, sin phi).
    """
    x, y, xd, yd = u[0], u[1], u[2], u[3]
    om_a, om_b, phi, om_f = u[4], u[5], u[6], u[7]
    cph, sph = ca.cos(phi), ca.sin(phi)
    xg = cph * x + sph * y
    yg = -sph * x + cph * y
    xgd = cph * xd + sph * yd + om_f * yg
    ygd = -sph * xd + cph * yd - om_f * xg
    omega_m = 0.5 * (om_a + om_b) - om_f
    return xg, yg, xgd, ygd, omega_m, cph, sph


def _sel(rows, cols, n_rows, n_cols, vals=None):
    vals = np.ones(len(rows)) if vals is None else np.asarray(vals, float)
    if not len(rows):
        return ca.DM(n_rows, n_cols)
    return ca.DM.triplet(list(map(int, rows)), list(map(int, cols)), ca.DM(vals), n_rows, n_cols)


def discretise(grid: FilmGrid, omega_ref: float = scaling.DEFAULT_OMEGA_REF) -> Discretisation:
    """Build the symbolic discrete Reynolds equation for ``grid`` (done once per grid)."""
    u = ca.SX.sym("u", N_INPUTS)
    mu, p_feed, p_cav, R, L, c = u[8], u[9], u[10], u[11], u[12], u[13]

    nt, nr = grid.n_theta, grid.n_rows
    th = grid.theta
    dth = grid.dtheta
    th_f = th + 0.5 * dth
    xg, yg, xgd, ygd, omega_m, cph, sph = grid_frame_kinematics(u)

    cos_n, sin_n = ca.DM(np.cos(th)), ca.DM(np.sin(th))
    cos_f, sin_f = ca.DM(np.cos(th_f)), ca.DM(np.sin(th_f))
    H_node = 1.0 - (xg * cos_n + yg * sin_n) / c      # eq. (10)/(11)
    H_face = 1.0 - (xg * cos_f + yg * sin_f) / c
    Hdot = -(xgd * cos_n + ygd * sin_n) / c          # eq. (12)/(13)

    p_ref = scaling.pressure_scale(mu, omega_ref, R, c)
    P_feed = p_feed / p_ref
    P_cav = p_cav / p_ref
    dzeta = grid.dZ * L / R

    # node numbering of kept nodes, flattened with i fastest: n = i + nt * j
    n_all = nt * nr
    status = grid.status
    flat = lambda i, j: np.asarray(i) + nt * np.asarray(j)  # noqa: E731

    # theta faces (i,j)-(i+1,j); z faces (i,j)-(i,j+1)
    tf = grid.theta_faces
    zf = grid.z_faces
    nft, nfz = len(tf), len(zf)
    a_t, b_t = flat(tf[:, 0], tf[:, 1]), flat(tf[:, 2], tf[:, 3])
    a_z, b_z = flat(zf[:, 0], zf[:, 1]), flat(zf[:, 2], zf[:, 3])
    Dt = _sel(np.r_[np.arange(nft), np.arange(nft)], np.r_[b_t, a_t], nft, n_all, np.r_[np.ones(nft), -np.ones(nft)])
    Dz = _sel(np.r_[np.arange(nfz), np.arange(nfz)], np.r_[b_z, a_z], nfz, n_all, np.r_[np.ones(nfz), -np.ones(nfz)])
    Ft = _sel(np.arange(nft), tf[:, 0], nft, nt)          # face -> theta index of the face
    Fz = _sel(np.arange(nfz), zf[:, 0], nfz, nt)          # z face -> theta index of the nodes
    wt_faces = ca.DM(grid.wz[tf[:, 1]])                    # axial weight of a theta face
    H3f = H_face ** 3
    H3n = H_node ** 3
    kappa_t = (Ft @ H3f) * wt_faces * (dzeta / dth)
    kappa_z = (Fz @ H3n) * (dth / dzeta)

    # source at every kept node: Couette net outflow + volume change rate
    i_all = np.tile(np.arange(nt), nr)
    j_all = np.repeat(np.arange(nr), nt)
    Sel_i = _sel(np.arange(n_all), i_all, n_all, nt)
    Sel_im1 = _sel(np.arange(n_all), (i_all - 1) % nt, n_all, nt)
    w_all = ca.DM(grid.wz[j_all])
    # volume change: the exact integral of dH/dt over the control volume's angular extent (not the
    # midpoint value times dtheta), consistent with the exact face values in the Couette fluxes, so
    # that the discrete equations are exactly invariant to a rotation of the grid frame
    Hdot_cv = -(xgd * (Sel_i @ sin_f - Sel_im1 @ sin_f) - ygd * (Sel_i @ cos_f - Sel_im1 @ cos_f)) / c
    source_all = (2.0 / omega_ref) * w_all * dzeta * (
        omega_m * (Sel_i @ H_face - Sel_im1 @ H_face) + Hdot_cv
    )

    # fixed pressures and the free-node scatter
    st = status.T.ravel()  # flattened i fastest (status is [i, j])
    is_feed = (st == FEED).astype(float)
    P_fixed = ca.DM(is_feed) * P_feed
    free_i, free_j = grid.free_nodes()
    free_flat = flat(free_i, free_j)
    nf = grid.n_free
    scatter = _sel(free_flat, np.arange(nf), n_all, nf)
    gather = scatter.T

    # A and b on the free nodes: W_free = gather (nodal_balance(scatter P + P_fixed)); linear in P
    P_sym = ca.SX.sym("P", nf)
    disc = Discretisation(grid=grid, u=u, omega_ref=omega_ref, A=None, b=None, H_node=H_node, H_face=H_face,
                          Hdot_node=Hdot, omega_m=omega_m, P_fixed=P_fixed, P_feed=P_feed, P_cav=P_cav,
                          p_ref=p_ref, dzeta=dzeta, cos_phi=cph, sin_phi=sph, xg=xg, yg=yg)
    disc._scatter, disc._gather = scatter, gather
    disc._Dt, disc._Dz, disc._Ft = Dt, Dz, Ft
    disc._kappa_theta, disc._kappa_z = kappa_t, kappa_z
    disc._wt_faces = wt_faces
    disc._source_all = source_all
    side0 = np.zeros(nfz)
    side0[zf[:, 1] == 0] = 1.0
    side1 = np.zeros(nfz)
    side1[zf[:, 3] == nr - 1] = 1.0
    disc._side0, disc._side1 = ca.DM(side0), ca.DM(side1)
    scale = 1.0 / (dth * dzeta)
    W = scale * (gather @ disc.nodal_balance(disc.full_pressure(P_sym)))
    A = ca.jacobian(W, P_sym)
    b = -ca.substitute(W, P_sym, ca.DM.zeros(nf))
    disc.A, disc.b = A, b
    disc.W_scale = scale
    disc.node_flat_free = free_flat
    disc.is_feed = is_feed
    disc.is_ambient = (st == AMBIENT).astype(float)
    disc.is_free = (st == FREE).astype(float)
    return disc


def bandwidth(sp: ca.Sparsity) -> int:
    """Half-bandwidth max |i - j| over the nonzeros of a sparsity pattern."""
    r, c = sp.get_triplet()
    return int(np.max(np.abs(np.asarray(r) - np.asarray(c)))) if len(r) else 0


def banded_ldl_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve A x = b for symmetric positive definite, banded A by a symbolic LDL^T factorisation.

    The factorisation is written out in SX on the fixed band of A (no pivoting is needed for an SPD
    matrix, which the Reynolds matrix is), so it costs about n bw^2 / 2 multiply-adds, can be
    differentiated exactly to any order, evaluated in the SX virtual machine with no call overhead
    and compiled to C with the rest of the model.  With the interleaved unknown ordering of
    :class:`~frbcas.grid.FilmGrid` the half-bandwidth is about twice the free nodes of a column.
    """
    n = A.size1()
    sp = A.sparsity()
    rows, cols = sp.get_triplet()
    nz = A.nonzeros()
    a = [dict() for _ in range(n)]  # lower triangle, a[i][j] for j <= i
    for k, (i, j) in enumerate(zip(rows, cols)):
        if j <= i:
            a[i][j] = nz[k]
    dvals = [None] * n
    L = [dict() for _ in range(n)]  # L[i][k], k < i
    col_rows = [[] for _ in range(n)]  # rows i > k with L[i][k] != 0
    for k in range(n):
        dk = a[k][k]
        dvals[k] = dk
        rk = sorted(i for i in range(k + 1, n) if k in a[i])
        for i in rk:
            L[i][k] = a[i][k] / dk
        col_rows[k] = rk
        for ii, i in enumerate(rk):
            lik_d = L[i][k] * dk
            for j in rk[: ii + 1]:
                a[i][j] = a[i].get(j, 0) - lik_d * L[j][k]
    bl = [b[i] for i in range(n)]
    y = [None] * n
    for i in range(n):
        s = bl[i]
        for k, lik in L[i].items():
            s = s - lik * y[k]
        y[i] = s
    x = [None] * n
    for i in reversed(range(n)):
        s = y[i] / dvals[i]
        for j in col_rows[i]:
            s = s - L[j][i] * x[j]
        x[i] = s
    return ca.vertcat(*x)
