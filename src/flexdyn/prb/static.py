"""Static stiffness, amplification, hinge rotations and stresses, and stroke of a linear model.

With ``G = A K^-1 A^T`` the port compliance matrix (``A`` the port rows), the stiffness at port p with every
other port free is ``1 / G_pp`` and the displacement amplification from input i to output o is ``G_oi / G_ii``.
Hinge stresses: the bending moment at the neck centre (``K theta`` for the PRB; from the element forces for the
compliance model, with the axial force) through the hinge library's stress function; in the compliance model
also the nominal beam stress along the hinge, where the shear force makes the moment vary (an S-bent hinge).
The stroke at a port is the displacement there when the first hinge reaches its allowable stress
``yield / safety_factor``.

Examples
--------
>>> from flexdyn.prb import build
>>> from flexdyn.prb.generators import lever
>>> st = static(build(lever(stiffness=10.0)), input_port="input")
>>> round(st.port_stiffness["input"], 6), round(st.amplification[("input", "output")], 12)
(25000.0, 3.0)
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..results import StaticResult
from .strength import hinge_stress

__all__ = ["static"]


def static(model, input_port: str | None = None, force: float = 1.0, safety_factor: float = 2.0,
           loads: dict[str, float] | None = None) -> StaticResult:
    """Static analysis of a :class:`~flexdyn.prb.LinearModel`.

    Parameters
    ----------
    model : LinearModel
    input_port : str, optional
        Port of the load case (default: the port named "input", else the first port).
    force : float
        Load at the input port along its direction, N (N m on a rotational channel).
    safety_factor : float
        Allowable stress = yield strength / ``safety_factor`` (for ``stroke``).
    loads : dict of str to float, optional
        A load case on several ports at once (e.g. the two pushes of a bridge amplifier), N; it replaces
        ``force`` at ``input_port`` for the hinge rotations and stresses, and ``details["displacements"]`` gives
        every port's displacement under it. Stiffness, amplification and stroke stay single-port quantities.
    """
    if not (np.isfinite(safety_factor) and safety_factor >= 1.0):
        raise InputError(f"safety factor = {safety_factor:g}, must be a finite number >= 1 (allowable stress = "
                         "yield strength / safety factor)")
    mech = model.mechanism
    ports = list(model.ports)
    if not ports:
        raise InputError(f"mechanism '{mech.name}': no ports, so no port stiffness or amplification")
    if input_port is None:
        input_port = "input" if "input" in model.ports else ports[0]
    model.port(input_port)
    w = np.linalg.eigvalsh(model.K)
    if w.min() <= 1e-12 * max(abs(w).max(), 1e-300):
        raise InputError(f"mechanism '{mech.name}': the stiffness matrix is singular (a motion without any "
                         "spring); no static solution")
    A = np.array([model.ports[p] for p in ports])
    flex = np.linalg.solve(model.K, A.T)
    G = A @ flex
    i = ports.index(input_port)
    with np.errstate(divide="ignore"):
        port_stiffness = {p: float(1.0 / G[k, k]) if G[k, k] > 0 else float("inf") for k, p in enumerate(ports)}
    amplification = {(input_port, p): float(G[k, i] / G[i, i]) for k, p in enumerate(ports) if k != i}

    if loads:
        for p in loads:
            model.port(p)
        q = sum(flex[:, ports.index(p)] * float(f) for p, f in loads.items())
    else:
        q = flex[:, i] * force
    rotations = {h: float(row @ q) for h, row in model.hinge_rotations.items()}
    stresses, allowable, notes = {}, {}, []
    for name in model.hinge_rotations:
        stress = _stress(model, name, q)
        if stress is None:
            notes.append(f"hinge '{name}': no profile or no yield strength, so no stress or stroke limit")
            continue
        stresses[name] = stress
        allowable[name] = mech.material.yield_strength / safety_factor

    stroke = {}
    if allowable:
        for k, p in enumerate(ports):
            unit = flex[:, k]
            ratios = [_stress(model, h, unit) / allowable[h] for h in allowable]
            worst = max(ratios)
            if worst > 0:
                stroke[p] = float(G[k, k] / worst)

    load = {"port": input_port, "force": float(force)} if not loads else {"ports": {p: float(f) for p, f in
                                                                                  loads.items()}}
    load |= {"safety_factor": float(safety_factor),
            "allowable_stress": mech.material.yield_strength / safety_factor
            if mech.material.yield_strength else None}
    assumptions = (*model.assumptions,
                   "stresses: maximum bending stress at the neck (stress concentration per the hinge library), "
                   "plus the axial stress in the compliance model", *notes)
    return StaticResult(port_stiffness=port_stiffness, amplification=amplification, hinge_rotations=rotations,
                        hinge_stresses=stresses, stroke=stroke, load=load, model=model.hinge_model,
                        assumptions=assumptions,
                        details={"displacements": {p: float(model.ports[p] @ q) for p in ports},
                                 "port_compliance": {p: {r: float(G[a, b]) for b, r in enumerate(ports)}
                                                     for a, p in enumerate(ports)},
                                 "allowable_rotation": _allowable_rotations(model, allowable)},
                        deflection=q, source_model=model)


def _loads(model, name: str, q: np.ndarray) -> tuple[float, float]:
    """Bending moment at the neck centre and axial force of hinge ``name`` for coordinates ``q``."""
    if model.hinge_model == "compliance":
        D, K_e, length = model.hinge_elements[name]
        fx, fy, mz = K_e @ (D @ q)
        # The free-end loads (F_x, F_y, M_z) carried back to the neck centre, l/2 towards the clamp.
        return float(mz + fy * length / 2), float(fx)
    return float(model.hinge_stiffness[name] * (model.hinge_rotations[name] @ q)), 0.0


def _stress(model, name: str, q: np.ndarray) -> float | None:
    mech = model.mechanism
    hinge = mech.hinge(name)
    if hinge.profile is None or mech.material.yield_strength is None:
        return None
    moment, axial = _loads(model, name, q)
    at_neck = hinge_stress(hinge.profile, moment, axial, mech.thickness)
    if model.hinge_model != "compliance":
        return at_neck
    # A hinge guided at both ends (parallelogram, clamped-clamped) bends in an S: the moment vanishes at the neck
    # centre and peaks towards the ends, where the section is thicker. Beam stress along the hinge, M(x) =
    # M_c - F_y x (x from the neck centre towards the free end), nominal (K_t belongs to the neck).
    _, K_e, length = model.hinge_elements[name]
    fy = float((K_e @ (model.hinge_elements[name][0] @ q))[1])
    x = np.linspace(-length / 2, length / 2, 201)
    h = np.asarray(hinge.profile.thickness(x), dtype=float)
    b = mech.thickness
    along = np.abs(moment - fy * x) * 6.0 / (b * h**2) + abs(axial) / (b * h)
    return float(max(at_neck, along.max()))


def _allowable_rotations(model, allowable: dict[str, float]) -> dict[str, float]:
    """Hinge rotation at which the allowable stress is reached under a pure moment (PRB), rad."""
    out = {}
    mech = model.mechanism
    for name, sigma in allowable.items():
        if model.hinge_model == "compliance":
            continue
        per_rad = hinge_stress(mech.hinge(name).profile, model.hinge_stiffness[name], 0.0, mech.thickness)
        out[name] = float(sigma / per_rad)
    return out
