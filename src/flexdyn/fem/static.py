"""Static FE analyses: port stiffness and amplification, hinge rotations, the rotational stiffness of one hinge.

The rotation of a section is the best-fit rigid rotation of its nodes' displacements (least squares), so it
does not depend on the section's orientation. A single hinge is modelled as its zone (neck plus a short strip of
end-face height at each end) between two rectangular blocks; the left block is clamped, a pure moment goes in as
a linear traction on the far face of the right block, and the rotation is read on the cut at the end of the
right strip. The strips' own beam compliance (12 e / (E' b H^3) each) is taken off, so the result is the
stiffness of the neck [-l/2, l/2], the quantity the hinge library models.

Examples
--------
>>> import flexdyn as fd
>>> from flexdyn.materials import material
>>> notch = fd.hinges.make_profile("circular", R=4.7e-3, t=0.6e-3)
>>> r = fd.fem.hinge_stiffness(notch, material("AISI 1045"), 10e-3, elements_across_neck=2)
>>> 17.0 < r.stiffness < 18.9       # N m/rad; Euler-Bernoulli (Lobontiu) gives 18.96
True
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InputError, lookup
from ..hinges import stress_concentration
from ..hinges.strength import peak_stress
from ..materials import Material, check_safety_factor
from ..mechanism.model import Body, Hinge, Mechanism
from ..results import StaticResult
from .assembly import FEModel, build
from .energy import _part_geometry, _reference_nodes, _skfem_setup, element_fields, port_deflections, stress_tensor
from .geometry import hinge_zone, local_coordinates
from .mesh import FEMesh, mesh
from .modal import factorize
from .plots import plot_deformed

__all__ = ["HingeStiffness", "calibrate", "calibrated", "face_moment_loads", "hinge_stiffness", "neck_stresses",
           "section_rotation", "solve", "static", "von_mises"]


def solve(model: FEModel, loads: dict[int, np.ndarray], solver: str = "auto") -> np.ndarray:
    """Nodal displacements under nodal forces (linear static solution).

    Parameters
    ----------
    model : FEModel
        The assembled model.
    loads : dict of int to array_like
        Node (0-based) -> force vector, N (totals over the plate thickness in 2D).
    solver : {"auto", "cholmod", "pardiso", "superlu"}
        The sparse direct solver (:func:`flexdyn.fem.modal.solver_name`: "auto" is CHOLMOD when scikit-sparse is
        installed, else SuperLU).

    Returns
    -------
    ndarray, shape (n_nodes, dim)
        Displacements, m (zero at the clamped nodes).
    """
    f = np.zeros(model.K.shape[0])
    for node, force in loads.items():
        force = np.asarray(force, dtype=float)
        f[model.dim * int(node): model.dim * int(node) + len(force)] += force
    u = factorize(model.K_free, solver)(f[model.free])
    return model.expand(u)


def section_rotation(nodes: np.ndarray, u: np.ndarray) -> float:
    """Best-fit rigid in-plane rotation of the displacements ``u`` of the points ``nodes`` (least squares).

    Parameters
    ----------
    nodes : ndarray, shape (k, 2) or (k, 3)
        The points, m.
    u : ndarray, shape (k, 2) or (k, 3)
        Their displacements, m.

    Returns
    -------
    float
        The rotation about z, rad, counter-clockwise.
    """
    r = nodes[:, :2] - nodes[:, :2].mean(axis=0)
    du = u[:, :2] - u[:, :2].mean(axis=0)
    return float(np.sum(r[:, 0] * du[:, 1] - r[:, 1] * du[:, 0]) / np.sum(r * r))


def static(model: FEModel, input_port: str | None = None, force: float = 1.0, safety_factor: float = 2.0, *,
           solver: str = "auto") -> StaticResult:
    """Port stiffness, amplification and stroke of the mechanism; hinge rotations and neck stresses under a force
    at the input port.

    For every port, a force ``force`` along its direction at its node, every other port free:
    ``port_stiffness[p] = F / u_p``, ``amplification[(p, q)] = u_q / u_p``. The hinge rotations, stresses and
    ``load`` belong to the load case of ``input_port``.

    Parameters
    ----------
    model : FEModel
        The assembled model (:func:`flexdyn.fem.build`).
    input_port : str, optional
        Port of the load case (default: an actuator's port, else the port named "input", else the first port,
        as :func:`flexdyn.prb.static`).
    force : float
        Force at each port along its direction, N (linear: the stiffness does not depend on it).
    safety_factor : float
        Allowable stress = yield strength / ``safety_factor`` (for ``stroke``); a finite number >= 1.
    solver : {"auto", "cholmod", "pardiso", "superlu"}
        Sparse direct solver, one factorisation for all the ports ("auto": CHOLMOD when installed, else
        SuperLU).

    Returns
    -------
    StaticResult
        ``port_stiffness`` (N/m); ``amplification``; ``hinge_rotations`` (rad: the relative best-fit rotation
        of the two end cuts of each hinge zone); ``hinge_stresses`` (Pa: the largest von Mises stress in each
        hinge zone, :func:`neck_stresses`, except at a leaf's sharp corners, see below); ``stroke[p]`` (m: the
        displacement at p when the most loaded hinge reaches the allowable stress under a force at p). A leaf
        meets the bodies it joins at sharp re-entrant corners, where the elastic stress is singular: the FE peak
        there grows with every refinement of the mesh (it is kept in ``details["neck"]``, flagged
        ``singular``), so such a hinge's stress, and the stroke, is the closed form from its FE section
        forces, the nominal stress at the root, which converges. ``details["neck"]`` holds, per hinge, the FE section
        forces at the neck's centre (``moment`` N m, ``axial`` and ``shear`` N), the closed-form peak stress
        from them (``closed_form``, Pa: the largest |N| / (b h) + 6 |M_c + V x| / (b h^2) along the neck, K_t on
        the bending at the thinnest section, :func:`flexdyn.hinges.strength.peak_stress`),
        K_t, and where the FE peak is (``at``, m).

    Raises
    ------
    InputError
        When the description has no port, ``input_port`` is not one, or the safety factor is below 1.

    See Also
    --------
    flexdyn.prb.static : The same for the PRB model.

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load_example("single-hinge-lever")
    >>> model = fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2, body_size=5e-3))
    >>> st = fd.fem.static(model, input_port="tip", force=1.0, safety_factor=2.0)
    >>> round(float(st.port_stiffness["tip"])), round(st.hinge_stresses["H1"] / 1e6, 1)     # N/m, MPa
    (4327, 109.5)
    >>> round(float(fd.prb.static(fd.prb.build(mech)).port_stiffness["tip"]))              # PRB, rigid lever
    4530
    """
    mech = model.mesh.mechanism
    if mech is None or not mech.ports:
        raise InputError("static FE analysis: the description has no port to load", parameter="model")
    check_safety_factor(safety_factor)
    gs = {p.name: model.port_vector(p.name) for p in mech.ports}
    if input_port is None:
        input_port = mech.input_port(gs)
    lookup(gs, input_port, "port", parameter="input_port")
    cases = _PortCases.solve(model, gs, force, solver)
    u0 = model.expand(cases.column(input_port))
    neck = neck_stresses(model, u0)
    allowable = mech.material.yield_strength / safety_factor if mech.material.yield_strength else None
    stroke = _stroke(model, cases, allowable) if allowable and neck else {}
    return StaticResult(port_stiffness=cases.stiffness(), amplification=cases.amplification(),
                        hinge_rotations=_hinge_rotations(model, u0),
                        hinge_stresses={h: v["stress"] for h, v in neck.items()}, stroke=stroke,
                        load={"port": input_port, "force": force, "safety_factor": float(safety_factor),
                              "allowable_stress": allowable}, model="fem",
                        assumptions=_assumptions(model, input_port, force, safety_factor, allowable, neck),
                        details={"ndof": model.ndof, "idealization": model.idealization, "neck": neck,
                                 "displacements": cases.displacements(input_port)},
                        deflection=cases.column(input_port), source_model=model)


@dataclass(frozen=True, eq=False)
class _PortCases:
    """One load case per port: ``force`` along the port's direction at its node, every other port free.

    ``gs`` are the port vectors (u_p = g_p . u), ``U`` the free-DOF displacements, one column per port.
    """

    gs: dict[str, np.ndarray]
    U: np.ndarray
    force: float

    @classmethod
    def solve(cls, model: FEModel, gs: dict[str, np.ndarray], force: float, solver: str) -> _PortCases:
        columns = port_deflections(model, list(gs), force, solver)  # gs are model.port_vector of each port
        return cls(gs, np.column_stack([columns[p] for p in gs]), force)

    def column(self, port: str) -> np.ndarray:
        """Free-DOF displacements under the force at ``port``."""
        return self.U[:, list(self.gs).index(port)]

    def stiffness(self) -> dict[str, float]:
        """F / u_p at every port, N/m."""
        return {p: self.force / (g @ self.column(p)) for p, g in self.gs.items()}

    def amplification(self) -> dict[tuple[str, str], float]:
        """u_q / u_p under the force at p, for every pair of ports."""
        out = {}
        for p, g in self.gs.items():
            u_in = g @ self.column(p)
            out |= {(p, q): float(self.gs[q] @ self.column(p) / u_in) for q in self.gs if q != p}
        return out

    def displacements(self, port: str) -> dict[str, float]:
        """Displacement of every port under the force at ``port``, m."""
        return {p: float(g @ self.column(port)) for p, g in self.gs.items()}


def _hinge_rotations(model: FEModel, u_nodal: np.ndarray) -> dict[str, float]:
    """Relative best-fit rotation of the two end cuts of every hinge zone, rad."""
    nodes, rotations = model.mesh.nodes, {}
    for hinge in model.mesh.mechanism.hinges:
        left, right = model.mesh.hinge_sections[hinge.name]
        rotations[hinge.name] = (section_rotation(nodes[right], u_nodal[right])
                                 - section_rotation(nodes[left], u_nodal[left]))
    return rotations


def _assumptions(model: FEModel, input_port: str, force: float, safety_factor: float,
                 allowable: float | None, neck: dict) -> tuple[str, ...]:
    assumptions = (*model.assumptions, "linear static, small displacements",
                   "hinge rotation: relative best-fit rotation of the cuts at the ends of the hinge zone (neck plus "
                   "end strips)",
                   f"hinge stress: the largest von Mises stress in the hinge zone under {force:g} N at "
                   f"{input_port}, at the elements' nodes (extrapolated from each element's quadrature points with its "
                   "own shape functions, least squares, no averaging between elements); closed form beside it "
                   "from the FE section forces at the neck's centre")
    singular = [f"'{h}'" for h, v in neck.items() if v["singular"]]
    if singular:
        assumptions += (f"hinge{'s' if len(singular) > 1 else ''} {', '.join(singular)}: a leaf meets its bodies "
                        "at sharp re-entrant corners, where the elastic stress is singular (the FE peak there, "
                        "details['neck'][...]['von_mises'], grows without bound as the mesh is refined); its stress "
                        "and the stroke are the closed form from the FE section forces, the nominal stress at the "
                        "root: a real corner's radius raises it by its K_t (a corner-filleted profile models it)",)
    if allowable:
        assumptions += (f"stroke: a force at the port until the largest hinge stress reaches "
                        f"yield / {safety_factor:g} = {allowable / 1e6:.4g} MPa",)
    return assumptions


def _stroke(model: FEModel, cases: _PortCases, allowable: float) -> dict[str, float]:
    """Displacement at each port when its force brings the most loaded hinge to the allowable stress."""
    stroke = {}
    for p, g in cases.gs.items():
        u = cases.column(p)
        worst = max((v["stress"] for v in neck_stresses(model, model.expand(u)).values()), default=0.0)
        if worst > 0:
            stroke[p] = float(g @ u * allowable / worst)
    return stroke


def von_mises(sigma: np.ndarray) -> np.ndarray:
    """Von Mises equivalent stress of stress tensors.

    Parameters
    ----------
    sigma : ndarray, shape (..., 3, 3)
        Cauchy stress tensors, Pa.

    Returns
    -------
    ndarray, shape (...)
        The equivalent stress, Pa.
    """
    s = sigma
    normal = (s[..., 0, 0] - s[..., 1, 1]) ** 2 + (s[..., 1, 1] - s[..., 2, 2]) ** 2 + \
        (s[..., 2, 2] - s[..., 0, 0]) ** 2
    shear = s[..., 0, 1] ** 2 + s[..., 1, 2] ** 2 + s[..., 0, 2] ** 2
    return np.sqrt(0.5 * normal + 3.0 * shear)


def neck_stresses(model: FEModel, u_nodal: np.ndarray) -> dict[str, dict[str, Any]]:
    """Largest von Mises stress in every hinge zone, and the closed form from the FE section forces at its neck.

    Returns ``{hinge: {"von_mises": Pa, "principal": Pa, "at": (x, y) m, "moment": N m, "axial": N, "shear": N,
    "kt": K_t, "closed_form": Pa, "singular": bool, "stress": Pa}}``: the largest von Mises stress and the
    largest in-plane principal stress (in absolute value; the quantity the closed form estimates, equal to von
    Mises on a free surface in plane stress, about 1.13 times it in plane strain) over the notch, |x| <= l/2,
    farther than the neck thickness from a held node (the end strips, and the notch ends next to a clamped body,
    meet held nodes along a straight cut, where the FE field has corner peaks that belong to the clamp model, not
    to the hinge; a leaf's root corners next to the ground are left out for the same reason). They are evaluated
    at the nodes of every element (the peak of a notch is on its surface, which quadrature points do not reach),
    extrapolated from the element's quadrature points with its own shape functions (least squares; a linear field
    where it has fewer points than nodes, the 4-point tetrahedra), as CalculiX extrapolates its integration-point
    stresses. This is exact for a straight-sided quadratic element (its stress is linear) and bounded where a
    curved element's mapping degenerates at a node: a circular or corner-filleted notch meets the cut that ends
    its zone tangentially, leaving an element with a zero angle at the tangent point, where the displacement
    gradient evaluated at the node itself gave 27 MPa at 4 elements across the neck of a lever whose neck peak is
    12 MPa (bench/fem_neck_stress.py);
    the section forces are the averages over the whole neck (N and V are constant along an unloaded neck and M
    linear, so the average is the value at the centre, x = 0, also for a neck thinnest elsewhere; the length is
    the sum of its quadrature points' dA / h(x), the length they cover: a slice one neck thickness long, used
    before, caught parts of elements and gave mirror-image leaves of an XY stage moments 4 % apart at 4
    elements across their neck, 0.01 % now).
    ``singular``: the peak is at a sharp re-entrant corner, where a leaf (or a contour that meets its end face at
    an angle: parabolic, hyperbolic, custom) meets a body taller than its end face;
    the elastic stress there is singular and the FE peak grows without bound as the mesh is refined (a leaf
    parallelogram, l 4 mm, t 0.5 mm: 48, 60, 81, 102 MPa at 2, 4, 8, 16 elements across the neck, while the
    closed form stays at 38-39 MPa). ``stress`` is the hinge's stress for the stroke: ``closed_form`` where
    ``singular``, else ``von_mises``.

    Parameters
    ----------
    model : FEModel
        The assembled model.
    u_nodal : ndarray, shape (n_nodes, dim)
        Nodal displacements, m.

    Returns
    -------
    dict of str to dict
        Per hinge, as above (empty when the mesh carries no mechanism).
    """
    mesh, mech = model.mesh, model.mesh.mechanism
    out: dict[str, dict[str, Any]] = {}
    held = cKDTree(mesh.nodes[mesh.clamped]) if len(mesh.clamped) else None
    for hinge in mech.hinges if mech is not None else ():
        region = f"hinge:{hinge.name}"
        if region not in mesh.region_names:
            continue
        elements = np.flatnonzero(mesh.region == mesh.region_names.index(region))
        zone = hinge_zone(hinge)
        peak, normal, where = _peak_stresses(model, u_nodal, elements, zone, held)
        moment, axial, shear = _section_forces(model, u_nodal, elements, zone)
        kt = float(stress_concentration(hinge.profile).kt)
        # M(x) = M_c + (dM/dx) x along the neck, dM/dx = -shear here (M = -int sigma_xx y, V = int tau_xy)
        closed = float(peak_stress(hinge.profile, model.thickness, moment, shear=-shear, axial=axial))
        singular = _at_a_sharp_corner(mech, hinge, zone, where)
        out[hinge.name] = {"von_mises": peak, "principal": normal, "at": [float(c) for c in where],
                           "moment": moment, "axial": axial, "shear": shear, "kt": kt, "closed_form": closed,
                           "singular": singular, "stress": closed if singular else peak}
    return out


#: Contours whose ends run into the end faces tangentially (the notch's edge is vertical there): no corner.
_TANGENT_ENDS = frozenset({"circular", "elliptical", "corner-filleted"})


def _at_a_sharp_corner(mech, hinge, zone, where) -> bool:
    """Whether the FE peak ``where`` (m) is at a sharp re-entrant corner: within half the neck thickness of an
    end-face corner where the contour meets the end face at an angle (a leaf, a parabolic, hyperbolic or custom
    contour) and beyond which the body it joins is taller than the end face (the circular, elliptical and
    corner-filleted contours run into the faces tangentially, and a corner next to a clamp is left out of the
    peak already)."""
    if hinge.profile is None or hinge.profile.type in _TANGENT_ENDS:
        return False
    import shapely  # loaded with every description (flexdyn.mechanism.geometry)

    t, half = zone.t_min, zone.length / 2
    for end, name in zip((-1.0, 1.0), hinge.between, strict=True):
        outline = mech.body(name).outline
        if outline is None:
            continue
        body, face = shapely.Polygon(outline), float(zone.thickness(end * half)) / 2
        for side in (-1.0, 1.0):
            corner, beyond = zone.to_global([[end * half, side * face], [end * (half + t / 4), side * (face + t / 4)]])
            if body.contains(shapely.Point(beyond)) and np.linalg.norm(np.asarray(where)[:2] - corner) < t / 2:
                return True
    return False


def _peak_stresses(model: FEModel, u_nodal: np.ndarray, elements: np.ndarray, zone, held):
    """The largest von Mises and in-plane principal stress (Pa) at the nodes of ``elements`` over the notch,
    farther than the neck thickness from a held node, and where the von Mises peak is (m)."""
    peak, normal, where = 0.0, 0.0, np.zeros(model.dim)
    for sigma, x in _nodal_stresses(model, u_nodal, elements):
        flat = x.reshape(-1, x.shape[-1])
        in_neck = np.abs(local_coordinates(zone, flat)[:, 0]) <= zone.length / 2 * (1 + 1e-9)
        if held is not None:
            in_neck &= held.query(flat)[0] > zone.t_min
        vm = np.where(in_neck.reshape(vm_shape := x.shape[:2]), von_mises(sigma), 0.0)
        k = np.unravel_index(int(np.argmax(vm)), vm_shape)
        if vm[k] > peak:
            peak, where = float(vm[k]), x[k]
        in_plane = sigma if model.dim == 3 else sigma[..., :2, :2]  # plane strain's sigma_zz is no bending
        principal = np.abs(np.linalg.eigvalsh(in_plane)).max(axis=-1)
        normal = max(normal, float(np.max(np.where(in_neck.reshape(vm_shape), principal, 0.0))))
    return peak, normal, where


def _nodal_stresses(model: FEModel, u_nodal: np.ndarray, elements: np.ndarray):
    """Stress tensors (e, a, 3, 3), Pa, at the nodes x (e, a, dim), m, of every element, chunk by chunk:
    extrapolated from the quadrature points (see :func:`neck_stresses`)."""
    fmesh = model.mesh
    intorder = model.details.get("intorder", 4 if fmesh.dim == 2 else 2)
    for part, _, grad, _, _ in element_fields(model, u_nodal, elements):
        shapes = _part_geometry(fmesh, part, "quadrature", intorder)[0][:, 0, :].T  # (q, a): reference, any element
        if shapes.shape[0] >= shapes.shape[1]:  # the element's own shape functions, least squares
            extrapolate = np.linalg.pinv(shapes)  # (a, q)
        else:  # fewer points than nodes (4-point tetrahedra): linear in the reference coordinates
            extrapolate = _linear_extrapolation(fmesh, intorder)
        xn = fmesh.nodes[fmesh.cells[part]]
        yield np.einsum("aq,eqij->eaij", extrapolate, stress_tensor(model, grad)), xn


def _linear_extrapolation(fmesh: FEMesh, intorder: int) -> np.ndarray:
    """(a, q): the values at the element's nodes of the least-squares linear field (reference coordinates) through
    values at its quadrature points."""
    from skfem.quadrature import get_quadrature

    smesh, element, dofs = _skfem_setup(fmesh)
    points = get_quadrature(element.refdom, intorder)[0]  # (dim, q), the rule element_fields uses
    nodes = _reference_nodes(smesh, element, dofs, fmesh.cells.shape[1], fmesh.dim)
    fit = np.vstack([np.ones(points.shape[1]), points]).T
    return np.vstack([np.ones(nodes.shape[1]), nodes]).T @ np.linalg.pinv(fit)


def _section_forces(model: FEModel, u_nodal: np.ndarray, elements: np.ndarray, zone) -> tuple[float, float, float]:
    """Bending moment at the neck's centre x = 0 (N m), axial and shear force (N): averages over the whole neck
    (see :func:`neck_stresses`), every cut |x| < l/2 crossing the whole ligament and the neck alone. N and V are
    constant along an unloaded neck and M linear, so they are its N, V and M_c, the forces
    :func:`~flexdyn.hinges.strength.peak_stress` takes (also when the neck is thinnest elsewhere than its centre:
    a tapered custom contour)."""
    scale = model.thickness if model.dim == 2 else 1.0
    depth = 1.0 if model.dim == 2 else model.thickness  # 3D: dx is a volume, b thick
    c, s = np.cos(zone.axis), np.sin(zone.axis)
    R = np.array([[c, s], [-s, c]])
    moment = axial = shear = length = 0.0
    for _, _, grad, dx, x in element_fields(model, u_nodal, elements):
        local_sigma = np.einsum("ij,...jk,lk->...il", R, stress_tensor(model, grad)[..., :2, :2], R)
        loc = local_coordinates(zone, x.reshape(-1, x.shape[-1]))
        inside = np.abs(loc[:, 0]) <= zone.length / 2  # the neck, not its end strips
        area, xl, yl = dx.ravel()[inside], loc[inside, 0], loc[inside, 1]
        sxx, txy = local_sigma[..., 0, 0].ravel()[inside], local_sigma[..., 0, 1].ravel()[inside]
        axial += scale * float(np.sum(area * sxx))
        moment -= scale * float(np.sum(area * sxx * yl))
        shear += scale * float(np.sum(area * txy))
        length += float(np.sum(area / zone.thickness(xl))) / depth  # the slice's length, as its points cover it
    if length <= 0.0:  # no quadrature point in the neck: no section forces to tell
        return np.nan, np.nan, np.nan
    return moment / length, axial / length, shear / length


def face_moment_loads(fmesh: FEMesh, face_nodes: np.ndarray, centre, normal, moment: float,
                      thickness: float) -> dict[int, np.ndarray]:
    """Nodal forces of a pure moment (N m, about z) applied as a linear traction on a straight face.

    The traction is sigma = -M s / I along ``normal`` (outward), s the coordinate along the face from ``centre``
    and I = b H^3 / 12; the consistent nodal forces come from 3-point Gauss quadrature on the quadratic edges.

    Parameters
    ----------
    fmesh : FEMesh
        A 2D mesh.
    face_nodes : ndarray of int
        The nodes of the straight face.
    centre : array_like, shape (2,)
        The point of the face the moment is about, m.
    normal : array_like, shape (2,)
        The face's outward normal.
    moment : float
        The moment about z, N m.
    thickness : float
        Plate thickness b, m.

    Returns
    -------
    dict of int to ndarray
        Node -> force (2,), N (totals over the thickness).
    """
    nodes = fmesh.nodes
    on_face = np.zeros(nodes.shape[0], dtype=bool)
    on_face[face_nodes] = True
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    tangent = np.array([-n[1], n[0]])
    s = (nodes[:, :2] - np.asarray(centre)) @ tangent
    height = np.ptp(s[face_nodes])
    inertia = thickness * height**3 / 12
    edges = []
    for a, b, m in ((0, 1, 3), (1, 2, 4), (2, 0, 5)):
        sel = on_face[fmesh.cells[:, a]] & on_face[fmesh.cells[:, b]] & on_face[fmesh.cells[:, m]]
        edges.append(fmesh.cells[sel][:, [a, b, m]])
    edges = np.vstack(edges)
    gauss = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
    weights = np.array([5.0, 8.0, 5.0]) / 9.0
    loads: dict[int, np.ndarray] = {}
    for a, b, m in edges:
        half = abs(s[b] - s[a]) / 2
        for xi, w in zip(gauss, weights, strict=True):
            shape = np.array([xi * (xi - 1) / 2, xi * (xi + 1) / 2, 1 - xi**2])
            sq = shape @ s[[a, b, m]]
            traction = -moment * sq / inertia * n * thickness  # per unit length of the face, N/m
            for node, nval in zip((a, b, m), shape, strict=True):
                loads[int(node)] = loads.get(int(node), np.zeros(2)) + w * half * nval * traction
    return loads


@dataclass(frozen=True, eq=False)
class HingeStiffness:
    """Rotational stiffness of one hinge from FE.

    Attributes
    ----------
    stiffness : float
        Neck stiffness M / theta with the strips' compliance removed, N m/rad.
    rotation : float
        Rotation read on the cut (rad) for ``moment``.
    moment : float
        Applied moment, N m.
    strip_compliance : float
        Beam compliance of the two end strips that was removed, rad/(N m).
    model : FEModel
        The model of the isolated hinge (for a CalculiX cross-check).
    loads : dict
        The nodal forces of the moment.
    section : ndarray
        Nodes of the cut where the rotation is read.
    idealization : str
    ndof : int
    assumptions : tuple of str
    details : dict
        ``displacement``: the nodal displacements (n, 2) of the isolated hinge, m.
    """

    stiffness: float
    rotation: float
    moment: float
    strip_compliance: float
    model: FEModel
    loads: dict[int, np.ndarray]
    section: np.ndarray
    idealization: str
    ndof: int
    assumptions: tuple[str, ...] = ()
    details: dict[str, Any] = field(default_factory=dict)

    def plot(self, ax=None):
        """The deformed isolated hinge under the moment; returns the Axes."""
        return plot_deformed(self.model.mesh, self.details["displacement"], ax=ax,
                             title=f"hinge: K = {self.stiffness:.5g} N m/rad ({self.idealization})")

    def stiffness_from_rotation(self, rotation: float) -> float:
        """The neck stiffness for another solver's rotation of the same cut under the same loads."""
        return 1.0 / (rotation / self.moment - self.strip_compliance)


