"""Rotor models: Timoshenko beam finite elements with rigid discs, and a lumped Jeffcott rotor.

Equation of motion (the rotor part of eq. 1 of the reference paper)::

    M q'' + (C + Omega G) q' + (K + alpha K_st) q = F

with ``G`` the gyroscopic matrix per unit spin speed (skew-symmetric), ``alpha = dOmega/dt`` the
spin acceleration and ``K_st`` the matrix of the variable-speed term (Lalanne & Ferraris,
*Rotordynamics Prediction in Engineering*, 2nd ed., Wiley 1998, ch. 2: the ``Omega_dot`` term).  Spin is
about +Z, a positive speed turns from +X toward +Y, so forward whirl moves from +X toward +Y.

Kinematic convention of the gyroscopic terms: the orientation of a cross-section (or disc) is
``R = Rx(thetaX) Ry(thetaY) Rz(psi)``: tilt ``thetaX`` about +X, then ``thetaY`` about the once
tilted Y axis, then the spin angle ``psi`` about the section's own axis, whose direction is
``(sin thetaY, -sin thetaX cos thetaY, cos thetaX cos thetaY) ~ (thetaY, -thetaX, 1)``.  The
spin component of the angular velocity is then ``psi' + thetaX' sin thetaY``, and to second order
the kinetic energy per unit polar inertia ``I_p`` is ``Omega^2 / 2 + Omega thetaX' thetaY``.
Lagrange's equations give ``Omega (S - S^T) q' + alpha S q`` with
``S_ij = sum I_p (d thetaX / d q_i)(d thetaY / d q_j)``, i.e.

    G = S - S^T,     K_st = S.

For a disc ``S`` has the single entry ``I_p`` at (thetaX, thetaY): ``I_t thetaX'' + Omega I_p
thetaY' + alpha I_p thetaY = M_X``, ``I_t thetaY'' - Omega I_p thetaX' = M_Y``.  The prescribed
speed schedule is the schedule of ``psi``; the drive torque that keeps it (the reaction of this
constraint) does no virtual work on ``thetaX``, ``thetaY``, so ``M_X``, ``M_Y`` are the generalised
moments conjugate to the two tilt angles (``M_X`` the space-fixed X moment, ``M_Y`` the moment
about the once-tilted Y axis).  In space-fixed components the disc needs the moment
``dH/dt = I_p alpha (thetaY, -thetaX, 1)`` to spin up at constant tilt, whose part along the
spin axis is the drive torque; ``tests/test_mechanics.py`` checks ``K_st`` against finite
differences of this angular momentum.

FE rotor
--------
4 DOF per node, ordered ``X, Y, thetaX, thetaY`` (``node{i}_X`` ...).  ``thetaX``/``thetaY`` are
small rotations of the cross-section about +X/+Y, so in the XZ plane the bending rotation is
``thetaY`` (~ dX/dz) and in the YZ plane it is ``-thetaX`` (~ dY/dz).  Elements are two-node
Timoshenko beams with the interdependent (shear-locking free) cubic/quadratic interpolation of
Friswell et al., *Dynamics of Rotating Machines* (CUP 2010, sec. 5.4); ``M``, ``K`` and the
rotary inertia are integrated from these shape functions by 4-point Gauss quadrature (exact for
the polynomial degrees involved).  The shear coefficient of a (hollow) circular section is
Cowper's (1966)::

    kappa = 6 (1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2),  m = d_i / d_o

The gyroscopic matrix follows from the distributed gyroscopic moments ``rho Ip Omega (thetaY',
-thetaX')`` (``Ip = 2 I`` for circular sections) with the same rotation interpolation.  A rigid
disc adds ``m`` on X, Y, ``I_t`` on the rotations and ``G = [[0, I_p], [-I_p, 0]]``,
``K_st = [[0, I_p], [0, 0]]`` on ``(thetaX, thetaY)`` (see above).  The shaft's ``K_st`` follows
from the same distributed energy ``rho I_p Omega thetaX' thetaY``.

Mesh: nodes at every section boundary, disc and bearing station; every interval between them is
divided uniformly into the fewest elements no longer than ``max_element_length_m``.

The wheels' masses are added to the shaft's (the shaft is modelled along the full length under
the wheels, as the wheel data of Table 1 are the wheels alone).

Jeffcott rotor
--------------
DOFs ``disc_X, disc_Y, journal_<bearing>_X, journal_<bearing>_Y`` (per bearing).  Each journal is
tied to the disc by a massless shaft of stiffness ``k_i`` and damping ``c_i`` (per side).
``G = K_st = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .config import FERotorConfig, JeffcottRotorConfig, Turbocharger

__all__ = [
    "RotorModel",
    "build_rotor",
    "build_fe_rotor",
    "build_jeffcott_rotor",
    "timoshenko_element",
    "timoshenko_element_matrices",
    "shear_coefficient",
    "mesh_nodes",
    "jeffcott_equivalent",
]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_XI = 0.5 * (_GAUSS_X + 1.0)
_GAUSS_WI = 0.5 * _GAUSS_W


@dataclass
class RotorModel:
    """Assembled linear rotor model.  All arrays are SI; see the module docstring for DOFs."""

    kind: str
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    dof_names: list[str]
    node_z: np.ndarray
    bearing_dofs: dict[str, tuple[int, int]]
    disc_dofs: dict[str, tuple[int, int]]
    unbalances: list[tuple[str, int, int, float, float]]
    #: number of rigid-body modes of the free rotor (4 for FE, 2 for Jeffcott)
    n_rigid_body_modes: int
    #: FE only: elements as (z_start, z_end, outer_diameter, inner_diameter)
    elements: list[tuple[float, float, float, float]] = field(default_factory=list)
    #: DOFs per node (4 for FE, 2 for Jeffcott); node i has DOFs i*dpn ... i*dpn + dpn - 1
    dofs_per_node: int = 4
    #: matrix of the spin-acceleration term ``alpha K_st q`` (``G = K_st - K_st^T``; see the
    #: module docstring); zeros when not given
    Kst: np.ndarray | None = None

    def __post_init__(self):
        if self.Kst is None:
            self.Kst = np.zeros_like(self.M)

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    def dof(self, name: str) -> int:
        """Index of the DOF called ``name`` (e.g. ``"node3_X"``)."""
        try:
            return self.dof_names.index(name)
        except ValueError:
            raise KeyError(f"no DOF named {name!r}") from None

    def rigid_translation(self, direction: str) -> np.ndarray:
        """Unit rigid-body translation along ``"X"`` or ``"Y"`` (1 on those DOFs, 0 elsewhere)."""
        if direction not in ("X", "Y"):
            raise ValueError(f"direction = {direction!r}: allowed 'X' or 'Y'")
        return np.array([1.0 if n.endswith("_" + direction) else 0.0 for n in self.dof_names])

    @property
    def total_mass(self) -> float:
        """Total mass (kg) = r^T M r for a unit rigid translation r."""
        r = self.rigid_translation("X")
        return float(r @ self.M @ r)

    def gravity_force(self, g_mps2: float) -> np.ndarray:
        """Consistent gravity load ``-g M r_Y`` (gravity along -Y), N or N·m per DOF."""
        if not (math.isfinite(g_mps2) and g_mps2 >= 0.0):
            raise ValueError(f"g_mps2 = {g_mps2!r}: allowed range [0, inf)")
        return -g_mps2 * (self.M @ self.rigid_translation("Y"))

    def unbalance_force(self, psi: float, psi_dot: float, psi_ddot: float = 0.0) -> np.ndarray:
        """Unbalance forces at spin angle ``psi`` (rad), speed ``psi_dot``, acceleration ``psi_ddot``.

        Each unbalance ``U = m e`` at phase ``phi`` is a mass ``m`` at ``e (cos, sin)(psi + phi)``
        from the axis; the force on the rotor is ``-m`` times its acceleration,
        ``U (psi_dot^2 (cos, sin)(psi + phi) + psi_ddot (sin, -cos)(psi + phi))`` on its X, Y DOFs
        (the tangential part opposes a spin-up).
        """
        F = np.zeros(self.n_dof)
        for _, ix, iy, U, phi in self.unbalances:
            a = psi + phi
            F[ix] += U * (psi_dot**2 * math.cos(a) + psi_ddot * math.sin(a))
            F[iy] += U * (psi_dot**2 * math.sin(a) - psi_ddot * math.cos(a))
        return F


# --------------------------------------------------------------------------------------------
# Timoshenko element


def shear_coefficient(poisson_ratio: float, outer_diameter_m: float, inner_diameter_m: float = 0.0) -> float:
    """Cowper's shear coefficient of a (hollow) circular cross-section."""
    m2 = (inner_diameter_m / outer_diameter_m) ** 2
    nu = poisson_ratio
    return 6.0 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def _shape_functions(xi: float, L: float, phi: float):
    """Displacement N, bending rotation P, and their z-derivatives, for (w1, psi1, w2, psi2)."""
    f = 1.0 / (1.0 + phi)
    N = f * np.array([
        1 - 3 * xi**2 + 2 * xi**3 + phi * (1 - xi),
        L * (xi - 2 * xi**2 + xi**3 + 0.5 * phi * (xi - xi**2)),
        3 * xi**2 - 2 * xi**3 + phi * xi,
        L * (-(xi**2) + xi**3 - 0.5 * phi * (xi - xi**2)),
    ])
    dN = f / L * np.array([
        -6 * xi + 6 * xi**2 - phi,
        L * (1 - 4 * xi + 3 * xi**2 + 0.5 * phi * (1 - 2 * xi)),
        6 * xi - 6 * xi**2 + phi,
        L * (-2 * xi + 3 * xi**2 - 0.5 * phi * (1 - 2 * xi)),
    ])
    P = f * np.array([
        6.0 / L * (xi**2 - xi),
        1 - 4 * xi + 3 * xi**2 + phi * (1 - xi),
        6.0 / L * (xi - xi**2),
        -2 * xi + 3 * xi**2 + phi * xi,
    ])
    dP = f / L * np.array([
        6.0 / L * (2 * xi - 1),
        -4 + 6 * xi - phi,
        6.0 / L * (1 - 2 * xi),
        -2 + 6 * xi + phi,
    ])
    return N, dN, P, dP


