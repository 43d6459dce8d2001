"""What a design point can report: the registry of outputs and :func:`evaluate`, one design's outputs by PRB or FE.

Every output has a name, an SI unit, a description and the analyses that give it (:data:`OUTPUTS`). The
frequencies ``f1`` ... ``f6`` come from the modal analysis; ``amplification``, ``stroke``, ``stroke_angle`` and
``max_stress`` from the statics at the input port (:func:`flexdyn.prb.static`, :func:`flexdyn.fem.static`), with
the allowable stress ``yield strength / safety_factor``; ``K_eq`` and ``J_eq`` from the energy method of a one-DOF
PRB model (:func:`flexdyn.prb.equivalent`). Only what the names ask for is computed: frequencies alone need no
statics.

The input port is ``input_port`` when given, else an actuator's port, else the port named "input", else the first
port (:meth:`~flexdyn.mechanism.Mechanism.input_port`, as the statics choose it); the output port of
``amplification`` is ``output_port``, else the port named "output", else the one other port of the input's kind.

Examples
--------
>>> import flexdyn as fd
>>> from flexdyn.design.outputs import evaluate
>>> values = evaluate(fd.load_example("lever-1-3"), ["f1", "amplification", "K_eq"])
>>> round(values["f1"], 1), round(values["amplification"], 6), round(values["K_eq"], 2)
(240.2, 3.0, 76.8)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import InputError, lookup

__all__ = ["ANALYSES", "N_FREQUENCIES", "OPTIONS", "OUTPUTS", "Output", "check_outputs", "evaluate", "prb_model"]

#: The analyses a design point can be evaluated by.
ANALYSES: tuple[str, ...] = ("prb", "fem")

#: How many natural frequencies the registry names (f1 ... f6).
N_FREQUENCIES = 6


@dataclass(frozen=True)
class Output:
    """One output a design point can report.

    Parameters
    ----------
    name : str
        Its name (``--outputs``, the columns of a sweep).
    unit : str
        Its SI unit.
    description : str
        What it is and how it is computed.
    analyses : tuple of str
        The analyses that give it (of :data:`ANALYSES`).
    """

    name: str
    unit: str
    description: str
    analyses: tuple[str, ...]


def _registry() -> dict[str, Output]:
    both = ("prb", "fem")
    items = [Output(f"f{i}", "Hz", f"natural frequency of mode {i} (undamped)", both)
             for i in range(1, N_FREQUENCIES + 1)]
    items += [
        Output("amplification", "1", "displacement amplification u_out / u_in for a force at the input port, every "
               "other port free (needs an input and an output port of the same kind)", both),
        Output("stroke", "m", "displacement at the input port, loaded alone, when the most loaded hinge reaches "
               "the allowable stress yield / safety_factor (rad at a rotational input port)", both),
        Output("stroke_angle", "rad", "rotation of the most rotated hinge at the stroke: the load at the input "
               "port scaled until the most loaded hinge reaches yield / safety_factor", both),
        Output("max_stress", "Pa", "largest hinge stress under the force `force` (N) at the input port: PRB the "
               "peak bending stress at the neck (K_t 6 M / (b t^2), plus N / (b t) in the compliance model); FE "
               "the largest von Mises stress in a hinge zone", both),
        Output("K_eq", "N m/rad", "equivalent stiffness about the coordinate of a one-DOF PRB model (N/m for a "
               "translational coordinate)", ("prb",)),
        Output("J_eq", "kg m^2", "equivalent inertia about the coordinate of a one-DOF PRB model (kg for a "
               "translational coordinate)", ("prb",)),
    ]
    return {item.name: item for item in items}


#: Every output a design point can report, by name.
OUTPUTS: dict[str, Output] = _registry()

#: The options of :func:`evaluate` by analysis, with their defaults (SI units).
OPTIONS: dict[str, dict[str, Any]] = {
    "prb": {"hinge_model": None, "safety_factor": 2.0, "force": 1.0, "input_port": None, "output_port": None},
    "fem": {"idealization": "plane-stress", "elements_across_neck": 4.0, "body_size": None, "safety_factor": 2.0,
            "force": 1.0, "input_port": None, "output_port": None},
}

_STATIC = frozenset({"amplification", "stroke", "stroke_angle", "max_stress"})


def check_outputs(names: str | Iterable[str], analysis: str = "prb") -> tuple[str, ...]:
    """The output names, checked against :data:`OUTPUTS` and the analysis, in the order given without repeats.

    Parameters
    ----------
    names : str or iterable of str
        Names, or one comma-separated string (``"f1,f2,stroke"``).
    analysis : {"prb", "fem"}
        The analysis that is to give them.

    Returns
    -------
    tuple of str

    Raises
    ------
    InputError
        For an empty list, an unknown name (the message lists the known ones) or one the analysis does not give.

    Examples
    --------
    >>> check_outputs("f1, stroke,f1")
    ('f1', 'stroke')
    """
    _analysis(analysis)
    items = [n.strip() for n in names.split(",")] if isinstance(names, str) else [str(n).strip() for n in names]
    items = list(dict.fromkeys(n for n in items if n))
    if not items:
        raise InputError(f"outputs: none given; known outputs are: {', '.join(OUTPUTS)}", parameter="outputs")
    for name in items:
        output = lookup(OUTPUTS, name, "output", parameter="outputs")
        if analysis not in output.analyses:
            raise InputError(f"outputs: {name!r} is not given by the {analysis} analysis (only by "
                             f"{', '.join(output.analyses)})", parameter="outputs")
    return tuple(items)


def _analysis(analysis: str) -> str:
    if analysis not in ANALYSES:
        raise InputError(f"analysis={analysis!r}: use one of {', '.join(ANALYSES)}", parameter="analysis")
    return analysis


def _options(analysis: str, options: Mapping[str, Any]) -> dict[str, Any]:
    known = OPTIONS[analysis]
    for key in options:
        if key not in known:
            raise InputError(f"{key}: not an option of the {analysis} evaluation; its options are: "
                             f"{', '.join(known)}", parameter=key)
    return known | dict(options)


def evaluate(mech, names: str | Iterable[str], analysis: str = "prb", **options) -> dict[str, float]:
    """The outputs ``names`` of one design, by the PRB model or by finite elements, in SI units.

    Parameters
    ----------
    mech : Mechanism
        The design (:func:`flexdyn.load`, or a template's ``load(overrides)``).
    names : str or iterable of str
        Output names of :data:`OUTPUTS` (or one comma-separated string).
    analysis : {"prb", "fem"}
        PRB model (:func:`flexdyn.prb.build`) or plane FE model (:func:`flexdyn.fem.analyze`).
    **options
        Of :data:`OPTIONS` for the analysis: ``safety_factor`` (allowable stress = yield / it, default 2),
        ``force`` (N at the input port for ``max_stress``, default 1), ``input_port``, ``output_port``; PRB
        ``hinge_model``; FE ``idealization``, ``elements_across_neck`` (default 4), ``body_size`` (m).

    Returns
    -------
    dict of str to float
        Each name's value in its SI unit (:attr:`Output.unit`), in the order asked.

    Raises
    ------
    InputError
        For an unknown output or option, an output the design does not define (``K_eq`` of a multi-DOF model,
        ``amplification`` without an output port, ``f3`` of a two-mode model), or an invalid design.

    Examples
    --------
    >>> import flexdyn as fd
    >>> values = evaluate(fd.load_example("single-hinge-lever"), "f1,stroke,max_stress", force=1.0)
    >>> round(values["f1"], 2), round(values["stroke"] * 1e6, 1), round(values["max_stress"] / 1e6, 1)
    (82.11, 523.8, 111.7)
    """
    analysis = _analysis(analysis)
    names = check_outputs(names, analysis)
    opts = _options(analysis, options)
    if analysis == "prb":
        values = _prb(mech, names, opts)
    else:
        values = _fem(mech, names, opts)
    return {name: float(values[name]) for name in names}


def _frequencies(frequencies, names: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for name in names:
        if name[0] == "f" and name[1:].isdigit():
            i = int(name[1:])
            if i > len(frequencies):
                raise InputError(f"outputs: {name!r}: the model has only {len(frequencies)} "
                                 f"mode{'s' if len(frequencies) != 1 else ''}",
                                 parameter="outputs")
            out[name] = float(frequencies[i - 1])
    return out


def prb_model(mech, hinge_model: str | None = None):
    """The PRB model of a design, on each hinge's FE compliance when the hinge model is an FE one.

    With ``hinge_model`` (or, without it, the description's) one of ``fe-plane-stress``, ``fe-plane-strain``,
    ``fe-3d``, every distinct hinge geometry is one FE solve (:func:`flexdyn.compare.with_fe_hinges`), read from
    and written to the user's on-disk cache, so a sweep's designs of equal hinges solve it once (workers share
    the same cache folder).

    Parameters
    ----------
    mech : Mechanism
        The design.
    hinge_model : str, optional
        Overrides the description's hinge model.

    Returns
    -------
    PRBModel
        :func:`flexdyn.prb.build`'s model.
    """
    from .. import prb
    from ..hinges.evaluation import FE_MODELS

    chosen = hinge_model if hinge_model is not None else mech.hinge_model
    if chosen in FE_MODELS and mech.lumped is None:
        from ..compare import with_fe_hinges  # the FE: only for an FE hinge model

        mech = with_fe_hinges(mech, chosen)
    return prb.build(mech, hinge_model=hinge_model)


def _prb(mech, names: tuple[str, ...], opts: dict[str, Any]) -> dict[str, float]:
    from .. import prb

    model = prb_model(mech, opts["hinge_model"])
    values = {}
    if any(n[0] == "f" for n in names):
        values |= _frequencies(prb.modal(model).frequencies, names)
    if {"K_eq", "J_eq"} & set(names):
        eq = prb.equivalent(model)
        values |= {"K_eq": eq.K_eq, "J_eq": eq.J_eq}
    if _STATIC & set(names):
        port = _input_port(mech, opts["input_port"])
        st = prb.static(model, input_port=port, force=opts["force"], safety_factor=opts["safety_factor"])
        values |= _static_values(mech, st, port, names, opts)
    return values


def _fem(mech, names: tuple[str, ...], opts: dict[str, Any]) -> dict[str, float]:
    from .. import fem

    wanted = [int(n[1:]) for n in names if n[0] == "f" and n[1:].isdigit()]
    result = fem.analyze(mech, idealization=opts["idealization"], n_modes=max(wanted, default=1),
                         elements_across_neck=opts["elements_across_neck"], body_size=opts["body_size"])
    values = _frequencies(result.modes.frequencies, names)
    if _STATIC & set(names):
        port = _input_port(mech, opts["input_port"])
        st = fem.static(result.model, input_port=port, force=opts["force"], safety_factor=opts["safety_factor"])
        values |= _static_values(mech, st, port, names, opts)
    return values


def _input_port(mech, input_port: str | None) -> str:
    ports = [p.name for p in mech.ports]
    if not ports:
        raise InputError(f"mechanism '{mech.name}': no ports, so no statics (amplification, stroke, max_stress)",
                         parameter="outputs")
    if input_port is None:
        return mech.input_port(ports)
    return lookup({p: p for p in ports}, input_port, "port", parameter="input_port")


def _output_port(st, port: str, output_port: str | None) -> str:
    others = [o for (i, o) in st.amplification if i == port]
    if output_port is not None:
        return lookup({o: o for o in others}, output_port, "output port", parameter="output_port")
    if "output" in others:
        return "output"
    if len(others) == 1:
        return others[0]
    if not others:
        raise InputError(f"outputs: 'amplification' needs an output port besides the input port {port!r}; the "
                         "mechanism has no other port", parameter="outputs")
    raise InputError(f"output_port: amplification from {port!r} is ambiguous, the other ports are "
                     f"{', '.join(others)}; name one (output_port=...)", parameter="output_port")


def _static_values(mech, st, port: str, names: tuple[str, ...], opts: dict[str, Any]) -> dict[str, float]:
    values = {}
    if "amplification" in names:
        values["amplification"] = st.amplification[(port, _output_port(st, port, opts["output_port"]))]
    if {"stroke", "stroke_angle", "max_stress"} & set(names):
        if not st.hinge_stresses or not mech.material.yield_strength:
            raise InputError(f"mechanism '{mech.name}': no hinge stresses (a hinge without a profile or a material "
                             "without a yield strength), so no stroke or max_stress", parameter="outputs")
        values["max_stress"] = max(st.hinge_stresses.values())
    if "stroke" in names:
        values["stroke"] = st.stroke.get(port, math.inf)
    if "stroke_angle" in names:
        allowable = mech.material.yield_strength / opts["safety_factor"]
        scale = min(allowable / s for s in st.hinge_stresses.values() if s > 0) \
            if any(s > 0 for s in st.hinge_stresses.values()) else math.inf
        values["stroke_angle"] = scale * max(abs(r) for r in st.hinge_rotations.values())
    return values
