"""Why a PRB mode and its FE partner disagree: where each model stores the mode's energy.

For every FE mode, :func:`flexdyn.fem.energy.mode_energy` gives the share of the strain energy in each hinge
zone, each body and each actuator spring, the share of the kinetic energy in each lumped mass, and the split of
each hinge's strain energy into bending, axial, shear and other. The PRB mode on the same row (the pairing of
:func:`flexdyn.compare.modes.compare_modes`) gets the same shares from its springs and masses
(:func:`prb_mode_energy`: a revolute PRB hinge stores bending only, its bodies nothing). Two rules turn the
numbers into words (:func:`energy_warnings`):

- the bodies hold more than :data:`BODY_SHARE` (5 %) of the FE strain energy: the links are not rigid, the PRB
  premise fails, and the warning names the bodies;
- a hinge that holds more than :data:`HINGE_SHARE` (5 %) of the strain energy stores less than
  :data:`~flexdyn.fem.energy.BENDING_SHARE` (50 %) of it in bending: it works axially or in shear, which the
  revolute PRB hinge (rigid along and across the neck) does not have.

Examples
--------
>>> from flexdyn.fem.energy import ModeEnergy
>>> e = ModeEnergy({"pivot": 0.60, "drive": 0.13}, {"lever": 0.10, "block": 0.03}, {"stack": 0.14}, {},
...                hinge_kinds={"pivot": {"bending": 0.7, "axial": 0.0, "shear": 0.28, "other": 0.02},
...                             "drive": {"bending": 0.3, "axial": 0.5, "shear": 0.1, "other": 0.1}})
>>> lines = energy_warnings(e, "FE mode 2")
>>> print(lines[0][:76])
FE mode 2: the bodies hold 13 % of the strain energy (lever 10 %, block 3 %)
>>> print(lines[1][:72])
FE mode 2: hinge 'drive' holds 13 % of the strain energy, 30 % of it in
"""

from __future__ import annotations

import numpy as np

from ..fem.energy import (
    BENDING_SHARE,
    NEAR_FORCE,
    ModeEnergy,
    energy_near,
    modal_energies,
    mode_energy,
    port_deflections,
)

__all__ = ["BODY_SHARE", "ENERGY_THRESHOLDS", "HINGE_SHARE", "energy_study", "energy_warnings", "pair_warnings",
           "prb_mode_energy", "row_energy", "static_energy_study", "static_energy_warnings", "with_energy"]

#: Bodies holding more than this share of a mode's FE strain energy are not rigid: the PRB premise fails.
BODY_SHARE = 0.05
#: A hinge is judged on its kind of deformation only when it holds more than this share of the strain energy.
HINGE_SHARE = 0.05
#: The three shares by name, for whoever prints the rules: the bodies' and a hinge's share of the FE strain
#: energy, and the bending share below which a hinge that matters is not a pin.
ENERGY_THRESHOLDS = {"body": BODY_SHARE, "hinge": HINGE_SHARE, "bending": BENDING_SHARE}


def _percent(x: float) -> str:
    return f"{100 * x:.2g} %"


def energy_warnings(energy: ModeEnergy, label: str, pin: bool = True) -> list[str]:
    """The sentences the two rules of the module give for one mode's energy shares.

    The bodies holding more than :data:`BODY_SHARE` of the strain energy (the links are not rigid), and each
    hinge holding more than :data:`HINGE_SHARE` of it with less than ``BENDING_SHARE`` of its own in bending
    (it works axially or in shear, which a revolute PRB hinge does not; checked only with ``pin``).

    Parameters
    ----------
    energy : ModeEnergy
        The shares of one mode (:func:`flexdyn.fem.energy.mode_energy`, or :func:`prb_mode_energy`).
    label : str
        Names the mode at the start of each sentence, e.g. "FE mode 2 (1234 Hz)".
    pin : bool
        The pin PRB model is compared: the hinge rule applies. Without it (joints that lock as pins, the
        compliance model in its place) only the bodies' rule does: the compliance elements have the axial and
        shear compliance.

    Returns
    -------
    list of str
        One sentence per rule broken; empty when the PRB premises hold for this mode.
    """
    lines = []
    if sum(energy.bodies.values()) > BODY_SHARE:
        lines.append(f"{_bodies_hold(energy, label)}: the links are not rigid, the PRB premise fails there")
    return lines + _hinge_warnings(energy, label, pin)