def _plane_matrices(L, E, Gs, rho, A, I, kappa):
    """In-plane (w1, psi1, w2, psi2) translational mass, rotary mass and stiffness."""
    phi = 12.0 * E * I / (kappa * Gs * A * L**2)
    Mt = np.zeros((4, 4))
    Mr = np.zeros((4, 4))
    K = np.zeros((4, 4))
    for xi, w in zip(_GAUSS_XI, _GAUSS_WI):
        N, dN, P, dP = _shape_functions(xi, L, phi)
        gamma = dN - P  # shear strain per DOF (constant along the element)
        Mt += w * L * rho * A * np.outer(N, N)
        Mr += w * L * rho * I * np.outer(P, P)
        K += w * L * (E * I * np.outer(dP, dP) + kappa * Gs * A * np.outer(gamma, gamma))
    return Mt, Mr, K


# maps from the element DOFs (X1, Y1, thX1, thY1, X2, Y2, thX2, thY2) to the planes:
# XZ plane (w, psi) = (X, thetaY); YZ plane (w, psi) = (Y, -thetaX)
_TA = np.zeros((4, 8))
_TA[[0, 1, 2, 3], [0, 3, 4, 7]] = 1.0
_TB = np.zeros((4, 8))
_TB[[0, 1, 2, 3], [1, 2, 5, 6]] = [1.0, -1.0, 1.0, -1.0]


