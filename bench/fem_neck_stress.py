"""Mesh convergence of the FE neck stress of notch hinges carrying shear (docs/fem.md quotes it).

A lever on one hinge, held by a stiff stack 5 mm from the notch and loaded across at its tip (so the hinge carries
mostly shear, a moment changing sign along the neck), for a circular, a corner-filleted and an elliptical notch (and a
leaf, whose sharp root corners are singular: its stress is the closed form), at 2, 4 and 8 elements across the
neck: the FE peak von Mises stress (``fem.static``'s, extrapolated from the quadrature points), where it is, the
closed form from the FE section forces (K_t on the bending), and, beside it, the peak of the displacement gradient
evaluated at the elements' own nodes (the evaluation used before, which a zero-angle element at the notch's end
spoils), and CalculiX's nodal stress on the same mesh at 2 and 4 across (extrapolated from its integration
points and averaged over the elements at each node), when ``ccx`` is installed.

Run: ``python bench/fem_neck_stress.py`` (about a minute on one core).
"""

import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import flexdyn as fd
from flexdyn.fem import calculix
from flexdyn.fem.energy import element_fields, stress_tensor
from flexdyn.fem.geometry import hinge_zone, local_coordinates
from flexdyn.fem.static import neck_stresses, von_mises
from flexdyn.hinges.strength import max_stress

LEVER = """
name = "lever"
length_unit = "mm"
material = "Al 7075-T6"
[plate]
thickness = "7.3 mm"
[[body]]
name = "base"
fixed = true
outline = [[-20, -10], [-{half}, -10], [-{half}, 10], [-20, 10]]
[[body]]
name = "lever"
outline = [[{half}, -3], [52, -3], [52, 3], [{half}, 3]]
[[hinge]]
name = "pivot"
between = ["base", "lever"]
at = [0, 0]
axis = "0 deg"
profile = {profile}
[[port]]
name = "tip"
body = "lever"
at = [52, 0]
direction = [0, 1]
[[port]]
name = "drive"
body = "lever"
at = [7, 3]
direction = [0, 1]
[[actuator]]
name = "stack"
port = "drive"
stiffness = "20 N/um"
"""

CASES = {"circular R 2 t 0.4": ('{ type = "circular", R = "2 mm", t = "0.4 mm" }', 2),
         "corner-filleted l 4 r 1 t 0.4": ('{ type = "corner-filleted", l = "4 mm", r = "1 mm", t = "0.4 mm" }', 2),
         "elliptical a 2 c 1.5 t 0.4": ('{ type = "elliptical", a = "2 mm", c = "1.5 mm", t = "0.4 mm" }', 2),
         "leaf l 4 t 0.4": ('{ type = "leaf", l = "4 mm", t = "0.4 mm" }', 2)}


def node_gradient_peak(model, u, hinge):
    """The former evaluation: the largest von Mises stress of the gradient at the elements' own nodes, MPa, and
    where it is, mm (same region: the notch, |x| <= l/2, away from the clamp)."""
    fmesh, zone = model.mesh, hinge_zone(hinge)
    elements = np.flatnonzero(fmesh.region == fmesh.region_names.index(f"hinge:{hinge.name}"))
    held = fmesh.nodes[fmesh.clamped]
    best, where = 0.0, None
    for _, _, grad, _, x in element_fields(model, u, elements, at="nodes"):
        flat = x.reshape(-1, x.shape[-1])
        ok = np.abs(local_coordinates(zone, flat)[:, 0]) <= zone.length / 2 * (1 + 1e-9)
        ok &= np.min(np.linalg.norm(flat[:, None, :] - held[None, :, :], axis=-1), axis=1) > zone.t_min
        vm = np.where(ok, von_mises(stress_tensor(model, grad)).ravel(), 0.0)
        if vm.max() > best:
            best, where = float(vm.max()), flat[int(np.argmax(vm))]
    return best / 1e6, np.round(where * 1e3, 2)


