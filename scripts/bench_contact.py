#!/usr/bin/env python
"""Benchmark of the asperity contact's cost (frbcas.contact), in one process.

For the Jeffcott rotor on short-bearing films and the default turbocharger (Table 1, FD films at
the default grids, loop form): one right-hand-side evaluation and one exact state Jacobian in
CasADi's virtual machine, with and without contact (``[contact] enabled``), at the same state
(the static equilibrium at the configured speed of the model without contact: the contact's
terms are evaluated, far from touching), and the instructions of the mechanics given the film
outputs, where the contact sits in every film form.  The baseline is the model
without contact, measured in the same process; the ratios are what the contact costs.  Ends with
one JSON line.
"""

from __future__ import annotations

import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # the checkout's frbcas, also without an install

from frbcas.timing import per_call  # noqa: E402


def _measure(tc, n_calls, **kw):
    from frbcas.steady import equilibrium
    from frbcas.system import TurbochargerModel
    out = {}
    models = {"off": TurbochargerModel(tc, **kw), "on": TurbochargerModel(tc.updated({"contact.enabled": True}), **kw)}
    p = models["off"].default_parameters()
    x = equilibrium(models["off"], p).x
    for k, m in models.items():
        f, J = m.functions.rhs, m.functions.state_jacobian
        out[k] = {"rhs_us": 1e6 * per_call(lambda: f(x, 0.0, p), number=n_calls, repeat=3),
                  "jacobian_us": 1e6 * per_call(lambda: J(x, 0.0, p), number=max(1, n_calls // 10), repeat=3),
                  # the mechanics given the film outputs (where the contact sits, in every film form)
                  "mechanics_instructions": int(m.f_rhs_given_films.n_instructions())}
    return {**out, "rhs_ratio": out["on"]["rhs_us"] / out["off"]["rhs_us"],
            "jacobian_ratio": out["on"]["jacobian_us"] / out["off"]["jacobian_us"],
            "instructions_ratio": out["on"]["mechanics_instructions"] / out["off"]["mechanics_instructions"]}


def main(argv=None):
    from frbcas import cli
    ap = cli.parser(__doc__)
    ap.add_argument("--calls", type=cli.number(10, 1e6, integer=True), default=200,
                    help="right-hand-side calls per timing (the Jacobian: a tenth), allowed [10, 1e6]")
    args = ap.parse_args(argv)
    from frbcas.config import load_preset
    res = {"jeffcott_short": _measure(load_preset("jeffcott"), args.calls, film="short"),
           "table1_fd": _measure(load_preset("table1").updated({"thermal": "isothermal"}), args.calls)}
    for name, r in res.items():
        print(f"{name}: right-hand side {r['off']['rhs_us']:.0f} -> {r['on']['rhs_us']:.0f} us "
              f"(x{r['rhs_ratio']:.2f}), exact Jacobian {r['off']['jacobian_us']:.0f} -> {r['on']['jacobian_us']:.0f} us "
              f"(x{r['jacobian_ratio']:.2f}), mechanics' instructions {r['off']['mechanics_instructions']:,} -> "
              f"{r['on']['mechanics_instructions']:,}")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
