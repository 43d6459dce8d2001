"""What ``flexdyn analyze`` computes, callable from Python: the PRB model of a mechanism and what it says.

:func:`analyze` builds the PRB model of a mechanism and returns a :class:`PRBAnalysis`: its modes, the
equivalent stiffness and inertia of a 1-DOF mechanism, and the statics at its translational ports; ``to_dict()``
is the JSON of ``flexdyn analyze --json`` (without ``files``).

Examples
--------
>>> import flexdyn as fd
>>> result = fd.prb.analyze(fd.load_example("lever-1-3"))
>>> result.model.dof, round(result.to_dict()["modes"][0]["frequency"], 1)
(1, 240.2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .assembly import build
from .equivalent import equivalent
from .modal import modal
from .static import static
from .validity import WARN_ABOVE, compliance_warnings, neck_warning

__all__ = ["OUT_OF_PLANE_BELOW", "WARN_ABOVE", "PRBAnalysis", "analyze", "model_warnings"]

#: Effective mass at a port: its SI unit by the port's kind.
_EFFECTIVE_UNITS = {"m": "kg", "rad": "kg m^2"}


@dataclass(frozen=True, eq=False, repr=False)
class PRBAnalysis:
    """The PRB model of a mechanism with its modes, equivalent stiffness and inertia, and statics.

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    modes : ModalResult
        Every mode of the model.
    equivalent : Equivalent or None
        K_eq, J_eq and their breakdowns (one-DOF models only).
    static : StaticResult or None
        The statics at the translational ports (None without one).
    assumptions : tuple of str
        The model's, and a hinge model asked for that does not apply.
    warnings : tuple of str
        Where the model's own assumptions are measurably off for this mechanism (:func:`model_warnings`).
    """

    model: Any
    modes: Any
    equivalent: Any
    static: Any
    assumptions: tuple[str, ...]
    warnings: tuple[str, ...] = ()

    def __repr__(self) -> str:
        f = self.modes.frequencies
        return (f"<PRBAnalysis of '{self.model.mechanism.name}' ({self.hinge_model}): {self.model.dof} DOF, "
                f"{len(f)} mode{'s' if len(f) != 1 else ''} from {f[0]:.4g} Hz, {len(self.assumptions)} "
                f"assumption{'s' if len(self.assumptions) != 1 else ''}>")

    @property
    def hinge_model(self) -> str:
        """The hinge model: "prb", "compliance", "lumped", or the FE hinge model ("fe-3d", ...)."""
        return self.model.fe_hinges or self.model.hinge_model

    def to_dict(self) -> dict:
        """The JSON of ``flexdyn analyze --json`` (SI units; without ``files``).

        Returns
        -------
        dict
            With an FE hinge model, ``fe_hinges`` gives each hinge's FE compliance: ``model``, ``matrix`` (SI),
            ``stiffness`` (N m/rad), ``stiffness_error`` (relative), ``ndof``, ``source`` and ``cache_path``.
        """
        model, modes, mech = self.model, self.modes, self.model.mechanism
        data: dict = {
            "mechanism": mech.name, "source": mech.source, "hinge_model": self.hinge_model, "dof": model.dof,
            "coordinates": list(model.coordinates),
            "modes": [{"frequency": float(f), "damping_ratio": float(z),
                       "effective_mass": {p: float(m[i]) for p, m in modes.effective_mass.items()}}
                      for i, (f, z) in enumerate(zip(modes.frequencies, modes.damping_ratios, strict=True))],
            "effective_mass_units": {p: _EFFECTIVE_UNITS[model.port_units.get(p, "m")] for p in modes.effective_mass},
            "hinge_stiffness": dict(model.hinge_stiffness),
            "damping": model.damping,
            "assumptions": list(self.assumptions),
            "warnings": list(self.warnings),
        }
        if model.fe_hinges:
            data["fe_hinges"] = _fe_hinges(mech)
        if self.equivalent is not None:
            data.update(self.equivalent.to_dict())
            data["damping_ratio"] = self.equivalent.damping_ratio
        if self.static is not None:
            st = self.static
            data["static"] = {
                "load": st.load, "port_stiffness": st.port_stiffness,
                "amplification": {f"{i}->{o}": v for (i, o), v in st.amplification.items()},
                "hinge_rotations": st.hinge_rotations, "hinge_stresses": st.hinge_stresses,
                "hinge_forces": st.details["hinge_forces"],
                "stroke": st.stroke, "allowable_rotation": st.details["allowable_rotation"],
            }
        return data


def analyze(mech, hinge_model: str | None = None, safety_factor: float = 2.0, *,
            names: dict[str, str] | None = None) -> PRBAnalysis:
    """The PRB model of ``mech`` with its modes, K_eq/J_eq (one DOF) and statics (translational ports).

    Parameters
    ----------
    mech : Mechanism
        From :func:`flexdyn.load` or :func:`flexdyn.load_example`.
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the description's hinge model (a lumped description keeps its own; an assumption says so).
        The FE hinge models need the hinges' FE compliances: :func:`flexdyn.compare.analyze_prb` computes
        them (:func:`flexdyn.compare.with_fe_hinges`).
    safety_factor : float
        Allowable stress = yield strength / safety factor, for the stroke.
    names : dict of str to str, optional
        How the caller calls ``hinge_model`` in the assumptions (the command line: ``--hinge-model``).

    Returns
    -------
    PRBAnalysis
    """
    model = build(mech, hinge_model=hinge_model)
    assumptions = list(model.assumptions)
    if hinge_model is not None and model.hinge_model == "lumped":
        said = (names or {}).get("hinge_model")
        what = f"{said} {hinge_model}" if said else f"hinge_model={hinge_model!r}"
        assumptions.append(f"{what} does not apply: a [lumped] description has no drawn hinges, so its lumped "
                           "model was used")
    real_ports = [p for p in model.ports if model.port_units[p] == "m"]
    modes = modal(model)
    statics = static(model, safety_factor=safety_factor) if real_ports else None
    return PRBAnalysis(model, modes, equivalent(model) if model.dof == 1 else None, statics, tuple(assumptions),
                       model_warnings(model, modes, names, statics=statics, safety_factor=safety_factor))


def model_warnings(model, modes, names: dict[str, str] | None = None, *, statics=None,
                   safety_factor: float = 2.0) -> tuple[str, ...]:
    """Where the revolute PRB's assumptions are measurably off for this mechanism, each by more than 5 %.

    Two checks, each against a model flexdyn has at hand (:mod:`flexdyn.prb.validity`): (1) every profiled
    hinge's beam-theory stiffness against flexdyn's fit to its plane-stress FE (:mod:`flexdyn.hinges.fitted`),
    which finds stubby necks (t/R near 1, short leaves) where beam theory is too stiff; beyond the fit's range
    (t/R above 1) beam theory is not valid and the warning says so with the fit's bound; (2) every number
    ``analyze`` prints against the PRB with each hinge's full compliance (hinge model "compliance"), one
    warning per family: the modes up to the working mode and the working mode itself (the smallest effective
    mass at the output), each port's stiffness and stroke, each amplification; it finds mechanisms where the
    hinges' axial and shear compliance matter (a stiff actuator in series with the hinges, a leaf loaded along
    its length in an amplifier's working mode). And, for every hinge model, (3) a plate not much thicker than
    a neck (b < 2 t), where the first mode may be one the planar models do not have: a neck's out-of-plane
    bending stiffness is ``b^2 int h^-3 / int h^-1`` times its in-plane one (Euler-Bernoulli both ways:
    ``(b/t)^2`` for a leaf, less for a notch, whose thick parts stiffen the out-of-plane bending less), so a
    body swinging on it out of the plane has about the square root of that times its in-plane frequency (a new
    user's circular notch at b/t = 0.59: 0.43 estimated, 0.36 by the 3D FE, 20.3 Hz out of the plane under
    55.6 Hz in it).

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.
    modes : ModalResult
        Its modes.
    names : dict of str to str, optional
        How the caller calls ``hinge_model`` (the command line: ``--hinge-model``).
    statics : StaticResult, optional
        Its statics (:func:`flexdyn.prb.static`), for the port and amplification checks; None: modes only.
    safety_factor : float
        Of the strokes in ``statics``.

    Returns
    -------
    tuple of str
        The warnings, empty when none applies (and for other hinge models than "prb").

    Examples
    --------
    >>> import flexdyn as fd
    >>> from flexdyn.prb import build, modal, static
    >>> model = build(fd.load_example("bridge-amplifier"))    # pins cannot carry its working mode
    >>> modes = modal(model)
    >>> found = model_warnings(model, modes, statics=static(model))
    >>> [("1771 -> 1205 Hz" in w, "475.9 kN/m -> 202.1 kN/m" in w) for w in found]
    [(True, False), (False, True)]
    """
    out_of_plane = _out_of_plane(model.mechanism)
    if model.hinge_model != "prb" or model.fe_hinges:
        return out_of_plane
    flag = (names or {}).get("hinge_model", "hinge_model")
    mech = model.mechanism
    necks: dict[str, list[str]] = {}  # one warning per distinct finding, naming every hinge it concerns
    for hinge in mech.hinges:
        if hinge.profile is not None and hinge.stiffness is None and hinge.name in model.hinge_stiffness:
            text = neck_warning(hinge, model.hinge_stiffness[hinge.name], mech, flag)
            if text:
                necks.setdefault(text, []).append(f"'{hinge.name}'")
    found = [f"hinge{'s' if len(names_) > 1 else ''} {', '.join(names_)}: {text}" for text, names_ in necks.items()]
    found += compliance_warnings(model, modes, statics, flag, safety_factor)
    return (*out_of_plane, *found)


#: Below this plate thickness / neck thickness a warning says the first mode may be out of the plane.
OUT_OF_PLANE_BELOW = 2.0


def _out_of_plane(mech) -> tuple[str, ...]:
    """A warning naming the hinges whose neck is more than half the plate thickness (b / t < 2), if any."""
    if mech.lumped is not None:
        return ()
    thin = {h.name: h.profile for h in mech.hinges
            if h.profile is not None and mech.thickness < OUT_OF_PLANE_BELOW * float(h.profile.t)}
    if not thin:
        return ()
    from ..hinges.quadrature import moments

    ratios = {}
    for name, profile in thin.items():
        m = moments(profile)  # the beam integrals of 1/h^3 and 1/h over the notch
        ratios[name] = float(mech.thickness**2 * m["h3_0"] / m["h1_0"])
    name = min(ratios, key=ratios.get)
    listed = ", ".join(f"'{n}'" for n in thin)
    return (f"hinge{'s' if len(thin) > 1 else ''} {listed}: the plate ({mech.thickness * 1e3:.4g} mm) is less than "
            f"twice as thick as the neck (b/t = {mech.thickness / float(thin[name].t):.2g} at '{name}'), which "
            f"bends out of the plane with {ratios[name]:.2g} times its in-plane stiffness: a body swinging on it out "
            f"of the plane has about {ratios[name] ** 0.5:.2g} times its in-plane frequency, so the first mode may "
            "be out of the plane, which this planar model does not have (`flexdyn fem FILE --idealization 3d` has "
            "those modes)",)


def _fe_hinges(mech) -> dict:
    """Each hinge's FE compliance as the JSON gives it (the hinges carry it, ``Hinge.compliance``)."""
    out = {}
    for hinge in mech.hinges:
        fe = hinge.compliance
        if fe is None:
            continue
        out[hinge.name] = {"model": fe.model, "matrix": [list(map(float, row)) for row in fe.matrix],
                           "stiffness": float(1.0 / fe.matrix[2][2]),
                           "stiffness_error": getattr(fe, "stiffness_error", None),
                           "ndof": getattr(fe, "ndof", None), "source": getattr(fe, "source", None),
                           "cache_path": getattr(fe, "cache_path", None)}
    return out
