"""The state layout (frbcas.layout) and a state group appended through its rates hook.

The toy group is a first-order lag per bearing, y' = (P_inner - y) / TAU, following the inner
film's friction power P_inner (W).  It does not act back on the mechanics, so it has independent
closed forms: at the equilibrium y = P_inner, and from y(0) = 0 at a constant operating point
y(t) = P_inner (1 - exp(-t / TAU)).  The steady solver, IDAS, Newmark, the export and the
solution object must handle it from the layout alone.  Coarse 16x5 films: the closed forms hold
at any grid.
"""

import json
import warnings

import casadi as ca
import numpy as np
import pytest

from frbcas.solvers import IDASSolver, NewmarkSolver
from frbcas import layout as L
from frbcas.config import load_preset
from frbcas.film import OUT
from frbcas.integrate import simulate
from frbcas.steady import equilibrium, linearise
from frbcas.system import TurbochargerModel

GRID = (16, 5)
TAU = 2e-4       # s: lag time constant (a few output intervals at 110,000 rpm)
P_REF = 100.0    # W: one scaled unit of the lag state


def lag_rates(ctx):
    out = []
    for k in range(ctx.n_bearings):
        (y,) = ctx.si("lag", k)
        P = ctx.film_outputs[k][0][OUT["power"]]
        out.append((P - y) / TAU / (P_REF * ctx.omega_ref))
    return ca.vertcat(*out)


LAG = L.StateGroup("lag", ("power",), scale=(P_REF,), units=("W",),
                   descriptions=("lagged inner film power",), steady=("unknown",), rate_scale=(1.0,),
                   rates=lag_rates)


@pytest.fixture(scope="module")
def tc():
    # the ring alone after the rotor (the thermal state group is tested in test_thermal.py)
    return load_preset("table1").updated({"thermal": "isothermal"})


@pytest.fixture(scope="module")
def plain(tc):
    return TurbochargerModel(tc, grid=GRID)


@pytest.fixture(scope="module")
def lagged(tc):
    return TurbochargerModel(tc, grid=GRID, groups=(LAG,))


@pytest.fixture(scope="module")
def eqs(plain, lagged):
    return equilibrium(plain), equilibrium(lagged)


# ------------------------------------------------------------------------------------ layout alone


def test_ring_layout_is_the_documented_one(plain):
    lay = plain.layout
    nq = plain.n_q
    assert lay.n_x == 2 * nq + 6 * plain.n_bearings == plain.n_x
    for k in range(plain.n_bearings):
        assert lay.ring_slice(k) == slice(2 * nq + 6 * k, 2 * nq + 6 * k + 6)
        assert lay.ring_indices(k, "omega", "x") == [2 * nq + 6 * k + 4, 2 * nq + 6 * k]
    assert lay.names()[2 * nq:2 * nq + 6] == [f"compressor_ring_{f}" for f in L.RING_FIELDS]
    assert lay.steady_unknowns() == list(range(nq)) + [i for k in range(2) for i in lay.ring_indices(k, "x", "y", "omega")]
    assert lay.steady_residuals() == list(range(nq, 2 * nq)) + [
        i for k in range(2) for i in lay.ring_indices(k, "vx", "vy", "omega")]
    assert lay.frozen() == [lay.ring_indices(k, "phi")[0] for k in range(2)]
    sc = plain.scales
    # residual units: 1 g of acceleration, 1e3 rad/s^2 of ring spin rate, in scaled rates
    rs = lay.residual_scale(sc)
    assert rs[0] == pytest.approx(9.81 / sc.velocity / sc.omega, rel=1e-15)
    assert rs[nq + 2] == pytest.approx(1e3 / sc.omega ** 2, rel=1e-15)
    par = plain.parameters
    assert par.n_p == plain.n_p and par.names() == plain.parameter_names()
    assert par.index("turbine_outer_clearance") == par.bearing_index("turbine", "outer_clearance") \
        == par.bearing_index(1, "outer_clearance")
    with pytest.raises(KeyError, match="no bearing parameter"):
        par.bearing_index("turbine", "clearance")


