"""Linear rotordynamic analysis: natural frequencies, mode shapes, whirl sense, Campbell diagram.

Supports are linear and isotropic: stiffness ``k`` and damping ``c`` on the X and Y DOFs of every
bearing station (for an FRB, ``k`` stands for the series inner film - ring - outer film stiffness).
DOFs can also be fixed (removed), e.g. for pinned supports.

Eigenproblem: with state ``x = (q, q')`` the equation ``M q'' + (C + Omega G) q' + K q = 0`` gives
``x' = A x``; an eigenvalue ``lambda = sigma + i omega`` (omega > 0 kept) has damped natural
frequency ``omega / 2 pi`` and damping ratio ``-sigma / |lambda|``.  Without damping and spin
the symmetric problem ``K phi = omega^2 M phi`` is solved instead (real mode shapes); that path
returns the rigid-body modes at zero frequency, while the state-space path (damping or spin)
drops zero roots (``|lambda| < ZERO_ROOT_RTOL max|lambda|``) and overdamped real roots.  At zero
speed the planar pairs are degenerate and their whirl sense is arbitrary.

Whirl sense of a mode: at a reference node with complex amplitudes (x, y) the orbit is
``(Re x e^{i omega t}, Re y e^{i omega t})``; it turns from +X toward +Y (forward, +1) when
``Im(conj(x) y) < 0`` (e.g. x = 1, y = -i gives (cos, sin)) and backward (-1) when it is positive
(for FE rotors the tilt orbit ``(thetaY, -thetaX)`` times the rotor length is added, so that
nodes of pure tilt are classified too; the reference node is the one of largest such orbit); ``0`` means a straight-line orbit
(e.g. planar modes of the non-rotating rotor) within a relative tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .rotor import RotorModel

__all__ = ["Modes", "supported_matrices", "modes", "free_free_modes", "campbell", "CampbellResult"]

FORWARD, BACKWARD, PLANAR = 1, -1, 0
#: orbits with |Im(conj x y)| below this fraction of |x|^2 + |y|^2 count as planar (straight line)
PLANAR_TOL = 1e-6
#: state-space roots smaller than this fraction of the largest root are rigid-body zeros
ZERO_ROOT_RTOL = 1e-7


@dataclass
class Modes:
    """Modes sorted by increasing undamped natural frequency ``|lambda|``."""

    eigenvalues: np.ndarray  # complex (rad/s); i omega for undamped modes
    frequency_Hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray  # n_dof x n_modes (complex), zeros at fixed DOFs
    whirl: np.ndarray  # +1 forward, -1 backward, 0 planar
    reference_node: np.ndarray  # node index used for the whirl sense of each mode


def supported_matrices(rotor: RotorModel, stiffness_Npm: float = 0.0, damping_Nspm: float = 0.0):
    """``(C, K)`` with isotropic supports added at every bearing station's X and Y DOFs."""
    if not (np.isfinite(stiffness_Npm) and stiffness_Npm >= 0.0):
        raise ValueError(f"stiffness_Npm = {stiffness_Npm!r}: allowed range [0, inf)")
    if not (np.isfinite(damping_Nspm) and damping_Nspm >= 0.0):
        raise ValueError(f"damping_Nspm = {damping_Nspm!r}: allowed range [0, inf)")
    K = rotor.K.copy()
    C = rotor.C.copy()
    for ix, iy in rotor.bearing_dofs.values():
        for i in (ix, iy):
            K[i, i] += stiffness_Npm
            C[i, i] += damping_Nspm
    return C, K


def _whirl(rotor: RotorModel, shape: np.ndarray, reference_node: int | None):
    dpn = rotor.dofs_per_node
    x = shape[0::dpn]
    y = shape[1::dpn]
    h = np.imag(np.conj(x) * y)
    amp = np.abs(x) ** 2 + np.abs(y) ** 2
    if dpn == 4:
        # the tilt of the axis, (thetaY, -thetaX), whirls in the same sense; scaled by a length
        # so that nodes of pure tilt (e.g. a disc at a node of a conical mode) are classified
        span = float(np.ptp(rotor.node_z)) if len(rotor.node_z) > 1 else 0.0
        ell2 = (span if span > 0 else 1.0) ** 2
        tx, ty = shape[3::dpn], -shape[2::dpn]
        h = h + ell2 * np.imag(np.conj(tx) * ty)
        amp = amp + ell2 * (np.abs(tx) ** 2 + np.abs(ty) ** 2)
    node = int(np.argmax(amp)) if reference_node is None else reference_node
    if amp[node] == 0.0 or abs(h[node]) <= PLANAR_TOL * amp[node]:
        return PLANAR, node
    return (FORWARD if h[node] < 0 else BACKWARD), node