def timoshenko_element(length_m, outer_diameter_m, inner_diameter_m, density_kgm3, youngs_modulus_Pa,
                       poisson_ratio):
    """8x8 mass, gyroscopic (per unit spin) and stiffness matrices of a Timoshenko shaft element."""
    M, G, K, _ = timoshenko_element_matrices(length_m, outer_diameter_m, inner_diameter_m, density_kgm3,
                                             youngs_modulus_Pa, poisson_ratio)
    return M, G, K


def timoshenko_element_matrices(length_m, outer_diameter_m, inner_diameter_m, density_kgm3,
                                youngs_modulus_Pa, poisson_ratio):
    """8x8 ``M, G, K, K_st`` of a Timoshenko shaft element (``G = K_st - K_st^T``, module docstring)."""
    Do, Di = outer_diameter_m, inner_diameter_m
    A = math.pi / 4.0 * (Do**2 - Di**2)
    I = math.pi / 64.0 * (Do**4 - Di**4)
    E = youngs_modulus_Pa
    Gs = E / (2.0 * (1.0 + poisson_ratio))
    kappa = shear_coefficient(poisson_ratio, Do, Di)
    Mt, Mr, Kp = _plane_matrices(length_m, E, Gs, density_kgm3, A, I, kappa)
    Mp = Mt + Mr
    M = _TA.T @ Mp @ _TA + _TB.T @ Mp @ _TB
    K = _TA.T @ Kp @ _TA + _TB.T @ Kp @ _TB
    # thetaX = -P TB q, thetaY = P TA q; S_ij = int rho Ip dthX/dq_i dthY/dq_j (the energy
    # rho Ip Omega thetaX' thetaY) with rho Ip = 2 rho I (circular section); G = S - S^T, K_st = S
    S = -2.0 * _TB.T @ Mr @ _TA
    G = S - S.T
    return M, G, K, S


