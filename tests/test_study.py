"""Working points and the parameter study (frbcas.study, scripts/parameter_study.py).

Coarse film grid (24 x 7): these tests check trends, bookkeeping and executors, not grid
convergence (the grid study is scripts/grid_study.py).
"""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from frbcas import study
from frbcas.config import load_preset
from frbcas.system import TurbochargerModel

GRID = (24, 7)
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tc():
    # fixed film viscosities: the Petroff and Poiseuille scalings below hold at fixed temperature
    # (the thermal study is tested in test_thermal.py)
    return load_preset("table1").updated({"thermal": "isothermal"})


@pytest.fixture(scope="module")
def spec(tc):
    return study.ModelSpec(tc, grid=GRID)


@pytest.fixture(scope="module")
def model(spec):
    return study.cached_model(spec)


def _pts(tc, **kw):
    kw.setdefault("curve_speeds", ())
    return study.study_points(tc, **kw)


# ------------------------------------------------------------------------------------------ design


def test_design_variant_holds_journal_and_inner_film_fixed(tc):
    base = study.design_ratios(tc)
    assert base["diameter_ratio"] == pytest.approx(22.1 / 14.5, rel=1e-12)
    assert base["clearance_ratio"] == pytest.approx(40.5 / 18.5, rel=1e-12)
    v = study.design_variant(tc, diameter_ratio=1.65, length_ratio=1.5, clearance_ratio=2.5)
    r = study.design_ratios(v)
    assert r == pytest.approx({"diameter_ratio": 1.65, "length_ratio": 1.5, "clearance_ratio": 2.5}, rel=1e-12)
    for b0, b1 in zip(tc.bearings, v.bearings):
        assert b1.journal_diameter_m == b0.journal_diameter_m
        assert b1.inner_film.clearance_m == b0.inner_film.clearance_m
        assert b1.inner_film.length_m == b0.inner_film.length_m
        assert b1.ring.inner_diameter_m == b0.ring.inner_diameter_m
        # ring mass scales with its volume (annulus area x outer length)
        vol = ((1.65 * 14.5e-3) ** 2 - 14.5e-3 ** 2) * 1.5 * 8.5e-3 / ((22.1e-3 ** 2 - 14.5e-3 ** 2) * 10.2e-3)
        assert b1.ring_mass_kg == pytest.approx(b0.ring_mass_kg * vol, rel=1e-12)


@pytest.mark.parametrize("kw, name", [({"diameter_ratio": 1.0}, "diameter_ratio"),
                                      ({"length_ratio": -1.0}, "length_ratio"),
                                      ({"clearance_ratio": float("nan")}, "clearance_ratio")])
def test_design_variant_rejects_bad_ratios(tc, kw, name):
    with pytest.raises(ValueError, match=name):
        study.design_variant(tc, **kw)


def test_working_point_rejects_bad_inputs(model):
    with pytest.raises(ValueError, match="mode"):
        study.working_point(model, None, 60e3, mode="quasi")
    with pytest.raises(ValueError, match="speed_rpm"):
        study.working_point(model, None, 0.0)
    with pytest.raises(ValueError, match="supply_pressure"):
        study.working_point(model, None, 60e3, supply_pressure=-1.0)


def test_study_points_one_at_a_time_and_factorial(tc):
    pts = _pts(tc, ratio="all", points=3)
    base = study.design_ratios(tc)
    # 3 values + the Table 1 value per ratio, the Table 1 point shared by the three sweeps
    assert len(pts) == 3 * 4 - 2
    for p in pts:
        off = [c for c in base if getattr(p, c) != base[c]]
        assert len(off) <= 1
    fac = _pts(tc, ratio="all", points=2, factorial=True)
    assert len(fac) == 3 ** 3
    with pytest.raises(ValueError, match="ratio"):
        _pts(tc, ratio="viscosity")
    with pytest.raises(ValueError, match="points"):
        _pts(tc, ratio="length", points=1)