def modes(rotor: RotorModel, speed_rad_s: float = 0.0, support_stiffness_Npm: float = 0.0,
          support_damping_Nspm: float = 0.0, fixed_dofs=(), damped: bool = True,
          n_modes: int | None = None, reference_node: int | None = None) -> Modes:
    """Natural frequencies and mode shapes at spin speed ``speed_rad_s``.

    ``damped=False`` drops the rotor's own damping matrix (supports' damping is still used).
    ``reference_node`` (node index) for the whirl sense; default: the node of largest orbit.
    """
    C, K = supported_matrices(rotor, support_stiffness_Npm, support_damping_Nspm)
    if not damped:
        C = C - rotor.C
    n = rotor.n_dof
    free = np.setdiff1d(np.arange(n), np.asarray(fixed_dofs, dtype=int))
    ix = np.ix_(free, free)
    M, C, K, G = rotor.M[ix], C[ix], K[ix], rotor.G[ix]
    D = C + speed_rad_s * G
    nf = len(free)
    if not np.any(D):
        w2, V = scipy.linalg.eigh(K, M)
        w = np.sqrt(np.clip(w2, 0.0, None))
        lam = 1j * w
        vecs = V.astype(complex)
    else:
        A = np.zeros((2 * nf, 2 * nf))
        A[:nf, nf:] = np.eye(nf)
        A[nf:, :nf] = -np.linalg.solve(M, K)
        A[nf:, nf:] = -np.linalg.solve(M, D)
        lam_all, X = scipy.linalg.eig(A)
        # one of each conjugate pair; real (overdamped) roots and rigid-body zeros are dropped.
        # Zero roots of the (defective) rigid-body blocks scatter by ~sqrt(eps) |A|, so roots
        # below ZERO_ROOT_RTOL x the largest root count as zero.
        scale = max(np.max(np.abs(lam_all)), 1.0)
        keep = (lam_all.imag > 1e-9 * scale) & (np.abs(lam_all) > ZERO_ROOT_RTOL * scale)
        lam = lam_all[keep]
        vecs = X[:nf, keep]
    # sorted by undamped natural frequency |lambda|: heavily damped high modes (Rayleigh beta K)
    # have a small damped frequency but belong at the end
    order = np.argsort(np.abs(lam))
    if n_modes is not None:
        order = order[:n_modes]
    lam = lam[order]
    shapes = np.zeros((n, len(order)), dtype=complex)
    shapes[free, :] = vecs[:, order]
    absl = np.abs(lam)
    zeta = np.where(absl > 0, -lam.real / np.where(absl > 0, absl, 1.0), 0.0)
    whirl, refs = zip(*(_whirl(rotor, shapes[:, k], reference_node) for k in range(len(order)))) if len(order) else ((), ())
    return Modes(lam, lam.imag / (2 * np.pi), zeta, shapes, np.array(whirl, dtype=int), np.array(refs, dtype=int))


def free_free_modes(rotor: RotorModel, n_modes: int | None = None) -> Modes:
    """Undamped, non-rotating free–free modes (the first ``rotor.n_rigid_body_modes`` are rigid)."""
    return modes(rotor, 0.0, 0.0, 0.0, damped=False, n_modes=n_modes)


@dataclass
class CampbellResult:
    speed_rad_s: np.ndarray  # (n_speeds,)
    frequency_Hz: np.ndarray  # (n_speeds, n_modes)
    damping_ratio: np.ndarray  # (n_speeds, n_modes)
    whirl: np.ndarray  # (n_speeds, n_modes): +1 forward, -1 backward, 0 planar

    @property
    def speed_rpm(self) -> np.ndarray:
        return self.speed_rad_s * 30.0 / np.pi


def campbell(rotor: RotorModel, speeds_rad_s, support_stiffness_Npm: float,
             support_damping_Nspm: float = 0.0, n_modes: int = 8, damped: bool = True,
             reference_node: int | None = None) -> CampbellResult:
    """Natural frequencies against spin speed, sorted by frequency at each speed."""
    speeds = np.asarray(speeds_rad_s, dtype=float)
    f = np.full((len(speeds), n_modes), np.nan)
    z = np.full_like(f, np.nan)
    wh = np.zeros((len(speeds), n_modes), dtype=int)
    for i, s in enumerate(speeds):
        m = modes(rotor, s, support_stiffness_Npm, support_damping_Nspm, damped=damped,
                  n_modes=n_modes, reference_node=reference_node)
        k = len(m.frequency_Hz)
        f[i, :k], z[i, :k], wh[i, :k] = m.frequency_Hz, m.damping_ratio, m.whirl
    return CampbellResult(speeds, f, z, wh)