def _bodies_hold(energy: ModeEnergy, label: str) -> str:
    """``label: the bodies hold 13 % of the strain energy (lever 10 %, block 3 %)``: the bodies above 1 %, and
    the largest."""
    largest = max(energy.bodies.values(), default=0.0)
    named = sorted(((b, v) for b, v in energy.bodies.items() if v >= 0.01 or v == largest), key=lambda item: -item[1])
    return (f"{label}: the bodies hold {_percent(sum(energy.bodies.values()))} of the strain energy ("
            + ", ".join(f"{b} {_percent(v)}" for b, v in named) + ")")


def _hinge_warnings(energy: ModeEnergy, label: str, pin: bool) -> list[str]:
    """The hinge rule of :func:`energy_warnings`: a hinge that matters, mostly not bending."""
    lines = []
    for hinge, share in energy.hinges.items() if pin else ():
        kinds = energy.hinge_kinds.get(hinge)
        if kinds is None or share <= HINGE_SHARE or kinds["bending"] >= BENDING_SHARE:
            continue
        lines.append(f"{label}: hinge '{hinge}' holds {_percent(share)} of the strain energy, "
                     f"{_percent(kinds['bending'])} of it in bending (axial {_percent(kinds['axial'])}, shear "
                     f"{_percent(kinds['shear'])}): the PRB pin model, rigid along and across the neck, leaves that "
                     "compliance out (the compliance hinge model has it)")
    return lines


#: The PRB models a static warning compares with the FE, and their names in its sentence.
_PRB_NAMES = {"prb": "PRB", "prb_compliance": "PRB compliance"}

#: A pin model this many times stiffer than the compliance model (both with rigid links) at a port: the rest of its
#: excess over the FE is the hinges' axial and shear compliance, which the sentence then says.
_PIN_EXCESS = 1.5


def _stiffness_ratios(port: str, sources: dict) -> str:
    """``its stiffness at input is 4.3 x the FE's (PRB compliance 1.6 x)``: each PRB model's over the FE's."""
    fe = sources.get("fem", {}).get("port_stiffness", {}).get(port, np.nan)
    ratios = [(label, sources[name]["port_stiffness"].get(port, np.nan) / fe) for name, label in _PRB_NAMES.items()
              if name in sources and fe > 0]
    ratios = [(label, r) for label, r in ratios if np.isfinite(r)]
    if not ratios:
        return f"no PRB model has a stiffness at {port} to set beside the FE's"
    (first, r), rest = ratios[0], ratios[1:]
    text = f"the {first} stiffness at {port} is {r:.2g} x the FE's" + "".join(f" ({label} {q:.2g} x)"
                                                                          for label, q in rest)
    by = dict(ratios)
    if by.get("PRB", 0.0) > _PIN_EXCESS * by.get("PRB compliance", np.inf):  # the same rigid links in both
        text += ("; the pin model's excess over the compliance model, whose links are as rigid, is the hinges' "
                 "axial and shear compliance the pins leave out")
    return text


