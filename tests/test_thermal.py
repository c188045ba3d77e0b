"""The thermal model (frbcas.thermal): oil properties, the network alone (conduction solution,
energy closure, adiabatic limit), and the coupled model (isothermal against the model before it, energy closure in
steady and transient, the ring speed ratio against the concentric torque balance with the two
temperature-dependent viscosities, thermal growth, configuration)."""

import math
import os

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from frbcas.solvers import IDASSolver, NewmarkSolver
from frbcas.config import ConfigError, Turbocharger, load_preset
from frbcas.integrate import simulate
from frbcas.ring import BIDX
from frbcas.steady import equilibrium
from frbcas.system import TurbochargerModel
from frbcas.thermal import (THERMAL_COLUMNS, build_network, oil_conductivity, oil_enthalpy, oil_specific_heat,
                            solve_network, specific_gravity, transient_energy_balance, viscosity_expression)

GRID = (16, 5)  # coarse films: these tests check the energy balance and the coupling, not the grid
DATA = os.path.join(os.path.dirname(__file__), "data")


@pytest.fixture(scope="module")
def tc():
    return load_preset("table1")


@pytest.fixture(scope="module")
def model(tc):
    return TurbochargerModel(tc, grid=GRID)


def _geometry(b):
    return (0.5 * b.journal_diameter_m, b.inner_film.length_m, b.inner_film.clearance_m,
            0.5 * b.ring.outer_diameter_m, b.outer_film.length_m, b.outer_film.clearance_m)


# ------------------------------------------------------------------------------------------------
# oil properties


def test_viscosity_expression_is_the_oil_model_and_differentiable(tc):
    oil = tc.oil
    T = ca.SX.sym("T")
    mu = viscosity_expression(oil, T)
    f = ca.Function("mu", [T], [mu, ca.jacobian(mu, T)])
    for Tc in (40.0, 90.0, 120.0, 160.0, 200.0):
        v, d = (float(a) for a in f(Tc))
        # same formula as OilConfig.viscosity_Pas (numpy), in CasADi: round-off only
        assert v == pytest.approx(oil.viscosity_Pas(Tc), rel=1e-13)
        assert viscosity_expression(oil, Tc) == pytest.approx(oil.viscosity_Pas(Tc), rel=1e-13)
        # exact derivative against central differences of the numpy model (h = 1e-3 K: error ~1e-7)
        fd = (oil.viscosity_Pas(Tc + 1e-3) - oil.viscosity_Pas(Tc - 1e-3)) / 2e-3
        assert d == pytest.approx(fd, rel=1e-6)


def test_cragoe_correlations_in_their_original_units(tc):
    # Cragoe (1929) in British units: c = (0.388 + 0.00045 t_F) / sqrt(s) Btu/(lb F) and
    # k = (0.813 / s) (1 - 0.0003 (t_F - 32)) Btu in/(h ft^2 F); 1 Btu/(lb F) = 4186.8 J/(kg K),
    # 1 Btu in/(h ft^2 F) = 0.144228 W/(m K) (6 digits: within 1e-5).
    s = specific_gravity(tc.oil)
    assert s == pytest.approx(0.881, abs=1e-3)
    for Tc in (20.0, 100.0, 180.0):
        tF = 1.8 * Tc + 32.0
        assert oil_specific_heat(Tc, s) == pytest.approx((0.388 + 0.00045 * tF) / math.sqrt(s) * 4186.8, rel=1e-12)
        assert oil_conductivity(Tc, s) == pytest.approx(0.813 / s * (1 - 0.0003 * (tF - 32.0)) * 0.144228, rel=1e-5)
        # the enthalpy is the integral of c_p
        assert oil_enthalpy(Tc, s) - oil_enthalpy(40.0, s) == pytest.approx(
            quad(lambda t: oil_specific_heat(t, s), 40.0, Tc)[0], rel=1e-12)


# ------------------------------------------------------------------------------------------------
# the network alone (film powers and flows given)