def block_height(profile) -> float:
    """Height of the blocks of the isolated-hinge model: the end-face height, or the hinge length if larger.

    Notch hinges end in faces as tall as the links they join (2R + t for a circular notch). A leaf or a flat
    neck is as thin at its ends as in its middle and joins much taller bodies; blocks of its length in height
    give it the root compliance it has in a mechanism.
    """
    return max(float(profile.height), float(profile.length))


def _isolated_hinge(profile, material: Material, b: float) -> Mechanism:
    """The hinge between two blocks, each twice the strip length long (at least the hinge length if taller)."""
    probe = Hinge("hinge", ("clamp", "block"), np.zeros(2), 0.0, profile)
    zone = hinge_zone(probe)
    half, height = zone.length / 2, block_height(profile)
    block = 2 * zone.strip if height == zone.height else max(2 * zone.strip, height)

    def rect(x0, x1):
        return np.array([[x0, -height / 2], [x1, -height / 2], [x1, height / 2], [x0, height / 2]])

    mass = material.rho * b * block * height
    clamp = Body("clamp", True, mass, np.array([-half - block / 2, 0.0]), 0.0, rect(-half - block, -half))
    moving = Body("block", False, mass, np.array([half + block / 2, 0.0]), 0.0, rect(half, half + block))
    return Mechanism("isolated hinge", "flexdyn.fem.static.hinge_stiffness", material, b, (clamp, moving),
                     (probe,))