def static_energy_warnings(energy: ModeEnergy, port: str, sources: dict, pin: bool = True,
                           near_forces: dict | None = None, forces: tuple = ()) -> list[str]:
    """The sentences the module's two rules give for the FE deflection under a force at ``port``.

    The bodies holding more than :data:`BODY_SHARE` of its strain energy (the links bend, which the PRB's rigid
    links leave out: the sentence gives each PRB model's stiffness at the port over the FE's), and each hinge
    holding more than :data:`HINGE_SHARE` with less than ``BENDING_SHARE`` of its own in bending (with ``pin``),
    as :func:`energy_warnings` for a mode.

    Parameters
    ----------
    energy : ModeEnergy
        The shares of the FE deflection (:func:`flexdyn.fem.energy.port_energies`).
    port : str
        The port the force is at.
    sources : dict
        The statics of every model by source name (``statics_study(...)["sources"]``: ``fem``, ``prb``,
        ``prb_compliance``, each with its ``port_stiffness``, N/m).
    pin : bool
        The pin PRB model is compared: the hinge rule applies (as :func:`energy_warnings`).
    near_forces : dict of str to float, optional
        By body, the share of the strain energy next to the concentrated forces (:func:`flexdyn.fem.energy.
        energy_near`): the sentence gives it, and when the rest of the bodies' share is within
        :data:`BODY_SHARE` it names the point forces' local field as the cause instead of the links' bending.
    forces : tuple of str
        What the concentrated forces are, for the sentence (the port, the actuators).

    Returns
    -------
    list of str
        One sentence per rule broken; empty when the PRB premises hold for this load case.

    Examples
    --------
    >>> e = ModeEnergy({"pivot": 0.43}, {"lever": 0.34}, {"stack": 0.23}, {},
    ...                hinge_kinds={"pivot": {"bending": 0.63, "axial": 0.0, "shear": 0.32, "other": 0.05}})
    >>> sources = {"fem": {"port_stiffness": {"input": 8.48e4}}, "prb": {"port_stiffness": {"input": 3.63e5}},
    ...            "prb_compliance": {"port_stiffness": {"input": 1.39e5}}}
    >>> print(static_energy_warnings(e, "input", sources)[0])
    force at input: the bodies hold 34 % of the strain energy (lever 34 %): the links bend, which the PRB's rigid \
links leave out: the PRB stiffness at input is 4.3 x the FE's (PRB compliance 1.6 x); the pin model's excess over \
the compliance model, whose links are as rigid, is the hinges' axial and shear compliance the pins leave out
    """
    label = f"force at {port}"
    lines = []
    bodies, near = sum(energy.bodies.values()), sum((near_forces or {}).values())
    if bodies > BODY_SHARE:
        where = f", {_percent(near)} of it next to the point forces ({', '.join(forces)})" if near >= 0.005 else ""
        cause = "the links bend, which the PRB's rigid links leave out" if bodies - near > BODY_SHARE else \
            ("mostly the local field of forces the FE applies on one node (it grows as the mesh is refined), not "
             "the links' bending")
        lines.append(f"{_bodies_hold(energy, label)}{where}: {cause}: " + _stiffness_ratios(port, sources))
    return lines + _hinge_warnings(energy, label, pin)


def static_energy_study(fe_model, sources: dict, force: float = 1.0, pin: bool = True) -> dict:
    """By port, the FE strain-energy shares of the deflection under a force there, and what they say.

    The load cases of the statics' port stiffness (:func:`flexdyn.compare.statics.statics_study`): ``force`` at
    each port along its direction, every other port free, the actuators' springs in place.

    Parameters
    ----------
    fe_model : FEModel
        The plane-stress FE model the statics ran on.
    sources : dict
        The statics of every model by source name (``statics_study(...)["sources"]``); the ports loaded are the
        FE's (``sources["fem"]["port_stiffness"]``).
    force : float
        The force at each port, N.
    pin : bool
        The pin PRB model is compared: the hinge rule applies (:func:`static_energy_warnings`).

    Returns
    -------
    dict
        ``{port: {"hinges", "bodies", "springs" (shares of the strain energy, sum 1), "hinge_kinds" (each
        hinge's split into bending, axial, shear, other), "strain_energy" (J, the work F u / 2), "warnings":
        [str], "near_forces" ({body: share of the strain energy next to the port's node or an actuator
        spring's, :func:`flexdyn.fem.energy.energy_near`}), "body_threshold", "bending_threshold",
        "near_force_fraction"}}``; empty without the FE statics.
    """
    ports = list(sources.get("fem", {}).get("port_stiffness", {}))
    if not ports:
        return {}
    mech, out = fe_model.mesh.mechanism, {}
    springs = {name: fe_model.mesh.nodes[node] for name, (node, _, _) in fe_model.springs.items()}
    for port, u in port_deflections(fe_model, ports, force).items():
        e = mode_energy(fe_model, u)
        at = next(p.at for p in mech.ports if p.name == port)
        near = energy_near(fe_model, u, [np.asarray(at, dtype=float)[: fe_model.dim], *springs.values()])
        shares = {key: value for key, value in e.to_dict().items()
                  if key in ("hinges", "bodies", "springs", "hinge_kinds", "strain_energy")}
        warnings = static_energy_warnings(e, port, sources, pin, near, (port, *springs))
        out[port] = {**shares, "near_forces": near, "warnings": warnings, "body_threshold": BODY_SHARE,
                     "bending_threshold": BENDING_SHARE, "near_force_fraction": NEAR_FORCE}
    return out