def test_film_is_the_exact_conduction_solution_of_a_couette_film(tc):
    # no oil enters (a negative supply flow: oil would leave through the feed, the smooth max(Q, 0)
    # carries 2.5e-15 m^3/s): the inner film conducts its dissipation to the journal and the ring bore.  The
    # laminar conduction solution with uniform dissipation q''' between walls at T_1 (journal) and
    # T_2 (bore), T = T_1 + (T_2 - T_1) y/c + q''' y (c - y) / (2 k), has the mean
    # (T_1 + T_2)/2 + q''' c^2 / (12 k) and puts k (T_2 - T_1)/c + q''' c / 2 per area into the
    # journal.  The Nu = 6 star with the direct wall-to-wall term must give both (round-off).
    b = tc.bearings[1]
    net = build_network(b, tc, (0.97, 0.8))
    P_i = 400.0
    T, h = solve_network(net, P_i, 150.0, -1e-6, 4.0e-6, _geometry(b))
    Ri, Li, ci = _geometry(b)[:3]
    A = 2 * np.pi * Ri * Li * 0.97
    k = oil_conductivity(T[0], net.sg)
    Tj, Tb = net.T_journal, h["T_ring_bore_C"]
    # within 1e-9: the 2.5e-15 m^3/s of the smooth max(Q, 0) carry 4e-7 W (1e-8 K)
    assert T[0] == pytest.approx(0.5 * (Tj + Tb) + P_i * ci / (12 * k * A), rel=1e-9)
    assert h["Q_shaft_W"] == pytest.approx(k * A * (Tb - Tj) / ci + 0.5 * P_i, rel=1e-9)
    assert abs(h["Q_oil_inner_W"]) < 1e-6


@pytest.mark.parametrize("mode", ["lumped", "adiabatic"])
def test_network_energy_closes(tc, mode):
    b = tc.bearings[0]
    net = build_network(b, tc.updated({"thermal.model": mode}), (0.97, 0.8))
    P_i, P_o = 420.0, 180.0
    T, h = solve_network(net, P_i, P_o, 2e-7, 4.8e-6, _geometry(b))
    out = h["Q_oil_inner_W"] + h["Q_oil_outer_W"] + h["Q_shaft_W"] + h["Q_housing_W"]
    # film dissipations = oil + shaft + housing at steady state (Newton to 1e-12 K)
    assert out == pytest.approx(P_i + P_o, rel=1e-10)
    assert h["Q_ring_in_W"] == pytest.approx(h["Q_ring_out_W"], abs=1e-8)


def test_adiabatic_limit_is_the_oil_temperature_rise(tc):
    # every film's dissipation leaves with its oil: int_{T_s}^{T} c_p dT = P / m_dot, solved here
    # by quadrature and bracketing, independent of the closed-form enthalpy of frbcas.thermal
    b = tc.bearings[0]
    net = build_network(b, tc.updated({"thermal.model": "adiabatic"}), (0.97, 0.8))
    s, Ts = net.sg, net.T_supply
    for P, Q in ((50.0, 1.0e-6), (300.0, 4.8e-6)):
        T, h = solve_network(net, P, P, Q, Q, _geometry(b))
        m = net.rho_supply * Q
        T_exact = brentq(lambda t: quad(lambda x: oil_specific_heat(x, s), Ts, t)[0] - P / m, Ts, Ts + 500.0, xtol=1e-13)
        # the smooth max(Q, 0) adds 1e-10^2 / (4 Q) to the flow: relative 1e-8 at most
        assert T[0] - Ts == pytest.approx(T_exact - Ts, rel=1e-7)
        assert T[1] - Ts == pytest.approx(T_exact - Ts, rel=1e-7)
        # Delta T = P / (m_dot c_p) with c_p at the mean temperature (c_p is linear in T): exact
        assert T[0] - Ts == pytest.approx(P / (m * oil_specific_heat(0.5 * (T[0] + Ts), s)), rel=1e-7)
        assert h["Q_shaft_W"] == 0.0 and h["Q_housing_W"] == 0.0


# ------------------------------------------------------------------------------------------------
# the coupled model


def _physical_states(m):
    """Indices of the states that are physical coordinates (every state but the Craig-Bampton modal
    coordinates and their velocities, whose basis is the model's, not the reference's)."""
    q, v = np.arange(m.n_x)[m.layout.q], np.arange(m.n_x)[m.layout.v]
    nb = 2 * m.n_bearings
    modal = set(q[nb:]) | set(v[nb:])
    return np.array([i for i in range(m.n_x) if i not in modal])