# ------------------------------------------------------------------------------------------ physics


def test_working_point_row_is_complete_and_consistent(model, tc):
    row = study.working_point(model, tc, 110e3)
    assert row["status"] == "ok", row["reason"]
    assert set(row) == set(study.columns(model.bearing_names))
    for b in model.bearing_names:
        for f in study.FILMS:
            # Gumbel films conserve mass: supply inflow = side leakage (discrete balance, round-off)
            q = row[f"{b}_flow_supply_{f}_m3s"]
            assert q == pytest.approx(row[f"{b}_flow_side0_{f}_m3s"] + row[f"{b}_flow_side1_{f}_m3s"],
                                      rel=1e-9, abs=1e-15)
            assert 0 < row[f"{b}_hmin_{f}_m"] <= row[f"{b}_outer_clearance_m"] if f == "outer" else True
            assert row[f"{b}_power_{f}_W"] > 0
        assert 0 < row[f"{b}_ring_speed_ratio"] < 1
    # the Table 1 rotor whirls (FRB oil whirl): the margin is reported as it is, sub-synchronous
    assert row["max_real_1s"] > 0 and row["stable"] == 0.0
    assert 0 < row["whirl_ratio"] < 0.5


def test_friction_power_grows_with_speed(model, tc):
    rows = [study.working_point(model, tc, s) for s in (40e3, 80e3, 120e3)]
    assert all(r["status"] == "ok" for r in rows)
    for b in model.bearing_names:
        for key in (f"{b}_power_inner_W", f"{b}_power_outer_W", f"{b}_power_W"):
            p = [r[key] for r in rows]
            assert p[0] < p[1] < p[2], key
        # Petroff: loss ~ mu Omega^2 at fixed viscosity and ring speed ratio, so doubling the speed
        # gives ~4x; the ring speed ratio and eccentricities shift a little (bounds +-15%)
        assert 3.4 < rows[1][f"{b}_power_W"] / rows[0][f"{b}_power_W"] < 4.6


def test_oil_flow_grows_with_supply_pressure(model, tc):
    # 60,000 rpm: the ring holes' centrifugal pressure rise is below the supply, so the inner feed flows
    rows = [study.working_point(model, tc, 60e3, supply_pressure=ps) for ps in (2e5, 3e5, 4e5)]
    for b in model.bearing_names:
        for f in study.FILMS:
            q = [r[f"{b}_flow_supply_{f}_m3s"] for r in rows]
            assert q[0] < q[1] < q[2], (b, f)
        # the outer film is pressure fed from a groove: its side flow is the Poiseuille flow, linear
        # in p_s (the hydrodynamic pressure adds a part nearly independent of p_s): within 10% of
        # proportional
        qo = [r[f"{b}_flow_supply_outer_m3s"] for r in rows]
        assert qo[2] / qo[0] == pytest.approx(2.0, rel=0.1)


def test_oil_flow_grows_with_clearance(model, tc):
    crs = (1.8, 2.2, 2.6)
    rows = [study.working_point(model, study.design_variant(tc, clearance_ratio=c), 110e3) for c in crs]
    for b in model.bearing_names:
        q = [r[f"{b}_flow_supply_outer_m3s"] for r in rows]
        assert q[0] < q[1] < q[2]
        tot = [r[f"{b}_flow_m3s"] for r in rows]
        assert tot[0] < tot[1] < tot[2]
        # Poiseuille side flow ~ C_o^3: the log-log slope between 1.8 and 2.6 within 2.5-3.5 (the
        # eccentricity changes the film's mean h^3 a little)
        slope = math.log(q[2] / q[0]) / math.log(crs[2] / crs[0])
        assert 2.5 < slope < 3.5


