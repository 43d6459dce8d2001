"""The PRB pin model's hinge stress with and without the hinge's shear and axial force, against the compliance
model and the plane-stress FE, and the stroke that follows from it.

Run: ``.venv/bin/python bench/prb_pin_stress.py`` (``--docs`` prints the table docs/prb.md quotes; ``--no-fe``
skips the FE, about 20 s). For each case, 1 N at the load port, the most stressed hinge of the pin model:

- "centre moment": K theta at the neck centre alone, what ``flexdyn.prb.static`` gave before it carried the joint
  forces (``hinge_stress(profile, K theta, 0, b)``);
- "pin": ``flexdyn.prb.static`` (moment, shear and axial force from the bodies' equilibrium);
- "compliance": the same with every hinge a 3-DOF beam element (``hinge_model="compliance"``);
- "FE forces": the FE's section forces at the neck through the same beam formula (``details["neck"]``);
- "FE peak": the FE's own peak stress in the hinge (``fd.fem.static``).

The strokes at the load port (yield / 2) come from the same stresses under a unit load at that port.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import flexdyn as fd
from flexdyn.prb.strength import hinge_stress

TESTS = Path(__file__).resolve().parents[1] / "tests" / "mechanisms"
# (name, file or example, load port, hinges to show: None for the pin model's most stressed)
CASES = [("upright-leaf-cantilever", TESTS / "upright-leaf-cantilever.toml", "top", None),
         ("single-hinge-lever", "single-hinge-lever", "tip", None),
         ("lever-1-3", "lever-1-3", "input", None),
         ("parallelogram", "parallelogram", "drive", None),
         ("bridge-amplifier", "bridge-amplifier", "push-left", None),
         ("bridge-amplifier", "bridge-amplifier", "output", None),
         ("elbow-filleted-offaxis", TESTS / "elbow-filleted-offaxis.toml", "tip", ("root", "elbow"))]


def _mechanism(source):
    return fd.load(str(source)) if isinstance(source, Path) else fd.load_example(source)


def _centre_only(mech, st) -> dict[str, float]:
    """Each hinge's stress from K theta at the neck centre alone (no shear, no axial force), Pa."""
    return {h: hinge_stress(mech.hinge(h).profile, st.details["hinge_forces"][h]["moment"], 0.0, mech.thickness)
            for h in st.hinge_stresses}


def case(source, port: str, hinges, fe: bool) -> list[dict]:
    """The numbers of one case, a row for each of ``hinges`` (None: the pin model's most stressed) with the
    strokes at ``port``."""
    mech = _mechanism(source)
    pin = fd.prb.static(fd.prb.build(mech), input_port=port, force=1.0)
    beam = fd.prb.static(fd.prb.build(mech, hinge_model="compliance"), input_port=port, force=1.0)
    old = _centre_only(mech, pin)
    allowable = pin.load["allowable_stress"]
    compliance = pin.details["port_compliance"][port][port]
    strokes = {"stroke_centre": compliance * allowable / max(old.values()), "stroke_pin": pin.stroke[port],
               "stroke_compliance": beam.stroke[port]}
    result = fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech)), input_port=port, force=1.0) if fe else None
    rows = []
    for hinge in hinges or (max(pin.hinge_stresses, key=pin.hinge_stresses.get),):
        row = {"hinge": hinge, "centre": old[hinge], "pin": pin.hinge_stresses[hinge],
               "compliance": beam.hinge_stresses[hinge]} | strokes
        if result is not None:
            row |= {"fe_forces": result.details["neck"][hinge]["closed_form"],
                    "fe_peak": result.hinge_stresses[hinge], "stroke_fe": result.stroke[port]}
        rows.append(row)
    return rows


def table(rows: list[tuple[str, str, dict]]) -> str:
    """The markdown table: stresses in MPa per N, strokes in um."""
    head = ("| case, 1 N at | hinge | centre moment | pin | compliance | FE forces | FE peak | stroke: centre moment / "
            "pin / compliance / FE (um) |\n|---|---|---|---|---|---|---|---|")
    lines = [head]
    for name, port, r in rows:
        fe = [f"{r['fe_forces'] / 1e6:.4g}", f"{r['fe_peak'] / 1e6:.4g}"] if "fe_peak" in r else ["", ""]
        strokes = [r["stroke_centre"], r["stroke_pin"], r["stroke_compliance"], r.get("stroke_fe")]
        lines.append(f"| `{name}`, {port} | {r['hinge']} | {r['centre'] / 1e6:.4g} | {r['pin'] / 1e6:.4g} | "
                     f"{r['compliance'] / 1e6:.4g} | {' | '.join(fe)} | "
                     + " / ".join("" if s is None else f"{s * 1e6:.4g}" for s in strokes) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="print only the markdown table of docs/prb.md")
    parser.add_argument("--no-fe", action="store_true", help="skip the FE columns")
    args = parser.parse_args()
    rows = [(name, port, row) for name, source, port, hinges in CASES
            for row in case(source, port, hinges, not args.no_fe)]
    if not args.docs:
        print("hinge stress per N at the load port (MPa), the pin model's most stressed hinge; strokes at that "
              "port (um), yield / 2")
    print(table(rows))


if __name__ == "__main__":
    main()