def prb_mode_energy(model, shape: np.ndarray) -> ModeEnergy:
    """Energy shares of a PRB mode ``shape`` (in the model's coordinates), named as the FE shares.

    Strain energy: each hinge's spring or compliance element and each actuator spring; kinetic energy: each body,
    sensor, point mass and actuator moving mass (``actuator:<name>``, as the FE names it). A revolute hinge's
    energy is all bending.

    Parameters
    ----------
    model : LinearModel
        The PRB model (:func:`flexdyn.prb.build`, either hinge model; not a lumped one).
    shape : array_like, shape (n,)
        A mode shape in the model's coordinates (a column of ``ModalResult.shapes``).

    Returns
    -------
    ModeEnergy
        ``hinges`` and ``springs``: shares of the strain energy (sum 1; the rigid bodies hold none);
        ``kinetic_bodies`` and ``masses``: shares of the kinetic energy (sum 1); ``hinge_kinds`` all bending for
        revolute hinges (empty for compliance elements); ``strain_energy`` (J) and ``kinetic_energy`` (J per
        (rad/s)^2) of the shape as given.

    Examples
    --------
    >>> import flexdyn as fd
    >>> model = fd.prb.build(fd.load_example("lever-1-3"))
    >>> e = prb_mode_energy(model, fd.prb.modal(model).shapes[:, 0])
    >>> {hinge: round(share, 3) for hinge, share in e.hinges.items()}
    {'pivot': 0.247, 'drive': 0.695, 'guide-inner': 0.022, 'guide-outer': 0.036}
    >>> round(e.kinetic_bodies["lever"], 3)
    0.865
    """
    z = np.asarray(shape, dtype=float)
    q = model.basis @ z
    hinges, springs = {}, {}
    for part in model.spring_parts:
        kind, name = part.label.split(" ", 1)
        energy = 0.5 * part.stiffness * float(part.row @ q) ** 2
        (hinges if kind == "hinge" else springs)[name] = energy
    for name, (D, K_e, _) in model.hinge_elements.items():
        d = D @ z
        hinges[name] = 0.5 * float(d @ K_e @ d)
    masses, bodies = {}, {}
    for part in model.mass_parts:
        v = q[part.index]
        energy = 0.5 * float(v @ part.matrix @ v)
        kind, _, name = part.label.partition(" ")
        if kind == "body":
            bodies[name] = energy
        elif kind == "point":
            masses[name.removeprefix("mass ")] = energy
        elif kind == "actuator":
            masses[f"actuator:{name}"] = energy
        else:
            masses[name or part.label] = energy
    total_u = sum(hinges.values()) + sum(springs.values())
    total_t = sum(masses.values()) + sum(bodies.values())

    def shares(values, total):
        return {k: (v / total if total > 0 else 0.0) for k, v in values.items()}

    kinds = {h: {"bending": 1.0, "axial": 0.0, "shear": 0.0, "other": 0.0} for h in hinges} \
        if model.hinge_model != "compliance" else {}
    return ModeEnergy(shares(hinges, total_u), {}, shares(springs, total_u), shares(masses, total_t),
                      shares(bodies, total_t), {}, kinds, float(total_u), float(total_t))


def _fem_source(modal: dict) -> str | None:
    return next((name for name in ("fem", "fem_plane_strain", "fem_3d") if name in modal), None)


def energy_study(models: dict, modal: dict, count: int | None = None) -> dict:
    """Energy shares of every FE mode (the first FE source present) and of every PRB mode.

    Parameters
    ----------
    models : dict
        The models by source name, as :attr:`MechanismComparison.models`: ``fem`` (or ``fem_plane_strain``,
        ``fem_3d``) an ``FEModel``, ``prb`` and ``prb_compliance`` ``LinearModel``.
    modal : dict of str to ModalResult
        Their modes, by the same names, with shapes.
    count : int, optional
        FE modes to analyse (default: all computed).

    Returns
    -------
    dict
        ``{"source": FE source, "fem": [ModeEnergy], "prb": [ModeEnergy], "prb_compliance": [...],
        "warnings": [[str] per FE mode]}`` (the hinge rule of :func:`energy_warnings` only when the pin model
        ``prb`` is among the models); empty when no FE model ran.
    """
    source = _fem_source(modal)
    if source is None or source not in models or modal[source].shapes is None:
        return {}
    fe = modal_energies(models[source], modal[source], count)
    out = {"source": source, "fem": fe,
           "warnings": [energy_warnings(e, f"FE mode {k + 1} ({modal[source].frequencies[k]:.5g} Hz)",
                                        pin="prb" in models) for k, e in enumerate(fe)]}
    for name in ("prb", "prb_compliance"):
        if name in models and name in modal and modal[name].shapes is not None \
                and models[name].hinge_model != "lumped":
            shapes = np.asarray(modal[name].shapes)
            out[name] = [prb_mode_energy(models[name], shapes[:, k]) for k in range(shapes.shape[1])]
    return out