def hinge_stiffness(profile, material: Material, b: float, idealization: str = "plane-stress",
                    elements_across_neck: float = 4, body_size: float | None = None, moment: float = 1.0,
                    solver: str = "auto", progress: Callable | None = None) -> HingeStiffness:
    """FE rotational stiffness of a single hinge, N m/rad (compare with ``flexdyn.hinges.stiffness``).

    Parameters
    ----------
    profile : flexdyn.hinges profile
        The notch (``flexdyn.hinges.make_profile``).
    material : Material
        E (Pa), nu and density (kg/m^3).
    b : float
        Out-of-plane width (plate thickness), m.
    idealization : {"plane-stress", "plane-strain"}
        The 2D idealisation.
    elements_across_neck : float
        Elements across the thinnest section (see :func:`flexdyn.fem.mesh`).
    body_size : float, optional
        Largest element size in the blocks, m.
    moment : float
        Applied moment, N m (linear: the stiffness does not depend on it).
    solver : {"auto", "cholmod", "pardiso", "superlu"}
        Sparse direct solver ("auto": CHOLMOD when installed, else SuperLU).
    progress : callable, optional
        ``progress(stage, fraction)`` for the mesh and the assembly.

    Returns
    -------
    HingeStiffness
        The neck stiffness (N m/rad), the rotation read, the strips' compliance removed, and the model, loads
        and cut (for a CalculiX cross-check).

    Raises
    ------
    InputError
        For an idealisation other than plane stress or plane strain.
    """
    if idealization not in ("plane-stress", "plane-strain"):
        raise InputError(f"idealization={idealization!r}: the stiffness of one hinge is computed in "
                         "plane-stress or plane-strain", parameter="idealization")
    mech = _isolated_hinge(profile, material, b)
    zone = hinge_zone(mech.hinges[0])
    fmesh = mesh(mech, elements_across_neck=elements_across_neck, body_size=body_size, progress=progress)
    model = build(mech, fmesh, idealization, progress=progress)
    loc = local_coordinates(zone, fmesh.nodes)
    x_end = float(np.max(loc[:, 0]))
    face = np.flatnonzero(np.abs(loc[:, 0] - x_end) < 1e-9 * zone.height)
    loads = face_moment_loads(fmesh, face, zone.to_global([x_end, 0.0])[0], [np.cos(zone.axis),
                              np.sin(zone.axis)], moment, b)
    u = solve(model, loads, solver)
    section = fmesh.hinge_sections[zone.name][1]
    theta = section_rotation(fmesh.nodes[section], u[section])
    modulus = material.E if idealization == "plane-stress" else material.E_plane_strain
    # prismatic strips (blocks of the end-face height) bend as beams; strips inside taller blocks do not
    prismatic = block_height(profile) == zone.height
    strips = 2 * 12 * zone.strip / (modulus * b * zone.height**3) if prismatic else 0.0
    stiffness = 1.0 / (theta / moment - strips)
    assumptions = (
        *model.assumptions,
        "isolated hinge: left block clamped at the end of its strip, pure moment as a linear traction on the "
        "right block's end face, rotation = best-fit rotation of the cut at the end of the right strip",
        f"beam compliance of the two end strips ({zone.strip * 1e3:.3g} mm each) removed: "
        f"{strips * moment / theta * 100:.3g} % of the rotation" if prismatic else
        f"blocks {block_height(profile) * 1e3:.3g} mm tall (the hinge length): root compliance included",
    )
    return HingeStiffness(stiffness, theta, moment, strips, model, loads, section, idealization, model.ndof,
                          assumptions, {"displacement": u})