def test_variable_size_blocks_per_bearing():
    # two blocks per bearing of different sizes (a film content per FD node of each film)
    content = L.StateGroup("content", ("inner", "outer"), sizes=((3, 2), (4, 1)), steady=("unknown", "unknown"))
    thermal = L.StateGroup("thermal", ("T_inner", "T_outer", "T_ring"), scale=(50.0,) * 3)
    lay = L.StateLayout(2, ["a", "b"]).with_group(content).with_group(thermal)
    base = 4 + 12
    assert lay.n_x == base + 10 + 6
    assert lay.group_indices("content", 0, "outer") == [base + 3, base + 4]
    assert lay.group_indices("content", "b", "inner") == list(range(base + 5, base + 9))
    assert lay.group_slice("content") == slice(base, base + 10)
    assert lay.group_indices("thermal", 1, "T_ring") == [base + 10 + 5]
    names = lay.names()
    assert names[base:base + 3] == ["a_content_inner0", "a_content_inner1", "a_content_inner2"]
    assert names[-1] == "b_thermal_T_ring" and len(names) == lay.n_x == len(set(names))
    sc = type("S", (), {"length": 1e-5, "velocity": 0.1, "omega": 1e4})()
    assert np.all(lay.scale(sc)[-6:] == 50.0) and np.all(lay.scale(sc)[base:base + 10] == 1.0)
    # every content and thermal entry is a steady unknown with its own rate as residual
    extra = list(range(base, lay.n_x))
    assert lay.steady_unknowns()[-16:] == extra and lay.steady_residuals()[-16:] == extra
    pos, vel, first, (ii, isrc) = lay.newmark_partition()
    assert sorted(np.r_[pos, vel, first].tolist()) == list(range(lay.n_x))
    assert first[-16:].tolist() == extra
    assert [first[i] for i in ii] == [lay.ring_indices(k, "phi")[0] for k in range(2)]
    assert [first[i] for i in isrc] == [lay.ring_indices(k, "omega")[0] for k in range(2)]


def test_bad_groups_are_refused(tc):
    with pytest.raises(ValueError, match="one entry per field"):
        L.StateGroup("g", ("a", "b"), scale=(1.0,))
    with pytest.raises(ValueError, match="steady roles"):
        L.StateGroup("g", ("a",), steady=("solved",))
    with pytest.raises(ValueError, match="sizes"):
        L.StateLayout(1, ["a", "b"]).with_group(L.StateGroup("g", ("a",), sizes=((2,),)))
    with pytest.raises(ValueError, match="rates hook"):
        TurbochargerModel(tc, grid=GRID, groups=(L.StateGroup("g", ("a",)),))
    bad = L.StateGroup("g", ("a",), rates=lambda ctx: ca.SX.zeros(3))
    with pytest.raises(ValueError, match="rates returned 3x1"):
        TurbochargerModel(tc, grid=GRID, groups=(bad,))


# ------------------------------------------------------------------------------------ appended group


def test_appended_group_is_solved_by_the_equilibrium(plain, lagged, eqs):
    e0, e1 = eqs
    n = plain.n_x
    assert lagged.n_x == n + 2 and lagged.state_names()[n:] == ["compressor_lag_power", "turbine_lag_power"]
    # closed form: y = P_inner at the equilibrium (1e-9 relative: the Newton tolerance is 1e-10 g
    # on the accelerations and 1e-10 W/s x TAU... on the lag, well below)
    for k, b in enumerate(lagged.bearing_names):
        y = e1.x[lagged.layout.group_indices("lag", k)[0]] * P_REF
        assert y == pytest.approx(e1[f"{b}_power_inner_W"], rel=1e-9)
    # the lag does not act back: the mechanics is the plain model's (same Newton tolerance)
    assert np.allclose(e1.x[:n], e0.x, rtol=0, atol=1e-9)
    # linearisation: the plain eigenvalues plus one real -1/TAU per bearing
    ev0 = linearise(plain, e0).eigenvalues
    ev1 = linearise(lagged, e1).eigenvalues
    lag = ev1[np.abs(ev1 + 1 / TAU) < 1e-6 / TAU]
    assert lag.size == 2
    rest = np.sort_complex(ev1[np.abs(ev1 + 1 / TAU) >= 1e-6 / TAU])
    assert np.allclose(rest, np.sort_complex(ev0), rtol=1e-7)


@pytest.mark.parametrize("integrator", ["idas", "newmark"])
def test_appended_group_is_integrated(lagged, eqs, integrator):
    # from the equilibrium without unbalance (a constant operating point) with the lag at 0:
    # y(t) = P (1 - exp(-t / TAU)).  IDAS at rtol 1e-8: 1e-6 of P; Newmark (trapezoidal rule,
    # h / TAU = 0.04 at 64 steps per revolution, error ~ (h/TAU)^2 / 12 of P): 3e-4 of P.
    _, e1 = eqs
    x0 = e1.x.copy()
    idx = [lagged.layout.group_indices("lag", k)[0] for k in range(2)]
    x0[idx] = 0.0
    solver = (IDASSolver(rtol=1e-8, atol=1e-8, compiled=False) if integrator == "idas"
              else NewmarkSolver(steps_per_rev=64, compiled=False))
    sol = simulate(lagged, solver=solver, revolutions=2, unbalance_scale=0.0, x0=x0)
    assert sol.status == "ok" and sol.x.shape == (sol.t.size, lagged.n_x)
    tol = 1e-6 if integrator == "idas" else 3e-4
    for k, b in enumerate(lagged.bearing_names):
        P = e1[f"{b}_power_inner_W"]
        y = sol.x[:, idx[k]] * P_REF
        # the input drifts slightly (the equilibrium is left by the slow growth of its round-off
        # error): the lag differs from the constant-input closed form by at most that drift
        drift = np.max(np.abs(sol[f"{b}_power_inner_W"] - P))
        assert drift < 1e-4 * P   # the closed form stays a sharp test (measured 3e-5)
        assert np.max(np.abs(y - P * (1 - np.exp(-sol.t / TAU)))) < tol * P + drift