# --------------------------------------------------------------------------------------------
# FE assembly


def mesh_nodes(cfg: FERotorConfig, stations=()) -> np.ndarray:
    """Node coordinates: section boundaries, discs, ``stations`` (z in m), refined to the max length."""
    L = cfg.length_m
    tol = 1e-9 * L
    keys = [0.0, L] + [s.start_m for s in cfg.sections] + [s.end_m for s in cfg.sections]
    keys += [d.position_m for d in cfg.discs] + [float(z) for z in stations]
    keys = np.sort(np.asarray(keys, dtype=float))
    uniq = [keys[0]]
    for z in keys[1:]:
        if z - uniq[-1] > tol:  # points closer than tol are merged (the first is kept)
            uniq.append(z)
    uniq[-1] = L
    nodes = [uniq[0]]
    for a, b in zip(uniq[:-1], uniq[1:]):
        n = max(1, math.ceil((b - a) / cfg.max_element_length_m * (1 - 1e-12)))
        nodes.extend(np.linspace(a, b, n + 1)[1:])
    return np.asarray(nodes)


def _nearest_node(z_nodes, z, what):
    i = int(np.argmin(np.abs(z_nodes - z)))
    if abs(z_nodes[i] - z) > 1e-9 * z_nodes[-1]:  # pragma: no cover - mesh_nodes puts nodes there
        raise RuntimeError(f"{what} at z = {z} m is not on a node")
    return i


def _section_of(cfg: FERotorConfig, za: float, zb: float):
    zm = 0.5 * (za + zb)
    for s in cfg.sections:
        if s.start_m <= zm <= s.end_m:
            return s
    raise RuntimeError(f"no section covers z = {zm}")  # pragma: no cover - tiling is validated


def build_fe_rotor(cfg: FERotorConfig, stations: dict[str, float] | None = None) -> RotorModel:
    """Assemble the FE rotor of ``cfg`` with bearing ``stations`` {name: z_m} on nodes."""
    stations = dict(stations or {})
    for name, z in stations.items():
        if not 0.0 <= z <= cfg.length_m:
            raise ValueError(f"stations[{name!r}] = {z!r}: allowed range [0, {cfg.length_m}] m")
    z = mesh_nodes(cfg, stations.values())
    n = 4 * len(z)
    M = np.zeros((n, n))
    G = np.zeros((n, n))
    K = np.zeros((n, n))
    Kst = np.zeros((n, n))
    mat = cfg.material
    elements = []
    for e in range(len(z) - 1):
        s = _section_of(cfg, z[e], z[e + 1])
        Me, Ge, Ke, Se = timoshenko_element_matrices(z[e + 1] - z[e], s.outer_diameter_m, s.inner_diameter_m,
                                                     mat.density_kgm3, mat.youngs_modulus_Pa, mat.poisson_ratio)
        sl = slice(4 * e, 4 * e + 8)
        M[sl, sl] += Me
        G[sl, sl] += Ge
        K[sl, sl] += Ke
        Kst[sl, sl] += Se
        elements.append((float(z[e]), float(z[e + 1]), s.outer_diameter_m, s.inner_diameter_m))
    disc_dofs, unbalances = {}, []
    for d in cfg.discs:
        i = _nearest_node(z, d.position_m, f"disc {d.name!r}")
        ix, iy, itx, ity = 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3
        M[ix, ix] += d.mass_kg
        M[iy, iy] += d.mass_kg
        M[itx, itx] += d.transverse_inertia_kgm2
        M[ity, ity] += d.transverse_inertia_kgm2
        G[itx, ity] += d.polar_inertia_kgm2
        G[ity, itx] -= d.polar_inertia_kgm2
        Kst[itx, ity] += d.polar_inertia_kgm2
        disc_dofs[d.name] = (ix, iy)
        if d.unbalance_kgm > 0.0:
            unbalances.append((d.name, ix, iy, d.unbalance_kgm, math.radians(d.unbalance_angle_deg)))
    bearing_dofs = {}
    for name, zb in stations.items():
        i = _nearest_node(z, zb, f"station {name!r}")
        bearing_dofs[name] = (4 * i, 4 * i + 1)
    names = [f"node{i}_{c}" for i in range(len(z)) for c in ("X", "Y", "thetaX", "thetaY")]
    model = RotorModel("fe", M, np.zeros_like(M), G, K, names, z, bearing_dofs, disc_dofs, unbalances,
                       n_rigid_body_modes=4, elements=elements, dofs_per_node=4, Kst=Kst)
    model.C = _damping_matrix(cfg, model)
    return model