def test_isothermal_reproduces_the_model_before_the_thermal_model(tc):
    """A regression (the code against itself before the thermal model, main at d633f86; see
    tests/data/make_isothermal_reference.py), with tolerances that hold on any machine: the
    equilibrium's outputs within 1e-9 of each unit's largest value and its eigenvalues within 1e-9
    of the largest (measured between two CPUs: 4e-13 and 2e-14); the 2-revolution IDAS run within
    3x its own integration error (its difference from the same run at rtol 1e-8, computed here) plus
    1e-9 of each column's scale; the Newmark run (fixed steps, a fixed-point iteration to 1e-8)
    within 1e-6 of each state's scale.  States are compared where they are physical coordinates:
    the Craig-Bampton basis is now fixed by the model (:func:`frbcas.system.fixed_interface_modes`),
    the reference's modal coordinates by the LAPACK of the machine that recorded it.  The reference
    holds its states in SI (converted once from the scaled units of the recording, whose time scale
    was the operating speed's), compared here in the model's scaled units."""
    ref = np.load(os.path.join(DATA, "isothermal_reference.npz"))
    m = TurbochargerModel(tc.updated({"thermal": "isothermal"}), grid=GRID, film_form="sx")
    assert m.thermal is None and m.n_x == ref["x"].size
    phys = _physical_states(m)
    si = m.state_scale
    ref = {k: ref[k] for k in ref.files}
    for k in ("x", "xa", "xb"):          # SI -> the model's scaled units
        ref[k] = ref[k] / si
    unit = [n.rsplit("_", 1)[-1] if "_" in n else "-" for n in m.output_names]

    def close(a, b, rtol, groups):
        for g in set(groups):
            sel = np.array([x == g for x in groups])
            scale = np.max(np.abs(b[..., sel])) or 1.0
            assert np.max(np.abs(a[..., sel] - b[..., sel])) <= rtol * scale, g

    eq = equilibrium(m)
    close(np.array(list(dict(eq).values())), ref["y"], 1e-9, unit)
    assert np.max(np.abs(eq.x[phys] - ref["x"][phys])) <= 1e-9 * np.max(np.abs(ref["x"]))
    from frbcas.steady import linearise
    ev = np.sort_complex(linearise(m, eq).eigenvalues)
    ev_ref = ref["ev"]
    matched = np.array([ev[np.argmin(np.abs(ev - z))] for z in ev_ref])
    assert np.max(np.abs(matched - ev_ref)) <= 1e-9 * np.max(np.abs(ev_ref))
    a = simulate(m, solver=IDASSolver(compiled=False), revolutions=2)
    fine = simulate(m, solver=IDASSolver(compiled=False, rtol=1e-8, atol=1e-8), revolutions=2)
    for now, fin, rec in ((a.y, fine.y, ref["ya"]), (a.x[:, phys], fine.x[:, phys], ref["xa"][:, phys])):
        tol = 3 * np.max(np.abs(now - fin), axis=0) + 1e-9 * np.maximum(np.max(np.abs(rec), axis=0), 1e-300)
        assert np.all(np.max(np.abs(now - rec), axis=0) <= tol)
    b = simulate(m, solver=NewmarkSolver(steps_per_rev=32), revolutions=1)
    scale = np.maximum(np.max(np.abs(ref["xb"][:, phys]), axis=0), 1e-300)
    assert np.all(np.max(np.abs(b.x[:, phys] - ref["xb"][:, phys]), axis=0) <= 1e-6 * scale)


def test_equilibrium_energy_closes_per_bearing(model):
    eq = equilibrium(model)
    o = dict(eq)
    for b in model.bearing_names:
        P = o[f"{b}_power_inner_W"] + o[f"{b}_power_outer_W"]
        out = o[f"{b}_Q_oil_inner_W"] + o[f"{b}_Q_oil_outer_W"] + o[f"{b}_Q_shaft_W"] + o[f"{b}_Q_housing_W"]
        # film dissipations + heat from the shaft (-Q_shaft) = oil + housing; the equilibrium's
        # heat residual is ~1e-9 W (rates below tol in 1 K/s x 10 J/K)
        assert out == pytest.approx(P, abs=1e-6)
        assert o[f"{b}_Q_ring_in_W"] == pytest.approx(o[f"{b}_Q_ring_out_W"], abs=1e-6)
        # the inner film runs hotter than the outer (its dissipation, starved feed)
        assert o[f"{b}_T_inner_C"] > o[f"{b}_T_outer_C"] > model.tc.oil.supply_temperature_C


