"""Beam theory on a circular neck beyond the fitted range (t/R > 1): the neck alone and the whole part, by FE.

``flexdyn analyze`` warns for a neck stubbier than the range of flexdyn's plane-stress fit (docs/prb.md, "When the
PRB model is not enough"), quoting the fit held at its range end. This script measures what that figure means on
the shipped single-hinge lever (Al, plate 10 mm) with R = 2 mm and t/R from 1 to 3:

- the neck alone: Lobontiu's stiffness against ``flexdyn.fem.hinge_compliance`` (plane stress, rigid end sections)
  and against the held fit (``hinges.fitted.fit_stiffness``);
- the whole part: the PRB's first mode (Lobontiu, and with the FE of each neck, ``--hinge-model fe-plane-stress``)
  against ``flexdyn.fem.analyze`` of the part (plane stress, default mesh), as the stiffness ratio (f / f_FE)^2 - 1.

Run: ``.venv/bin/python bench/stubby_necks.py`` (about 10 s; the hinge FE is cached on disk); ``--docs`` prints
the markdown table docs/prb.md quotes (t/R 1, 1.2, 2, 3).
"""

from __future__ import annotations

import argparse
import warnings

from flexdyn import compare, fem, prb
from flexdyn.hinges import stiffness
from flexdyn.hinges.fitted import FitRangeWarning, fit_stiffness
from flexdyn.mechanism import template

RATIOS = (1.0, 1.2, 1.5, 2.0, 3.0)
DOC_RATIOS = (1.0, 1.2, 2.0, 3.0)
R_MM = 2.0


def _row(lever, ratio: float) -> dict:
    """The neck's and the part's numbers at t/R = ``ratio``."""
    mech = lever.load({"R": f"{R_MM} mm", "t": f"{R_MM * ratio} mm"})
    hinge, material = mech.hinges[0], mech.material
    used = stiffness(hinge.profile, material.E, mech.thickness, model=hinge.model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitRangeWarning)
        held = float(fit_stiffness(hinge.profile, material.E, mech.thickness, material.nu, "plane-stress"))
        neck = fem.hinge_compliance(hinge.profile, material, mech.thickness, idealization="plane-stress")
        f_prb = prb.analyze(mech).modes.frequencies[0]
        f_neck = compare.analyze_prb(mech, "fe-plane-stress").modes.frequencies[0]
    f_fe = fem.analyze(mech, n_modes=1).modes.frequencies[0]
    return {"neck": used / neck.stiffness - 1, "held": used / held - 1, "f_prb": f_prb, "f_neck": f_neck,
            "f_fe": f_fe, "part": (f_prb / f_fe) ** 2 - 1, "neck_part": (f_neck / f_fe) ** 2 - 1}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="print the markdown table of docs/prb.md")
    docs = parser.parse_args().docs
    lever = template("single-hinge-lever")
    if docs:
        print("| t/R | Lobontiu vs FE of the neck | vs the held fit | PRB K_eq vs FE of the part | PRB with FE necks "
              "vs the part |\n|----:|------:|------:|------:|------:|")
        for ratio in DOC_RATIOS:
            r = _row(lever, ratio)
            print(f"| {ratio:g} | {r['neck']:+.1%} | {r['held']:+.1%} | {r['part']:+.0%} | {r['neck_part']:+.0%} |"
                  .replace("%", " %"))
        return
    print(f"single-hinge lever, R = {R_MM:g} mm: Lobontiu's K against the FE of the neck alone and the held fit; "
          "the PRB's first mode against the FE of the part, as (f/f_FE)^2 - 1")
    print(f"{'t/R':>5} {'K/K_FE(neck)-1':>15} {'K/K_fit(held)-1':>16} {'PRB f1':>9} {'FE-neck PRB':>12} "
          f"{'FE part':>9} {'PRB vs part':>12} {'FE-neck PRB vs part':>20}")
    for ratio in RATIOS:
        r = _row(lever, ratio)
        print(f"{ratio:5.2g} {r['neck']:+15.1%} {r['held']:+16.1%} {r['f_prb']:9.5g} {r['f_neck']:12.5g} "
              f"{r['f_fe']:9.5g} {r['part']:+12.0%} {r['neck_part']:+20.0%}")


if __name__ == "__main__":
    main()