def _damping_matrix(cfg: FERotorConfig, model: RotorModel) -> np.ndarray:
    dmp = cfg.damping
    if dmp.type == "rayleigh":
        return dmp.alpha_1s * model.M + dmp.beta_s * model.K
    # modal: zeta on the elastic free-free modes (the 4 rigid-body modes are left undamped)
    w2, Phi = scipy.linalg.eigh(model.K, model.M)
    Phi = Phi[:, model.n_rigid_body_modes:]
    omega = np.sqrt(np.abs(w2[model.n_rigid_body_modes:]))
    MP = model.M @ Phi
    C = MP @ np.diag(2.0 * dmp.damping_ratio * omega) @ MP.T
    return 0.5 * (C + C.T)


# --------------------------------------------------------------------------------------------
# Jeffcott


def build_jeffcott_rotor(cfg: JeffcottRotorConfig, bearing_names: tuple[str, str],
                         bearing_positions: tuple[float, float]) -> RotorModel:
    """Lumped rotor: disc (X, Y) tied to one journal (X, Y) per bearing by springs/dampers."""
    names = ["disc_X", "disc_Y"]
    for b in bearing_names:
        names += [f"journal_{b}_X", f"journal_{b}_Y"]
    n = len(names)
    M = np.diag([cfg.disc_mass_kg] * 2 + [m for m in cfg.journal_mass_kg for _ in range(2)])
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for side in range(2):
        for axis in range(2):
            i, j = axis, 2 + 2 * side + axis
            for mat, val in ((K, cfg.shaft_stiffness_Npm[side]), (C, cfg.shaft_damping_Nspm[side])):
                mat[i, i] += val
                mat[j, j] += val
                mat[i, j] -= val
                mat[j, i] -= val
    bearing_dofs = {b: (2 + 2 * k, 3 + 2 * k) for k, b in enumerate(bearing_names)}
    unbalances = []
    if cfg.unbalance_kgm > 0.0:
        unbalances.append(("disc", 0, 1, cfg.unbalance_kgm, math.radians(cfg.unbalance_angle_deg)))
    node_z = np.array([cfg.disc_position_m, *bearing_positions])
    return RotorModel("jeffcott", M, C, np.zeros((n, n)), K, names, node_z, bearing_dofs,
                      {"disc": (0, 1)}, unbalances, n_rigid_body_modes=2, dofs_per_node=2)


def build_rotor(tc: Turbocharger) -> RotorModel:
    """The rotor model of a turbocharger: FE (``rotor.type = "fe"``) or Jeffcott."""
    if isinstance(tc.rotor, JeffcottRotorConfig):
        return build_jeffcott_rotor(tc.rotor, tuple(b.name for b in tc.bearings),
                                    tuple(b.position_m for b in tc.bearings))
    return build_fe_rotor(tc.rotor, {b.name: b.position_m for b in tc.bearings})