def test_ring_speed_ratio_is_the_torque_balance_with_the_two_film_viscosities(model, tc):
    # no gravity, no unbalance: concentric films, the ring speed ratio is the Petroff torque balance
    # on the lands, 1 / (1 + (mu_o/mu_i)(a_o L_o / a_i L_i)(R_o/R_i)^3 (C_i/C_o))
    # (FloatingRingBearing.concentric_speed_ratio; tested against the land areas written out in
    # test_transient.py), here with mu_i, mu_o of the oil model (numpy) at the solved film
    # temperatures.  The hotter inner film makes the ring slower than at equal viscosities.
    p = model.default_parameters(gravity=0.0, unbalance_scale=0.0)
    o = dict(equilibrium(model, p))
    for k, b in enumerate(model.bearings):
        Ti, To = o[f"{b.name}_T_inner_C"], o[f"{b.name}_T_outer_C"]
        assert Ti > To + 10.0
        geo = b.parameter_values()
        geo[BIDX["inner_mu"]], geo[BIDX["outer_mu"]] = tc.oil.viscosity_Pas(Ti), tc.oil.viscosity_Pas(To)
        expected = b.concentric_speed_ratio(geo)
        assert o[f"{b.name}_ring_speed_ratio"] == pytest.approx(expected, rel=1e-6)
        geo[BIDX["inner_mu"]] = geo[BIDX["outer_mu"]]
        assert expected < b.concentric_speed_ratio(geo) - 0.03


def test_ring_speed_ratio_falls_with_speed(model):
    # the defining trend of thermal FRBs: the inner film heats up with speed (friction ~ speed^2)
    rat, Ti = [], []
    for rpm in (40e3, 80e3, 140e3):
        o = dict(equilibrium(model, model.default_parameters(rpm, unbalance_scale=0.0)))
        rat.append(o["compressor_ring_speed_ratio"])
        Ti.append(o["compressor_T_inner_C"])
    assert rat[0] > rat[1] > rat[2] and Ti[0] < Ti[1] < Ti[2]


def test_transient_energy_closes_and_temperatures_rise(model):
    # a run-up from the equilibrium at 60,000 rpm to 90,000 rpm in 20 ms: the film temperatures
    # follow the growing dissipation.  Energy: int (P - Q_shaft - Q_oil - Q_housing) dt over the
    # run = the heat stored in the ring and the films, C dT integrated by the trapezoidal rule
    # (C_r constant, the films' C(T) nearly so) -- an independent check of the rates IDAS
    # integrated against the outputs it reports
    sol = simulate(model, solver=IDASSolver(rtol=1e-8, atol=1e-9, compiled=False), runup=(60e3, 90e3, 0.02),
                   duration=0.02)
    bal = transient_energy_balance(model, sol)
    for b in model.bearing_names:
        Ti, Tr = sol[f"{b}_T_inner_C"], sol[f"{b}_T_ring_C"]
        # the inner film follows its dissipation within a few revolutions, the ring (1.5 s) lags;
        # the outer film's temperature also follows the whirl and is not monotonic
        assert Ti[-1] > Ti[0] + 5.0 and Tr[-1] > Tr[0]
        # trapezoidal rule over 16 points per revolution of smooth signals: net heat in = stored
        # within 1e-4 of it (measured 2e-6 and 5e-6), i.e. 2e-7 of the energy dissipated
        assert bal[b]["net_in_J"] == pytest.approx(bal[b]["stored_J"], rel=1e-4), bal[b]