def test_appended_group_is_exported(lagged, eqs, tmp_path):
    from frbcas import export as E
    E.export_model(lagged, tmp_path, compile=False)
    man = json.loads((tmp_path / "manifest.json").read_text())
    states = man["states"]
    assert len(states) == lagged.n_x
    assert states[-1]["name"] == "turbine_lag_power" and states[-1]["unit"] == "W"
    assert states[-1]["scale"] == P_REF and "lagged inner film power" in states[-1]["description"]
    lay = E.steady_layout(lagged)
    assert lay["unknown_state"][-2:] == [lagged.n_x - 2, lagged.n_x - 1]
    # the exported steady residual vanishes at the exported point (the equilibrium), lag rows too
    fns = E.build_functions(lagged)
    pt = E.initial_point(lagged)
    r = np.asarray(fns["frb_steady_residual"](pt.w, pt.phi, pt.p, pt.t)).ravel()
    rs = lagged.layout.residual_scale(lagged.scales)
    assert np.max(np.abs(r / rs)) < 1e-8


def test_solution_store_keeps_the_group(lagged, eqs, tmp_path):
    from frbcas.solution import TransientSolution
    _, e1 = eqs
    sol = simulate(lagged, solver=IDASSolver(compiled=False), revolutions=1, unbalance_scale=0.0, x0=e1.x,
                   out_dir=str(tmp_path))
    back = TransientSolution.open(lagged, str(tmp_path / "run.h5"))
    assert back.x.shape == (sol.t.size, lagged.n_x) and np.array_equal(back.x, sol.x)
    back.store.close()


# ------------------------------------------------------------------------------------ moved names


@pytest.mark.parametrize("module, name, new", [
    ("frbcas.system", "speed_schedule", L.speed_schedule),
    ("frbcas.system", "PIDX", L.PIDX),
    ("frbcas.system", "PARAMS", L.PARAMS),
    ("frbcas.system", "N_GLOBAL", L.N_GLOBAL),
    ("frbcas.solution", "BEARING_COLUMNS", L.BEARING_COLUMNS),
    ("frbcas.newmark", "TransientError", None),
])
def test_moved_names_warn_from_their_old_place(module, name, new):
    import importlib

    from frbcas import events
    mod = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=f"{name} moved to frbcas"):
        obj = getattr(mod, name)
    assert obj is (new if new is not None else events.TransientError)
    with pytest.raises(AttributeError):
        getattr(mod, "no_such_name")


def test_kept_names_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from frbcas.integrate import FilmBreakdownError, TransientError, state_jacobian  # noqa: F401
        from frbcas.steady import _functions, _residual_index, _unknown_index, equilibrium  # noqa: F401
        from frbcas.system import TurbochargerModel, grid_tag, normalise_grid  # noqa: F401
    from frbcas import events
    assert TransientError is events.TransientError and FilmBreakdownError is events.FilmBreakdownError


def test_functions_are_owned_by_model_functions(plain):
    # every derived function lives in model.functions; nothing else is stored on the model
    f = plain.functions
    assert plain.functions is f
    assert f.state_jacobian is f.state_jacobian and f.steady is f.steady
    from frbcas.steady import _functions
    assert _functions(plain) is f.steady[0]
    simulate(plain, solver=IDASSolver(compiled=False), revolutions=0.5, unbalance_scale=0.0)
    assert len(f.integrators) == 1 and f.rhs_instructions > 0
    allowed = {"functions"}
    assert not {k for k in vars(plain) if k.startswith("_")} - allowed


def test_parameter_entries_are_described_by_the_parameter_layout():
    """Every entry of p is named back by ParameterLayout.describe_entry (the export's manifest reads
    it): global entries first, then each bearing's design parameters in BEARING_PARAMS order."""
    from frbcas.ring import BEARING_PARAMS
    P = L.ParameterLayout(["compressor", "turbine"])
    names = P.names()
    assert len(names) == P.n_p == len(L.PARAMS) + 2 * len(BEARING_PARAMS)
    for i, nm in enumerate(names):
        k, name = P.describe_entry(i)
        if k is None:
            assert nm == name and P.index(name) == i
        else:
            assert nm == f"{P.bearing_names[k]}_{name}" and P.bearing_index(k, name) == i
    for bad in (-1, P.n_p):
        with pytest.raises(IndexError, match="parameter"):
            P.describe_entry(bad)