def calculix_peak(model, hinge, port, workdir):
    """CalculiX's nodal stress on the same mesh (integration-point stresses extrapolated to the nodes and averaged
    over the elements there, the .frd's STRESS block of ``*EL FILE, S``) under 1 N at ``port``: its largest von
    Mises stress over the same nodes as flexdyn's peak, MPa, and where it is, mm."""
    fmesh = model.mesh
    node = fmesh.points[port]
    direction = np.asarray(model.mesh.mechanism.port(port).direction, dtype=float)
    deck = calculix.write_deck(model, Path(workdir) / "s.inp", analysis="static",
                               loads={node: direction / np.linalg.norm(direction)})
    deck.write_text(deck.read_text().replace("*END STEP", "*EL FILE\nS\n*END STEP"))
    subprocess.run([calculix.ccx_path(), "-i", "s"], cwd=workdir, capture_output=True, check=True,
                   env=dict(os.environ, OMP_NUM_THREADS="1"))
    lines = (Path(workdir) / "s.frd").read_text().splitlines()
    start = next(k for k, line in enumerate(lines) if line.strip().startswith("-4") and "STRESS" in line)
    stress = {}
    for line in lines[start + 1:]:
        if line.startswith(" -3"):
            break
        if line.startswith(" -1"):
            stress[int(line[3:13]) - 1] = [float(line[13 + 12 * k: 25 + 12 * k]) for k in range(6)]
    zone = hinge_zone(hinge)
    elements = np.flatnonzero(fmesh.region == fmesh.region_names.index(f"hinge:{hinge.name}"))
    nodes = np.unique(fmesh.cells[elements])
    held = fmesh.nodes[fmesh.clamped]
    ok = np.abs(local_coordinates(zone, fmesh.nodes[nodes])[:, 0]) <= zone.length / 2 * (1 + 1e-9)
    ok &= np.min(np.linalg.norm(fmesh.nodes[nodes][:, None, :] - held[None], axis=-1), axis=1) > zone.t_min
    sx, sy, sz, txy, tyz, tzx = np.array([stress[k] for k in nodes[ok]]).T
    vm = np.sqrt(0.5 * ((sx - sy) ** 2 + (sy - sz) ** 2 + (sz - sx) ** 2) + 3 * (txy**2 + tyz**2 + tzx**2))
    k = int(np.argmax(vm))
    return float(vm[k]) / 1e6, np.round(fmesh.nodes[nodes[ok][k]] * 1e3, 2)


def main():
    print("| notch | across | FE peak MPa | at mm | closed form MPa | FE / closed | stroke um | former peak MPa "
          "| at mm | CalculiX peak MPa, same mesh |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, (profile, half) in CASES.items():
        mech = fd.mechanism.loads(LEVER.format(profile=profile, half=half), source=f"{name}.toml")
        for n in (2, 4, 8):
            model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=n))
            st = fd.fem.static(model, input_port="tip", force=1.0)
            neck = st.details["neck"]["pivot"]
            old, old_at = node_gradient_peak(model, model.expand(st.deflection), mech.hinges[0])
            at = np.round(np.array(neck["at"][:2]) * 1e3, 2)
            flag = " (singular: closed form)" if neck["singular"] else ""
            ccx = "-"
            if calculix.ccx_path() and n <= 4:
                with tempfile.TemporaryDirectory() as workdir:
                    peak, where = calculix_peak(model, mech.hinges[0], "tip", workdir)
                ccx = f"{peak:.2f} at {where.tolist()}"
            print(f"| {name} | {n} | {neck['von_mises'] / 1e6:.2f}{flag} | {at.tolist()} | "
                  f"{neck['closed_form'] / 1e6:.2f} | {neck['von_mises'] / neck['closed_form']:.3f} | "
                  f"{st.stroke['tip'] * 1e6:.1f} | {old:.2f} | {old_at.tolist()} | {ccx} |", flush=True)
    print()
    print("| isolated circular hinge, 1 N m | FE peak principal / K_t 6 M / (b t^2) at 4 across |")
    print("|---|---|")
    al = fd.materials.material("Al 7075-T6")
    for R, t in ((4.7e-3, 0.6e-3), (2e-3, 1e-3), (1e-3, 1e-3)):
        profile = fd.hinges.make_profile("circular", R=R, t=t)
        hinge = fd.fem.hinge_stiffness(profile, al, 8e-3, elements_across_neck=4)
        found = neck_stresses(hinge.model, hinge.details["displacement"])["hinge"]
        closed = float(max_stress(profile, b=8e-3, moment=hinge.moment))
        print(f"| R {R * 1e3:g} mm, t {t * 1e3:g} mm (t/R {t / R:.2f}) | {found['principal'] / closed:.3f} |")


if __name__ == "__main__":
    main()
