"""Film maps where they pay, against FD films on the maps' source grids (80x21 inner, 128x17
outer), in one process: the Table 1 inner-film Hopf point (holes averaged, frbcas.limitcycle),
the two-speed clearance optimisation (frbcas.optimise, film="map": Ipopt's limited-memory Hessian)
and the 110,000 rpm steady study point (frbcas.study.point.working_point).

    python scripts/filmmap_uses.py            # ~6 min on 2 cores, the maps from $FRBCAS_CACHE

The FD films' NLP at the source grids takes most of the time (its exact Hessian's graphs).

Ends with one JSON line (results/filmmap/uses.json by ``scripts/make_results.sh filmmap_uses``):
``hopf_rpm_map``, ``hopf_rpm_fd``, ``hopf_rel_difference``, ``whirl_rel_difference``;
``nlp_ratio_map``, ``nlp_ratio_fd``, ``nlp_ratio_rel_difference``, ``nlp_objective_rel_difference``,
``nlp_fd_check_hmin``, ``nlp_fd_check_flow`` (the map optimum re-evaluated on FD films),
``nlp_seconds_map``, ``nlp_seconds_fd`` (build, derivatives and solve), ``nlp_variables_map``,
``nlp_variables_fd``; ``study_point_rel_difference_max`` (eccentricities, powers, flows, ring
speed ratios, the linearisation's largest real part and whirl ratio).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from frbcas import filmmap as fm  # noqa: E402
from frbcas import limitcycle as lc  # noqa: E402
from frbcas.config import load_preset  # noqa: E402
from frbcas.optimise import ClearanceOptimisation  # noqa: E402
from frbcas.study.point import working_point  # noqa: E402
from frbcas.system import TurbochargerModel  # noqa: E402

STUDY_KEYS = ("_eps_inner", "_eps_outer", "_power_inner_W", "_power_outer_W", "_flow_m3s", "_ring_speed_ratio",
              "_hmin_inner_m", "_hmin_outer_m")


def main(argv=None) -> int:
    from frbcas import cli
    ap = cli.parser(__doc__)
    ap.add_argument("--tol-rpm", type=cli.number(0.01, 100.0), default=0.5, help="bisection tolerance of the Hopf speeds")
    args = ap.parse_args(argv)
    SOURCE = (fm.INNER_SOURCE_GRID, fm.OUTER_SOURCE_GRID)
    tc = load_preset("table1")
    out = {}
    # Hopf point of the hole-averaged model
    hopf = {}
    for tag, kw in (("map", dict(film="map")), ("fd", dict(grid=SOURCE))):
        m = TurbochargerModel(tc, holes="averaged", **kw)
        auto = lc.AutonomousModel(m)
        hs = lc.hopf_points(auto, m.default_parameters(unbalance_scale=0.0), np.array([45e3, 50e3, 55e3]),
                              args.tol_rpm)
        hopf[tag] = next(h for h in hs if h.film == "inner")
        print(f"{tag}: Hopf {hopf[tag].speed_rpm:.1f} rpm, whirl {hopf[tag].omega_whirl:.2f} rad/s", file=sys.stderr)
    out.update(hopf_rpm_map=hopf["map"].speed_rpm, hopf_rpm_fd=hopf["fd"].speed_rpm,
               hopf_rel_difference=abs(hopf["map"].speed_rpm / hopf["fd"].speed_rpm - 1),
               whirl_rel_difference=abs(hopf["map"].omega_whirl / hopf["fd"].omega_whirl - 1))
    # the two-speed clearance optimisation
    res = {}
    for tag, kw in (("map", dict(film="map")), ("fd", dict(grid=SOURCE))):
        t = time.perf_counter()
        opt = ClearanceOptimisation(speeds_rpm=(60e3, 110e3), **kw)
        r = opt.solve()
        res[tag] = (r, time.perf_counter() - t, opt.n_var)
        print(r.summary(), file=sys.stderr)
    (rm, sm, nm), (rf, sf, nf) = res["map"], res["fd"]
    out.update(nlp_ratio_map=rm.design["clearance_ratio"], nlp_ratio_fd=rf.design["clearance_ratio"],
               nlp_ratio_rel_difference=abs(rm.design["clearance_ratio"] / rf.design["clearance_ratio"] - 1),
               nlp_objective_rel_difference=abs(rm.objective_W / rf.objective_W - 1),
               nlp_fd_check_hmin=rm.fd_check["hmin_rel_difference_max"],
               nlp_fd_check_flow=rm.fd_check["flow_rel_difference_max"],
               nlp_fd_check_limits_hold=rm.fd_check["limits_hold"],
               nlp_hessian_map=rm.hessian, nlp_seconds_map=sm, nlp_seconds_fd=sf,
               nlp_variables_map=nm, nlp_variables_fd=nf)
    # the study point
    pm = working_point(TurbochargerModel(tc, film="map"), None, 110000.0, "steady")
    pf = working_point(TurbochargerModel(tc, grid=SOURCE), None, 110000.0, "steady")
    diffs = [abs(float(pm[k]) / float(pf[k]) - 1) for k in pf
             if k.endswith(STUDY_KEYS) or k in ("max_real_1s", "whirl_ratio")]
    out.update(study_point_rel_difference_max=max(diffs), study_point_outputs=len(diffs))
    print(json.dumps(out))
    return cli.EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