def test_thermal_growth_changes_the_clearances(tc):
    # concentric films: hmin = the running clearance.  Inner: the ring bore (radius R_b at T_0)
    # grows by a_r R_b (T_r - T_0), the journal by a_s R_j (T_j - T_0); outer: the housing bore by
    # a_h R_h (T_h - T_0), the ring's outside by a_r R_o (T_r - T_0)
    g = tc.updated({"thermal.thermal_growth": True})
    m = TurbochargerModel(g, grid=GRID)
    o = dict(equilibrium(m, m.default_parameters(gravity=0.0, unbalance_scale=0.0)))
    th = g.thermal
    for b in g.bearings:
        Tr, Tj = o[f"{b.name}_T_ring_C"], b.journal_temperature_C or th.journal_temperature_C
        Th = b.housing_temperature_C or th.housing_temperature_C
        Rb, Ro = 0.5 * b.ring.inner_diameter_m, 0.5 * b.ring.outer_diameter_m
        Rj, Rh = 0.5 * b.journal_diameter_m, Ro + b.outer_film.clearance_m
        ci = Rb * (1 + b.ring.expansion_1K * (Tr - th.growth_reference_C)) - Rj * (1 + th.shaft_expansion_1K * (Tj - th.growth_reference_C))
        co = Rh * (1 + th.housing_expansion_1K * (Th - th.growth_reference_C)) - Ro * (1 + b.ring.expansion_1K * (Tr - th.growth_reference_C))
        assert o[f"{b.name}_hmin_inner_m"] == pytest.approx(ci, rel=1e-6)
        assert o[f"{b.name}_hmin_outer_m"] == pytest.approx(co, rel=1e-6)
        assert ci > b.inner_film.clearance_m and co < b.outer_film.clearance_m


def test_series_and_outputs_carry_the_thermal_columns(model):
    for b in model.bearing_names:
        for c in THERMAL_COLUMNS:
            assert f"{b}_{c}" in model.series_names
    assert model.state_names()[-3:] == ["turbine_thermal_T_inner", "turbine_thermal_T_outer", "turbine_thermal_T_ring"]
    assert model.layout.group_indices("thermal", 1, "T_ring") == [model.n_x - 1]


# ------------------------------------------------------------------------------------------------
# configuration


def test_thermal_config_toml_round_trip_and_shorthand(tc, tmp_path):
    path = tmp_path / "tc.toml"
    tc.to_toml(path)
    assert Turbocharger.from_toml(path) == tc
    assert tc.thermal.model == "lumped" and tc.bearings[1].journal_temperature_C == 150.0
    d = tc.to_dict()
    d["thermal"] = "isothermal"
    assert Turbocharger.from_dict(d).thermal.model == "isothermal"
    del d["thermal"]
    assert Turbocharger.from_dict(d).thermal.model == "isothermal"   # absent: fixed film temperatures


def test_thermal_config_errors_name_the_key(tc):
    with pytest.raises(ConfigError, match=r"thermal\.model.*'isothermal', 'lumped', 'adiabatic'"):
        tc.updated({"thermal.model": "thd"})
    with pytest.raises(ConfigError, match=r"bearings\[1\]\.journal_temperature_C.*-40, 250"):
        tc.updated({"bearings.turbine.journal_temperature_C": 400.0})
    with pytest.raises(ConfigError, match=r"thermal\.nusselt_inner"):
        tc.updated({"thermal.nusselt_inner": -1.0})
    with pytest.raises(ConfigError, match=r"thermal\.thermal_growth.*true or false"):
        tc.updated({"thermal.thermal_growth": 1})


def test_study_rows_and_figure5_carry_the_thermal_columns(model, tc, tmp_path):
    from frbcas import study
    rows = [study.working_point(model, tc, s) for s in (60e3, 110e3)]
    assert all(r["status"] == "ok" for r in rows)
    cols = study.columns(model.bearing_names, thermal=True)
    assert set(cols) == set(rows[0]) and "turbine_Q_shaft_W" in cols
    assert "turbine_T_inner_C" not in study.columns(model.bearing_names)     # isothermal studies unchanged
    eq = dict(equilibrium(model, model.default_parameters(110e3, unbalance_scale=0.0)))
    # the study's steady row is the equilibrium (its own start: same solution within Newton's tolerance)
    assert rows[1]["compressor_T_inner_C"] == pytest.approx(eq["compressor_T_inner_C"], abs=1e-6)
    assert rows[0]["compressor_T_inner_C"] < rows[1]["compressor_T_inner_C"]
    path = study.plot_speed_curves(rows, study.design_ratios(tc), tmp_path / "figure5.png")
    assert path is not None and path.stat().st_size > 0