def test_steady_and_transient_average_agree_for_small_unbalance(tc):
    # strong rotor damping makes the equilibrium stable at 30,000 rpm (largest real part about
    # -3 1/s); the transient starts at the equilibrium and a small unbalance (10% of Table 1)
    # drives a small synchronous orbit.  Time averages differ from the equilibrium values at second
    # order in the orbit amplitude (measured < 2e-4 relative) and through the ring's feed holes:
    # the equilibrium freezes the ring angle (holes at 0 deg), the transient averages over the
    # holes passing the loaded zone, which changes the inner films' film thickness by ~1e-3 and
    # the turbine inner film's mean pressure by ~1.2% (the same at 3% and 10% unbalance, so it is
    # not the orbit).  Tolerances: 1e-3 on flows, powers and ring speed, 3e-3 on the minimum film
    # thickness, 3% on the mean pressure.
    damped = tc.updated({"rotor.damping.alpha_1s": 5000.0})
    m = TurbochargerModel(damped, grid=GRID)
    st = study.working_point(m, damped, 30e3, mode="steady")
    assert st["status"] == "ok" and st["max_real_1s"] < 0 and st["stable"] == 1.0
    tr = study.working_point(m, damped, 30e3, mode="transient", unbalance_scale=0.1, revolutions=40,
                             average_fraction=0.5)
    assert tr["status"] == "ok", tr["reason"]
    tol = {"flow_supply": 1e-3, "power": 1e-3, "hmin": 3e-3, "pmean": 3e-2}
    for b in m.bearing_names:
        for f in study.FILMS:
            for q, rel in tol.items():
                c = study.film_column(b, q, f)
                assert tr[c] == pytest.approx(st[c], rel=rel), (b, f, q)
        assert tr[f"{b}_ring_speed_ratio"] == pytest.approx(st[f"{b}_ring_speed_ratio"], rel=1e-3)
    # and the unbalance is really acting: the orbit makes the film thinner at some instant
    assert any(tr[f"{b}_hmin_min_outer_m"] < tr[f"{b}_hmin_outer_m"] for b in m.bearing_names)


# ------------------------------------------------------------------------------------------ study


def test_failing_point_is_recorded_and_study_goes_on(spec, tc, tmp_path):
    good = _pts(tc, ratio="none", curve_speeds=(60e3,))
    bad = [study.StudyPoint("steady", 1.52, 1.2, 40.0, 60e3, 3e5, 0.0)]  # C_o/R_o > 5%: not a valid bearing
    res = study.run_study(spec, good + bad, tmp_path / "s.csv", workers=1, progress=False)
    st = {r["clearance_ratio"]: (r["status"], r["reason"]) for r in res.rows}
    assert st[40.0][0] == "invalid_design" and "clearance" in st[40.0][1]
    assert [r["status"] for r in res.rows if r["clearance_ratio"] != 40.0] == ["ok"]
    assert len(study.read_csv(tmp_path / "s.csv")) == 2


def test_resume_after_interruption_gives_the_same_csv(spec, tc, tmp_path, monkeypatch):
    pts = _pts(tc, ratio="clearance", points=3, curve_speeds=(50e3, 90e3))
    full = tmp_path / "full.csv"
    study.run_study(spec, pts, full, workers=1, progress=False)
    # interrupt a second study at its 4th point (as Ctrl-C would): rows 1-3 are already on disk
    part = tmp_path / "part.csv"
    real = study.evaluate_point
    calls = {"n": 0}

    def flaky(*a, **k):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(study.runner, "evaluate_point", flaky)   # the serial loop of run_study
    stopped = study.run_study(spec, pts, part, workers=1, progress=False)
    monkeypatch.setattr(study.runner, "evaluate_point", real)
    assert stopped.interrupted and stopped.computed == 3   # Ctrl-C: the study returns what it has
    assert len(study.read_csv(part)) == 3
    res = study.run_study(spec, pts, part, workers=1, progress=False)
    assert res.skipped == 3 and res.computed == len(pts) - 3
    assert part.read_bytes() == full.read_bytes()
    # a third run computes nothing
    again = study.run_study(spec, pts, part, workers=1, progress=False)
    assert again.computed == 0 and part.read_bytes() == full.read_bytes()


