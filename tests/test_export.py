"""Tests of the model export (frbcas.export, scripts/export_jacobian.py).

Models: the Table 1 turbocharger with FD films on an 8 x 5 grid (the export's correctness does not
depend on the grid resolution; a coarse grid keeps the generated C small: 0.9 MB, a few seconds
to compile at -O0).  The algebraic formulation exercises every block (x, z, xdot); the
eliminated one is checked against frbcas.steady.  The library of the tests is compiled at -O0 to
keep the suite fast: without -ffast-math every optimisation level performs the same IEEE
operations in the same order, so the agreement tested here holds for -O1/-O2 too.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import scipy.io
import tomli_w

from frbcas import export as E
from frbcas.compile import CompileError
from frbcas.config import load_preset
from frbcas.steady import _functions as steady_functions
from frbcas.system import TurbochargerModel

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import export_jacobian  # noqa: E402

GRID = (16, 5)
GRID_ARG = "16x5"


def _cc_available() -> bool:
    try:
        E.find_compiler()
        return True
    except CompileError:
        return False


@pytest.fixture(scope="module")
def alg(tmp_path_factory):
    """Export (through the script) of the algebraic formulation, compiled at -O0."""
    out = tmp_path_factory.mktemp("export_alg")
    args = ["--out", str(out), "--grid", GRID_ARG, "--formulation", "algebraic", "--opt-level", "0"]
    if not _cc_available():
        args.append("--no-compile")
    assert export_jacobian.main(args) == 0
    model = TurbochargerModel(load_preset("table1"), film="fd", grid=GRID, formulation="algebraic")
    fns = E.build_functions(model)
    manifest = json.loads((out / "manifest.json").read_text())
    ini = manifest["initial"]
    point = E.Point(x=np.array(ini["x"]), z=np.array(ini["z"]), p=np.array(ini["p"]), t=ini["t"],
                    xdot_consistent=np.array(ini["xdot_consistent"]), w=np.array(ini["w"]),
                    phi=np.array(ini["phi"]), alpha=ini["alpha"])
    return {"out": out, "model": model, "fns": fns, "manifest": manifest, "point": point}


@pytest.fixture(scope="module")
def elim():
    model = TurbochargerModel(load_preset("table1"), film="fd", grid=GRID, formulation="eliminated")
    return {"model": model, "fns": E.build_functions(model), "point": E.initial_point(model)}


def _perturbed(point: E.Point, seed=1) -> E.Point:
    """A generic point (off equilibrium, nonzero velocities) so that no output is trivially 0."""
    rng = np.random.default_rng(seed)
    x = point.x + 0.05 * rng.standard_normal(point.x.size)       # 5% of a clearance / of c omega_ref
    z = point.z * (1 + 0.05 * rng.standard_normal(point.z.size))
    xdot = 0.1 * rng.standard_normal(point.x.size)
    return E.Point(x=x, z=z, p=point.p, t=0.3, xdot_consistent=xdot, w=point.w * (1 + 0.02 * rng.standard_normal(point.w.size)),
                   phi=point.phi + 0.4, alpha=2.5)


def _eval(f, args):
    return [np.asarray(r.full()) for r in f.call([ca.DM(np.atleast_1d(a)) for a in args])]


def _rel_err(a, b):
    scale = max(float(np.max(np.abs(b))), 1e-300) if b.size else 1.0
    return float(np.max(np.abs(a - b))) / scale if b.size else 0.0


# ----------------------------------------------------------------------------- round trips

def test_casadi_files_agree_with_in_memory_functions(alg):
    """Function.load of every .casadi file gives the in-memory values to 1e-12 (norm-wise relative)."""
    loaded = E.load_functions(alg["out"])
    pt = _perturbed(alg["point"])
    for name in E.FUNCTION_NAMES:
        f, g = alg["fns"][name], loaded[name]
        assert g.name_in() == f.name_in() and g.name_out() == f.name_out()
        _assert_same_function(f, g, pt, name)


def _assert_same_function(f, g, pt, name):
    """Same output sparsities and values to 1e-12 relative at the perturbed point."""
    for k in range(f.n_out()):
        assert g.sparsity_out(k) == f.sparsity_out(k), (name, k)
    for a, b in zip(_eval(g, pt.inputs(name, xdot=pt.xdot_consistent)),
                    _eval(f, pt.inputs(name, xdot=pt.xdot_consistent))):
        assert _rel_err(a, b) <= 1e-12, name


@pytest.mark.skipif(not _cc_available(), reason="no C compiler")
def test_compiled_library_agrees_with_in_memory_functions(alg):
    lib = alg["out"] / f"lib{E.LIBRARY_BASENAME}.so"
    assert lib.is_file()
    pt = _perturbed(alg["point"], seed=2)
    for name in E.FUNCTION_NAMES:
        _assert_same_function(alg["fns"][name], ca.external(name, str(lib)), pt, name)


@pytest.mark.skipif(not _cc_available(), reason="no C compiler")
def test_c_checksum_program_matches_python(alg):
    """The C program (generated code only) reproduces Python's checksums and every nonzero.

    Sums: C uses Neumaier-compensated summation, Python math.fsum (correctly rounded), so they
    agree to a few ulp of sum |v| whatever the order; the tolerance 1e-12 sum|v| leaves room for
    the last-bit differences of the elementwise values (tested separately to 1e-12).
    """
    c = E.run_checksum_program(alg["out"], verbose=True)
    py = E.checksums(alg["fns"], alg["point"])
    assert set(py) <= set(c)
    ref = alg["manifest"]["reference_checksums"]
    assert set(ref) == set(py)
    for key, (n, s, sa, sq) in py.items():   # the manifest's numbers, from the exporting process
        assert ref[key]["nnz"] == n and abs(ref[key]["sum"] - s) <= 1e-12 * max(sa, 1e-300), key
    for key, (n, s, sa, sq) in py.items():
        cn, cs, csa, csq = c[key]
        assert cn == n, key
        assert abs(cs - s) <= 1e-12 * max(sa, 1e-300), key
        assert abs(csa - sa) <= 1e-12 * max(sa, 1e-300), key
        assert abs(csq - sq) <= 1e-12 * max(sq, 1e-300), key
        name, out = key.split(":")
        f = alg["fns"][name]
        k = f.name_out().index(out)
        ref = E._values(f, alg["point"].inputs(name))[k]
        vals = np.array(c[key + "#values"])
        assert vals.size == ref.size
        assert np.max(np.abs(vals - ref), initial=0.0) <= 1e-12 * max(np.max(np.abs(ref), initial=0.0), 1e-300), key
    # the residual checksum is not trivial: the ring-angle rows carry Omega_r / omega_ref
    assert py["frb_dae_residual:F"][2] > 0.1


# ----------------------------------------------------------------------------- derivatives

def _central_jacobian(fun, v, h):
    cols = []
    for j in range(v.size):
        e = np.zeros(v.size)
        e[j] = h
        cols.append((fun(v + e) - fun(v - e)) / (2 * h))
    return np.array(cols).T


def test_jacobians_agree_with_central_differences(alg):
    """dF/dxdot, dF/dx, dF/dz and dr/dw against central differences, h = 1e-5.

    The exported variables are O(0.1-1) for x (positions in clearances, spins by omega_ref) and
    O(1e-3-1e-2) for z (pressures by p_ref), where the smoothed cavitation of the algebraic
    balances is strongly curved.  Central differences then err by O(h^2) truncation plus
    O(eps |F| / h) rounding; measured (largest error / largest entry) at this point:
    dF/dx 4e-11, 2e-12, 2e-11 and dF/dz 4e-7, 4e-9, 4e-11 for h = 1e-4, 1e-5, 1e-6 (the h^2
    decay of the truncation error), so h = 1e-5 with tolerance 1e-6 has a margin of 250 and still
    catches any wrong or missing entry (those are O(1e-3..1) of the largest entry).
    """
    fns, pt = alg["fns"], _perturbed(alg["point"], seed=3)
    F = fns["frb_dae_residual"]
    dxd, dx, dz = (np.asarray(m.full()) for m in fns["frb_dae_jacobian"](pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t))
    h = 1e-5

    def res(xd, x, z):
        return np.asarray(F(xd, x, z, pt.p, pt.t)).ravel()

    for name, J, fun, v in (("dF_dxdot", dxd, lambda v: res(v, pt.x, pt.z), pt.xdot_consistent),
                            ("dF_dx", dx, lambda v: res(pt.xdot_consistent, v, pt.z), pt.x),
                            ("dF_dz", dz, lambda v: res(pt.xdot_consistent, pt.x, v), pt.z)):
        Jfd = _central_jacobian(fun, v, h)
        assert _rel_err(J, Jfd) < 1e-6, name
    r = fns["frb_steady_residual"]
    dr = np.asarray(fns["frb_steady_jacobian"](pt.w, pt.phi, pt.p, pt.t).full())
    Jfd = _central_jacobian(lambda v: np.asarray(r(v, pt.phi, pt.p, pt.t)).ravel(), pt.w, h)
    assert _rel_err(dr, Jfd) < 1e-6


def test_iteration_matrix_is_alpha_dxdot_plus_dx_and_dz(alg):
    """J = [alpha dF/dxdot + dF/dx, dF/dz] (exact: the same AD values combined)."""
    fns, pt = alg["fns"], _perturbed(alg["point"], seed=4)
    dxd, dx, dz = (np.asarray(m.full()) for m in fns["frb_dae_jacobian"](pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t))
    J = np.asarray(fns["frb_dae_iteration_matrix"](pt.alpha, pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t).full())
    assert np.array_equal(J, np.hstack([pt.alpha * dxd + dx, dz]))
    nx = alg["model"].n_x
    assert np.array_equal(dxd, np.vstack([np.eye(nx), np.zeros((alg["model"].n_algebraic, nx))]))


def test_steady_residual_is_that_of_frbcas_steady(elim):
    """Eliminated formulation: same residual and Jacobian as frbcas.steady, ~0 at its equilibrium."""
    model, fns, pt = elim["model"], elim["fns"], elim["point"]
    r_ref, J_ref = (np.asarray(v) for v in steady_functions(model)(pt.w, pt.x, pt.p))
    r = np.asarray(fns["frb_steady_residual"](pt.w, pt.phi, pt.p, 0.0))
    J = np.asarray(fns["frb_steady_jacobian"](pt.w, pt.phi, pt.p, 0.0))
    # the export is the SX form (banded LDL^T in the graph), frbcas.steady the loop form (sparse
    # LDL^T, another summation order): equal to round-off, 1e-12 g in scaled accelerations
    sc = model.scales
    assert np.max(np.abs(r - r_ref)) < 1e-12 * 9.81 / (sc.velocity * sc.omega)
    # the two Jacobians come from different derivatives (AD through the full dF/dx here, the
    # implicit-function chain rule there)
    assert _rel_err(J, J_ref) < 1e-12
    # equilibrium: accelerations below 1e-10 g (frbcas.steady's tolerance), scaled units
    assert np.max(np.abs(r)) < 1e-10 * 9.81 / (sc.velocity * sc.omega)


def test_consistent_initial_state(alg):
    """F(xdot0, x0, z0) = 0: xdot0 = rhs, z0 solves the film balances."""
    fns, pt = alg["fns"], alg["point"]
    F = np.asarray(fns["frb_dae_residual"](pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t)).ravel()
    assert np.max(np.abs(F)) < 1e-12
    r = np.asarray(fns["frb_steady_residual"](pt.w, pt.phi, pt.p, pt.t)).ravel()
    assert np.max(np.abs(r)) < 1e-12


# ----------------------------------------------------------------------------- manifest

def test_manifest_covers_every_index_once(alg):
    m, model = alg["manifest"], alg["model"]
    sizes = {"states": model.n_x, "algebraic": model.n_algebraic, "parameters": model.n_p,
             "outputs": len(model.output_names), "residuals": model.n_x + model.n_algebraic}
    for key, n in sizes.items():
        entries = m[key]
        assert sorted(e["index"] for e in entries) == list(range(n)), key
        names = [e["name"] for e in entries]
        assert len(set(names)) == n, key
        for e in entries:
            assert e["unit"], (key, e)
            if "scale" in e:
                assert e["scale"] > 0 and np.isfinite(e["scale"]), (key, e)
    assert [e["name"] for e in m["states"]] == model.state_names()
    assert [e["name"] for e in m["parameters"]] == model.parameter_names()
    assert [e["name"] for e in m["outputs"]] == model.output_names
    assert np.allclose([e["scale"] for e in m["states"]], model.state_scale, rtol=1e-15, atol=0)
    # film pressure scale p_ref = 6 mu omega_ref (R/c)^2 of each film at the exported parameters
    b = model.bearings[0]
    i = model.bearing_parameter_index(b.name, "inner_mu")
    R, c = (m["initial"]["p"][model.bearing_parameter_index(b.name, k)] for k in ("inner_radius", "inner_clearance"))
    assert m["algebraic"][0]["scale"] == pytest.approx(6 * m["initial"]["p"][i] * b.inner.omega_ref * (R / c) ** 2, rel=1e-14)
    st = m["steady"]
    assert sorted(e["index"] for e in st["unknowns"]) == list(range(m["model"]["n_w"]))
    assert sorted(e["index"] for e in st["residuals"]) == list(range(m["model"]["n_w"]))
    # every fixed or unknown state of the steady residual appears exactly once
    covered = [e["of_index"] for e in st["unknowns"] if e["kind"] == "state"] + \
              [e["of_state"] for e in st["fixed"]["phi"]] + st["fixed"]["zero_velocity_states"]
    assert sorted(covered) == list(range(model.n_x))
    ini = m["initial"]
    assert len(ini["x"]) == model.n_x and len(ini["z"]) == model.n_algebraic and len(ini["p"]) == model.n_p
    assert m["model"]["grid"] == f"{GRID[0]}x{GRID[1]}" and m["model"]["film"] == "fd"
    assert m["versions"]["casadi"] == ca.__version__


def test_sparsity_files_match_functions(alg):
    for entry in alg["manifest"]["functions"]:
        f = alg["fns"][entry["name"]]
        assert (alg["out"] / entry["file"]).is_file()
        for k, o in enumerate(entry["outputs"]):
            sp = f.sparsity_out(k)
            A = scipy.io.mmread(alg["out"] / o["sparsity_file"])
            assert A.shape == (sp.size1(), sp.size2())
            r, c = sp.get_triplet()
            A = A.tocoo()
            assert sorted(zip(A.row.tolist(), A.col.tolist())) == sorted(zip(r, c)), o["sparsity_file"]


# ----------------------------------------------------------------------------- errors

def _bad_toml(tmp_path, mutate) -> Path:
    d = load_preset("table1").to_dict()
    mutate(d)
    path = tmp_path / "bad.toml"
    path.write_bytes(tomli_w.dumps(d).encode())
    return path


def test_negative_clearance_fails_naming_the_key(tmp_path, capsys):
    path = _bad_toml(tmp_path, lambda d: d["bearings"][0]["inner_film"].__setitem__("clearance_m", -1e-5))
    rc = export_jacobian.main(["--config", str(path), "--out", str(tmp_path / "o"), "--no-compile"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "bearings[0].inner_film.clearance_m" in err and "-1e-05" in err
    assert not (tmp_path / "o").exists()


def test_unknown_key_fails_naming_the_key(tmp_path, capsys):
    path = _bad_toml(tmp_path, lambda d: d["oil"].__setitem__("viscosity_typo", 1.0))
    rc = export_jacobian.main(["--config", str(path), "--out", str(tmp_path / "o"), "--no-compile"])
    err = capsys.readouterr().err
    assert rc == 2 and "viscosity_typo" in err and "unknown key" in err


def test_bad_options_fail_clearly(tmp_path, capsys):
    with pytest.raises(SystemExit):
        export_jacobian.main(["--out", str(tmp_path), "--grid", "8by5"])
    assert "expected NTHETAxNZ" in capsys.readouterr().err
    rc = export_jacobian.main(["--out", str(tmp_path), "--film", "short", "--formulation", "algebraic"])
    assert rc == 2 and "short-bearing and map films have no pressure unknowns" in capsys.readouterr().err


def test_missing_compiler_is_reported(tmp_path, capsys, monkeypatch, elim):
    with pytest.raises(CompileError, match="not found"):
        E.export_model(elim["model"], tmp_path / "a", point=elim["point"], cc="/nonexistent/cc")
    # everything but the library is written, and the manifest records why
    m = json.loads((tmp_path / "a" / "manifest.json").read_text())
    assert "not found" in m["compiler"]["error"]
    assert (tmp_path / "a" / "frbcas_model.c").is_file() and (tmp_path / "a" / "frb_dae_jacobian.casadi").is_file()
    assert not (tmp_path / "a" / "libfrbcas_model.so").exists()
    monkeypatch.setenv("CC", "/nonexistent/cc")
    with pytest.raises(CompileError, match=r"\$CC"):
        E.find_compiler()
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.delenv("CC")
    with pytest.raises(CompileError, match="no C compiler found"):
        E.find_compiler()


def test_short_film_export_functions():
    """Short-bearing films (eliminated, no z): steady residual ~0 at the exported equilibrium and
    dF/dx against central differences (h = 1e-6, tolerance 1e-6: the films' 32-angle rule makes the
    smoothed cavitation kinks sharper per node, so the central-difference error, which falls as h^2,
    is 6e-6 at h = 1e-5 and 6e-8 at h = 1e-6)."""
    model = TurbochargerModel(load_preset("table1"), film="short")
    fns, pt0 = E.build_functions(model), E.initial_point(model)
    sc = model.scales
    r = np.asarray(fns["frb_steady_residual"](pt0.w, pt0.phi, pt0.p, 0.0))
    assert np.max(np.abs(r)) < 1e-10 * 9.81 / (sc.velocity * sc.omega)
    pt = _perturbed(pt0, seed=5)
    F = fns["frb_dae_residual"]
    dx = np.asarray(fns["frb_dae_jacobian"](pt.xdot_consistent, pt.x, pt.z, pt.p, pt.t)[1].full())
    Jfd = _central_jacobian(lambda v: np.asarray(F(pt.xdot_consistent, v, pt.z, pt.p, pt.t)).ravel(), pt.x, 1e-6)
    assert _rel_err(dx, Jfd) < 1e-6
