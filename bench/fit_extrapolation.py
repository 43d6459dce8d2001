"""The fitted hinge models outside their fitted range against flexdyn's FE (docs/hinges.md, "Outside the range").

fit-3d beyond b/t = 32 is extrapolated as plane strain less edge zones ~ t/b matched at the range end, and a 2D
fit beyond its shape-ratio range holds its correction at the range end (:func:`flexdyn.hinges.fitted.correction`).
This script evaluates both against ``flexdyn.fem.hinge_compliance`` (default mesh levels, on-disk FE cache) at
points outside the ranges: circular t/R = 0.1 and leaf t/l = 0.1 at b/t 32 (range end), 64 and 128 against fe-3d
(and the plane-strain fit beside them), and the 2D fits at shape ratios below and above their ranges against
fe-plane-stress (E = 205 GPa, nu = 0.3); and three points inside the 3D range where the fit's weight w is furthest
outside [0, 1], which :func:`~flexdyn.hinges.fitted.correction` clips (nu = 0.35).

Run: ``.venv/bin/python bench/fit_extrapolation.py`` (about 3 min on one core the first time, seconds from the
cache); ``--docs`` prints the markdown table docs/hinges.md quotes.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings

from flexdyn import fem
from flexdyn.hinges import fitted, make_profile
from flexdyn.materials import Material

E = 205e9  # Pa
T = 0.1e-3  # m: every neck is 0.1 mm thick

#: (label, profile, b/t, FE idealisation, nu): the 3D points beyond b/t = 32, the 2D points beyond the ratios, and
#: the three points inside the 3D range where the fit's w is furthest outside [0, 1] (clipped).
POINTS = (
    *((f"circular t/R 0.1, b/t {bt}", make_profile("circular", R=1e-3, t=T), bt, "3d", 0.3) for bt in (32, 64, 128)),
    *((f"leaf t/l 0.1, b/t {bt}", make_profile("leaf", l=1e-3, t=T), bt, "3d", 0.3) for bt in (32, 64, 128)),
    ("circular t/R 0.01 (fitted 0.02-1)", make_profile("circular", R=10e-3, t=T), 10, "plane-stress", 0.3),
    ("circular t/R 2 (fitted 0.02-1)", make_profile("circular", R=0.05e-3, t=T), 10, "plane-stress", 0.3),
    ("leaf t/l 0.005 (fitted 0.01-0.5)", make_profile("leaf", l=20e-3, t=T), 10, "plane-stress", 0.3),
    ("leaf t/l 1 (fitted 0.01-0.5)", make_profile("leaf", l=T, t=T), 10, "plane-stress", 0.3),
    ("corner-filleted t/r 0.1, 2r/l 0.4, b/t 1.335, nu 0.35 (w < 0 clipped)",
     make_profile("corner-filleted", r=10 * T, l=50 * T, t=T), 1.335, "3d", 0.35),
    ("parabolic t/(H-t) 1, l/(H-t) 1, b/t 24, nu 0.35 (w > 1 clipped)",
     make_profile("parabolic", H=2 * T, l=T, t=T), 24, "3d", 0.35),
    ("hyperbolic t/(H-t) 1, l/(H-t) 1, b/t 24, nu 0.35 (w > 1 clipped)",
     make_profile("hyperbolic", H=2 * T, l=T, t=T), 24, "3d", 0.35),
)


def row(label, profile, bt, idealization, nu) -> dict:
    """The FE stiffness of one point, the fit's (extrapolated) value and, for 3D, the plane-strain fit's."""
    b = bt * T
    fe = fem.hinge_compliance(profile, Material("steel", E, nu, 7850.0), b, idealization)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fitted.FitRangeWarning)
        K = float(fitted.fit_stiffness(profile, E, b, nu, idealization))
        strain = float(fitted.fit_stiffness(profile, E, b, nu, "plane-strain"))
    inside = not fitted.range_notes(profile, nu, idealization, b)
    return {"label": label, "idealization": idealization, "fe": fe.stiffness, "fe_error": fe.stiffness_error,
            "fit": K, "off": K / fe.stiffness - 1, "strain_off": strain / fe.stiffness - 1 if idealization == "3d"
            else None, "inside": inside}


def table(rows: list[dict]) -> str:
    """The markdown table of the rows."""
    lines = ["| point | FE | K_FE (N m/rad) | FE error | fit (extrapolated) | fit / FE - 1 | "
             "fit-plane-strain / FE - 1 |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        strain = "" if r["strain_off"] is None else f"{r['strain_off'] * 100:+.2f} %"
        shown = r["label"] + ("" if not r["inside"] else " (inside)")
        lines.append(f"| {shown} | fe-{r['idealization']} | {r['fe']:.5g} | {r['fe_error'] * 100:.2f} % | "
                     f"{r['fit']:.5g} | {r['off'] * 100:+.2f} % | {strain} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="print only the markdown table")
    args = parser.parse_args(argv)
    rows = []
    for point in POINTS:
        start = time.perf_counter()
        rows.append(row(*point))
        if not args.docs:
            print(f"{point[0]}: {time.perf_counter() - start:.1f} s", file=sys.stderr)
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