# --------------------------------------------------------------------------------------------
# Jeffcott equivalent of an FE rotor


def jeffcott_equivalent(tc: Turbocharger) -> dict:
    """Jeffcott parameters equivalent to the FE rotor of ``tc`` (two bearings).

    * total mass and the static load on each bearing (rigid rotor, gravity) are preserved;
    * the disc mass is the modal mass of the first bending mode on pinned bearings, normalised
      to unit largest translation; its stiffness ``k1 + k2 = m_d omega_1^2`` reproduces that
      mode's frequency;
    * the disc weight is shared between the two sides as the bearing loads are (``k_i`` in
      proportion to the static bearing loads), and the journal masses take the rest of each
      load: ``m_j,i = W_i / g - k_i / (k1 + k2) m_d``;
    * shaft damping ``c_i = beta k_i`` (the stiffness-proportional Rayleigh part);
    * unbalance: the vector sum of the wheels' unbalances (the couple part cannot be carried by
      a single disc).

    Returns a dict of ``[rotor]`` keys for a ``type = "jeffcott"`` configuration, plus diagnostic
    entries whose names start with ``_`` (drop them before use as a configuration).
    """
    if isinstance(tc.rotor, JeffcottRotorConfig) or len(tc.bearings) != 2:
        raise ValueError("jeffcott_equivalent needs an FE rotor on exactly two bearings")
    rot = build_rotor(tc)
    mtot = rot.total_mass
    # static bearing loads of the rigid rotor (moment balance about the first bearing)
    rY = rot.rigid_translation("Y")
    w = rot.M @ rY  # mass per DOF (consistent), N per unit g
    z_nodes = np.repeat(rot.node_z, 4)
    ydofs = np.array([nm.endswith("_Y") for nm in rot.dof_names])
    thx = np.array([nm.endswith("_thetaX") for nm in rot.dof_names])
    # first moment of mass about z = 0: sum m z over Y DOFs minus the rotational terms
    # (the consistent rotational load of a rigid translation; d/dz of Y is -thetaX)
    first_moment = float(w[ydofs] @ z_nodes[ydofs] - w[thx].sum())
    zg = first_moment / mtot
    z1, z2 = (b.position_m for b in tc.bearings)
    share2 = (zg - z1) / (z2 - z1)
    shares = np.array([1.0 - share2, share2])
    # first bending mode on pinned bearings (X plane is enough: the rotor is axisymmetric)
    fixed = [d for pair in rot.bearing_dofs.values() for d in pair]
    free = np.setdiff1d(np.arange(rot.n_dof), fixed)
    w2, V = scipy.linalg.eigh(rot.K[np.ix_(free, free)], rot.M[np.ix_(free, free)])
    phi = np.zeros(rot.n_dof)
    phi[free] = V[:, 0]
    trans = np.array([nm.endswith("_X") or nm.endswith("_Y") for nm in rot.dof_names])
    phi /= np.max(np.abs(phi[trans]))
    m_d = float(phi @ rot.M @ phi)
    k_tot = m_d * float(w2[0])
    k = k_tot * shares
    m_j = shares * mtot - k / k_tot * m_d
    beta = tc.rotor.damping.beta_s if tc.rotor.damping.type == "rayleigh" else 0.0
    U = sum(u * np.exp(1j * ph) for _, _, _, u, ph in rot.unbalances)
    disc_z = z1 + share2 * (z2 - z1)
    return {
        "type": "jeffcott",
        "length_m": tc.rotor.length_m,
        "disc_position_m": disc_z,
        "disc_mass_kg": m_d,
        "journal_mass_kg": [float(x) for x in m_j],
        "shaft_stiffness_Npm": [float(x) for x in k],
        "shaft_damping_Nspm": [float(beta * x) for x in k],
        "unbalance_gmm": float(abs(U)) * 1e6,
        "unbalance_angle_deg": float(math.degrees(np.angle(U))) if abs(U) > 0 else 0.0,
        "_first_bending_pinned_Hz": math.sqrt(w2[0]) / (2 * math.pi),
        "_center_of_mass_m": zg,
        "_total_mass_kg": mtot,
    }
