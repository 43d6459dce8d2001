"""Statics of every model side by side, and the frequency response at the output.

:func:`statics_study` runs :func:`flexdyn.prb.static` on the PRB model with both hinge models and
:func:`flexdyn.fem.static` on the plane-stress FE model for the same load case (a force at the input port,
every other port free, the actuators' springs in place): amplification, stiffness at every port, the stroke at
the safety factor, and each hinge's peak stress, the FE von Mises maximum in the notch beside the closed-form
stress-concentration estimate from the FE's own section forces at the neck (:func:`flexdyn.fem.static.
neck_stresses`). For the FE deflection under a force at each port it gives the shares of the strain energy in the
bodies, the hinges (bending, axial, shear) and the actuator springs, and warns when the bodies hold more than
:data:`~flexdyn.compare.energy.BODY_SHARE`: the links bend, which the PRB's rigid links leave out
(:func:`flexdyn.compare.energy.static_energy_study`). :func:`output_frf` gives the receptance from the input port
to the output of every model.

Examples
--------
>>> from flexdyn import prb
>>> from flexdyn.prb.generators import lever
>>> study = statics_study({"prb": prb.build(lever(stiffness=10.0))})
>>> study["load"]["port"], round(study["sources"]["prb"]["amplification"]["input -> output"], 9)
('input', 3.0)
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .energy import static_energy_study

__all__ = ["DEFAULT_SAFETY_FACTOR", "input_port", "output_frf", "statics_study"]

#: Allowable stress = yield strength / this, for the stroke (as ``flexdyn analyze``).
DEFAULT_SAFETY_FACTOR = 2.0


def input_port(mechanism, ports) -> str:
    """The port of the load case: an actuator's port, else the port named "input", else the first port.

    Parameters
    ----------
    mechanism : Mechanism
        The description (its actuators).
    ports : mapping of str
        The ports of the model (``LinearModel.ports``), by name.

    Returns
    -------
    str
        The port's name.

    Examples
    --------
    >>> import flexdyn as fd
    >>> model = fd.prb.build(fd.load_example("bridge-amplifier"))
    >>> sorted(model.ports), input_port(model.mechanism, model.ports)    # the left piezo stack's port
    (['output', 'push-left', 'push-right'], 'push-left')
    """
    return mechanism.input_port(ports)


def _source(result) -> dict:
    return {"port_stiffness": dict(result.port_stiffness),
            "amplification": {f"{i} -> {o}": float(a) for (i, o), a in result.amplification.items()},
            "stroke": dict(result.stroke), "hinge_stresses": dict(result.hinge_stresses),
            "hinge_rotations": dict(result.hinge_rotations),
            "displacements": dict(result.details.get("displacements", {}))}


def statics_study(models: dict, safety_factor: float = DEFAULT_SAFETY_FACTOR, force: float = 1.0,
                  reference: str = "prb") -> dict:
    """Statics of the PRB models and the plane-stress FE model in ``models`` for one load case.

    The load case: ``force`` at the input port (:func:`input_port`) along its direction, every other port
    free, the actuators' springs in place. A model that cannot take it is listed under ``skipped``.

    Parameters
    ----------
    models : dict
        By source name: ``prb`` (a ``LinearModel`` with ports), ``prb_compliance`` and ``fem`` (a plane-stress
        ``FEModel``), each used when present; the model ``reference`` is required.
    safety_factor : float
        Allowable stress = yield strength / this, for the stroke (1).
    force : float
        The force at the input port, N.
    reference : str
        The PRB model whose ports and actuators place the load case: "prb" (pin hinges), or "prb_compliance"
        for a mechanism whose joints lock as pins (no pin model).

    Returns
    -------
    dict
        ``{"load": {"port", "force", "safety_factor", "allowable_stress"}, "sources": {name: {"port_stiffness",
        "amplification" ("in -> out": ratio), "stroke", "hinge_stresses", "hinge_rotations", "displacements"}},
        "neck": {hinge: FE von_mises, principal, closed_form, kt, moment, axial, shear, at}, "energy": {port: FE
        strain-energy shares and warnings, :func:`~flexdyn.compare.energy.static_energy_study`} (with the FE),
        "skipped": {name: reason}, "assumptions": [...]}`` in SI units (N/m, m, Pa, rad, N m, N, J); ``{}`` when
        the reference model is missing or has no port.
    """
    from .. import fem, prb

    base = models.get(reference)
    if base is None or not base.ports:
        return {}
    port = input_port(base.mechanism, base.ports)
    out = {"sources": {}, "skipped": {}, "neck": {}, "assumptions": []}
    results = {}
    for name in ("prb", "prb_compliance"):
        if name in models:
            try:
                results[name] = prb.static(models[name], input_port=port, force=force, safety_factor=safety_factor)
            except InputError as error:
                out["skipped"][name] = str(error)
    if "fem" in models:
        try:
            results["fem"] = fem.static(models["fem"], force=force, input_port=port, safety_factor=safety_factor)
            out["neck"] = results["fem"].details["neck"]
        except InputError as error:
            out["skipped"]["fem"] = str(error)
    for name, result in results.items():
        out["sources"][name] = _source(result)
    if "fem" in results:
        out["energy"] = static_energy_study(models["fem"], out["sources"], force, pin="prb" in models)
    first = next(iter(results.values()), None)
    out["load"] = dict(first.load) if first is not None else {"port": port, "force": force}
    out["assumptions"] = [f"load case: {force:g} N at {port} along its direction, every other port free, the "
                          "actuators' springs in place (the stack's blocked force)",
                          f"stroke at safety factor {safety_factor:g}: the displacement at the port when its "
                          "force brings the most loaded hinge to yield / safety factor (PRB: bending stress at "
                          "the neck with K_t; FE: von Mises in the notch)",
                          "FE neck stresses beside the closed form from the FE section forces N, V, M at the neck "
                          "centre: the largest |N| / (b h) + 6 |M + V x| / (b h^2) along the neck, K_t on the "
                          "bending at the thinnest section (K_t: Roark; flexdyn.hinges.strength.peak_stress)"]
    return out


def _frequency_grid(modal: dict, count: int = 600) -> np.ndarray:
    found = np.concatenate([np.asarray(r.frequencies, dtype=float) for n, r in modal.items()
                            if not n.startswith("measured")])
    found = found[np.isfinite(found) & (found > 0)]
    if found.size == 0:
        raise InputError("frequency response: no natural frequency to place the frequency range around")
    f = np.geomspace(0.2 * found.min(), 1.5 * found.max(), count)
    return np.unique(np.concatenate([f, found[(found >= f[0]) & (found <= f[-1])]]))


def output_frf(models: dict, modal: dict, output: str, f: np.ndarray | None = None,
               reference: str = "prb") -> dict:
    """Receptance from the input port (:func:`input_port`) to ``output`` of every model, m/N.

    PRB models by direct solution with their damping matrix, FE (plane stress) by modal superposition of its
    computed modes with their damping ratios (no residual of the higher modes).

    Parameters
    ----------
    models : dict
        By source name: ``prb``, ``prb_compliance`` and ``fem``, each used when present; the model ``reference``
        is required.
    modal : dict of str to ModalResult
        Their modes: the FE modes are superposed, and every model's frequencies place the default grid.
    output : str
        The port the response is read at.
    f : array_like, optional
        Frequencies, Hz; default 600 log-spaced points from 0.2 x the lowest to 1.5 x the highest natural
        frequency, plus the natural frequencies themselves.
    reference : str
        The PRB model whose ports and actuators place the input (as :func:`statics_study`).

    Returns
    -------
    dict
        ``{"input", "output", "f" (Hz), "responses": {name: FrequencyResponse (m/N)}}``; ``{}`` when the
        reference model is missing, has no such port or is lumped.
    """
    from .. import fem, prb

    base = models.get(reference)
    if base is None or output not in base.ports or base.hinge_model == "lumped":
        return {}
    source = input_port(base.mechanism, base.ports)
    f = _frequency_grid(modal) if f is None else np.asarray(f, dtype=float)
    responses = {}
    for name in ("prb", "prb_compliance"):
        if name in models:
            responses[name] = prb.frf(models[name], f, [source], [output])
    if "fem" in models and "fem" in modal:
        responses["fem"] = fem.frf(models["fem"], f, [source], [output], modes=modal["fem"])
    return {"input": source, "output": output, "f": f, "responses": responses}