def test_serial_process_pool_and_dask_give_identical_results(spec, tc, tmp_path):
    distributed = pytest.importorskip("distributed")
    pts = _pts(tc, ratio="clearance", points=3, curve_speeds=(60e3,))
    study.run_study(spec, pts, tmp_path / "serial.csv", workers=1, progress=False)
    study.run_study(spec, pts, tmp_path / "pool.csv", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        study.run_study(spec, pts, tmp_path / "dask.csv", scheduler=client, progress=False)
    ref = (tmp_path / "serial.csv").read_bytes()
    assert len(study.read_csv(tmp_path / "serial.csv")) == len(pts)
    for name in ("pool.csv", "dask.csv"):
        assert (tmp_path / name).read_bytes() == ref, _first_difference(tmp_path / "serial.csv", tmp_path / name)


def _first_difference(a, b):
    ra, rb = study.read_csv(a), study.read_csv(b)
    if len(ra) != len(rb):
        return f"{len(ra)} rows vs {len(rb)}"
    for i, (x, y) in enumerate(zip(ra, rb)):
        for c in x:
            if study.format_cell(x[c]) != study.format_cell(y[c]):
                return f"row {i} column {c}: {x[c]!r} vs {y[c]!r}"
    return "same values, different bytes"


def test_resume_refuses_a_csv_of_another_model(spec, tc, tmp_path):
    pts = _pts(tc, ratio="none", curve_speeds=(60e3,))
    study.run_study(spec, pts, tmp_path / "s.csv", workers=1, progress=False)
    other = study.ModelSpec(tc, grid=(16, 5))
    with pytest.raises(ValueError, match="csv_path"):
        study.run_study(other, pts, tmp_path / "s.csv", workers=1, progress=False)


def test_parameter_study_script_writes_csv_figures_and_comparison(tmp_path):
    out = tmp_path / "st"
    cmd = [sys.executable, str(ROOT / "scripts" / "parameter_study.py"), "--ratio", "all", "--points", "2",
           "--curve-speeds", "60000,110000", "--grid", "24x7", "--workers", "1", "--out", str(out), "--no-progress"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = study.read_csv(out / "study_steady.csv")
    assert len(rows) == 3 * 3 - 2 + 1 and all(row["status"] == "ok" for row in rows)
    for f in ("figure5_steady.png", "figure6_steady.png", "summary_steady.csv", "paper_comparison.md"):
        assert (out / f).stat().st_size > 0
    assert (out / "figure5_steady.png").stat().st_size < 400_000
    md = (out / "paper_comparison.md").read_text()
    for c in study.CLAIMS:
        assert c.key in md
    assert "not computed" not in md
    # resumable from the command line: a rerun computes nothing
    r2 = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r2.returncode == 0 and "computed 0" in r2.stderr


def test_interrupt_in_a_garbage_collection_callback_prints_no_traceback(monkeypatch):
    """A Ctrl-C that lands in a ``__del__`` or weakref callback cannot propagate: Python reports it
    through ``sys.unraisablehook`` with a traceback. While a study runs, an interrupt already
    recorded (``seen``) is not reported again; other unraisable errors still reach the previous hook."""
    import gc
    import sys
    from frbcas.study.runner import _Interrupt

    class RaisesInDel:
        def __init__(self, exc):
            self.exc = exc

        def __del__(self):
            raise self.exc

    reported = []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: reported.append(info.exc_type))
    before = sys.unraisablehook
    with _Interrupt() as sigint:
        assert sys.unraisablehook is not before
        sigint.seen = True
        RaisesInDel(KeyboardInterrupt())
        gc.collect()
        assert reported == []
        RaisesInDel(ValueError("a real error in a destructor"))
        gc.collect()
        assert reported == [ValueError]
    assert sys.unraisablehook is before
