"""Beam theory on a circular neck beyond the fitted range (t/R > 1): the neck alone and the whole part, by FE.

``flexdyn analyze`` warns for a neck stubbier than the range of flexdyn's plane-stress fit (docs/prb.md, "When the
PRB model is not enough"), quoting the fit held at its range end. This script measures what that figure means on
the shipped single-hinge lever (Al, plate 10 mm) with R = 2 mm and t/R from 1 to 3:

- the neck alone: Lobontiu's stiffness against ``flexdyn.fem.hinge_compliance`` (plane stress, rigid end sections)
  and against the held fit (``hinges.fitted.fit_stiffness``);
- the whole part: the PRB's first mode (Lobontiu, and with the FE of each neck, ``--hinge-model fe-plane-stress``)
  against ``flexdyn.fem.analyze`` of the part (plane stress, default mesh), as the stiffness ratio (f / f_FE)^2 - 1.

Run: ``.venv/bin/python bench/stubby_necks.py`` (about 10 s; the hinge FE is cached on disk).
"""

from __future__ import annotations

import warnings

from flexdyn import compare, fem, prb
from flexdyn.hinges import stiffness
from flexdyn.hinges.fitted import FitRangeWarning, fit_stiffness
from flexdyn.mechanism import template

RATIOS = (1.0, 1.2, 1.5, 2.0, 3.0)
R_MM = 2.0


def main() -> None:
    lever = template("single-hinge-lever")
    print(f"single-hinge lever, R = {R_MM:g} mm: Lobontiu's K against the FE of the neck alone and the held fit; "
          "the PRB's first mode against the FE of the part, as (f/f_FE)^2 - 1")
    print(f"{'t/R':>5} {'K/K_FE(neck)-1':>15} {'K/K_fit(held)-1':>16} {'PRB f1':>9} {'FE-neck PRB':>12} "
          f"{'FE part':>9} {'PRB vs part':>12} {'FE-neck PRB vs part':>20}")
    for ratio in RATIOS:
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
        print(f"{ratio:5.2g} {used / neck.stiffness - 1:+15.1%} {used / held - 1:+16.1%} {f_prb:9.5g} "
              f"{f_neck:12.5g} {f_fe:9.5g} {(f_prb / f_fe) ** 2 - 1:+12.0%} {(f_neck / f_fe) ** 2 - 1:+20.0%}")


if __name__ == "__main__":
    main()