def row_energy(study: dict, row: dict) -> dict | None:
    """The ``energy`` entry of one row of the mode table: the FE mode's shares, its warnings, the PRB mode's.

    Parameters
    ----------
    study : dict
        :func:`energy_study`'s result.
    row : dict
        One row of :meth:`ModeComparison.rows`.

    Returns
    -------
    dict or None
        ``source``, ``fem_mode`` (1-based), the FE mode's shares (``hinges``, ``bodies``, ``springs``,
        ``masses``, ... as :meth:`ModeEnergy.to_dict`), ``warnings`` (the module's rules and
        :func:`pair_warnings`), ``body_threshold``, ``bending_threshold``, and the shares of the PRB modes on
        the same row (``prb``, ``prb_compliance``, each with its ``mode``); None when the row has no FE mode.
    """
    source = study.get("source")
    item = row.get(source) if source else None
    if not isinstance(item, dict):
        return None
    k = int(item.get("mode", row["mode"])) - 1
    if not 0 <= k < len(study["fem"]):
        return None
    out = {"source": source, "fem_mode": k + 1, **study["fem"][k].to_dict(), "warnings": study["warnings"][k],
           "body_threshold": BODY_SHARE, "bending_threshold": BENDING_SHARE}
    for name in ("prb", "prb_compliance"):
        other = row.get(name)
        if isinstance(other, dict) and name in study:
            j = int(other.get("mode", row["mode"])) - 1
            if 0 <= j < len(study[name]):
                out[name] = {"mode": j + 1, **study[name][j].to_dict()}
    if "prb" in out:
        out["warnings"] = [*out["warnings"], *pair_warnings(study["fem"][k], study["prb"][out["prb"]["mode"] - 1],
                                                            f"FE mode {k + 1}", f"PRB mode {out['prb']['mode']}")]
    return out


def pair_warnings(fe: ModeEnergy, prb: ModeEnergy, fe_label: str, prb_label: str) -> list[str]:
    """The hinges whose share of the strain energy the PRB partner underestimates.

    A hinge that holds more than :data:`HINGE_SHARE` more of the strain energy in the FE mode than in its PRB
    partner (and more than twice as much) deforms in a way the PRB spring does not have (the neck translating
    under a transverse or axial force, not only turning).

    Parameters
    ----------
    fe : ModeEnergy
        The FE mode's shares.
    prb : ModeEnergy
        The shares of the PRB mode paired with it by shape.
    fe_label, prb_label : str
        Name the two modes in the sentences, e.g. "FE mode 2", "PRB mode 2".

    Returns
    -------
    list of str
        One sentence per such hinge.
    """
    lines = []
    for hinge, share in fe.hinges.items():
        other = prb.hinges.get(hinge, 0.0)
        if share - other > HINGE_SHARE and share > 2 * other:
            lines.append(f"{fe_label}: hinge '{hinge}' holds {_percent(share)} of the strain energy against "
                         f"{_percent(other)} in {prb_label}: it does not only turn, as the PRB hinge does (its "
                         "neck is loaded across or along its length)")
    return lines


def with_energy(rows: list[dict], study: dict | None) -> list[dict]:
    """The rows of the mode table, each with its ``energy`` (:func:`row_energy`, None without an FE mode).

    Parameters
    ----------
    rows : list of dict
        :meth:`ModeComparison.rows`.
    study : dict or None
        :func:`energy_study`'s result; empty or None leaves the rows as they are.

    Returns
    -------
    list of dict
        Copies of the rows with an ``energy`` key (the rows themselves when there is no study).
    """
    if not study:
        return rows
    return [{**row, "energy": row_energy(study, row)} for row in rows]