def calibrate(mech: Mechanism, idealization: str = "plane-stress", elements_across_neck: float = 4,
              progress: Callable | None = None) -> dict[str, float]:
    """FE rotational stiffness of every hinge of the mechanism, {hinge name: N m/rad}.

    Each hinge is modelled in isolation (:func:`hinge_stiffness`) with the mechanism's material and plate
    thickness; hinges known only by a stiffness keep it. Identical notches are computed once.

    Parameters
    ----------
    mech : Mechanism
        The description.
    idealization : {"plane-stress", "plane-strain"}
        The 2D idealisation.
    elements_across_neck : float
        Elements across the thinnest section of each neck.
    progress : callable, optional
        ``progress(stage, fraction)``.

    Returns
    -------
    dict of str to float
        Hinge name -> rotational stiffness, N m/rad.

    Raises
    ------
    InputError
        For a hinge with neither a profile nor a stiffness.
    """
    out = {}
    cache: dict[tuple, float] = {}
    for hinge in mech.hinges:
        if hinge.profile is None:
            if hinge.stiffness is None:
                raise InputError(f"hinge '{hinge.name}': neither a profile nor a stiffness")
            out[hinge.name] = float(hinge.stiffness)
            continue
        params = dict(hinge.profile.params)
        if all(np.isscalar(v) for v in params.values()):  # identical notches are computed once
            key = (hinge.profile.type, tuple(sorted((k, float(v)) for k, v in params.items())))
        else:  # sampled or callable contours: no cheap identity, one FE model each
            key = ("id", id(hinge.profile))
        if key not in cache:
            cache[key] = hinge_stiffness(hinge.profile, mech.material, mech.thickness, idealization,
                                         elements_across_neck, progress=progress).stiffness
        out[hinge.name] = cache[key]
    return out


def calibrated(mech: Mechanism, stiffness: dict[str, float]) -> Mechanism:
    """A copy of the mechanism with ``Hinge.stiffness`` set from ``stiffness`` (the PRB engine uses it).

    Parameters
    ----------
    mech : Mechanism
        The description.
    stiffness : dict of str to float
        Hinge name -> rotational stiffness, N m/rad (:func:`calibrate`); hinges not named keep theirs.

    Returns
    -------
    Mechanism
        The copy.

    Raises
    ------
    InputError
        When a name is not a hinge of the mechanism.
    """
    for name in stiffness:
        lookup(mech.hinges, name, "hinge", parameter="stiffness")
    hinges = tuple(dataclasses.replace(h, stiffness=float(stiffness[h.name])) if h.name in stiffness else h
                   for h in mech.hinges)
    return dataclasses.replace(mech, hinges=hinges)
