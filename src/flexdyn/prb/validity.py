"""Where the revolute PRB's headline numbers are measurably off, each against a model flexdyn has at hand.

:func:`flexdyn.prb.analysis.model_warnings` gives these to ``flexdyn analyze``. Two references:

- the PRB with every hinge's full compliance (hinge model "compliance": axial and shear as well as bending),
  built once, against which every number analyze prints is held: each mode up to the working mode (paired by
  shape), the working mode, each port's stiffness and stroke, and each amplification
  (:func:`compliance_warnings`);
- flexdyn's fit to the plane-stress FE of each neck (:mod:`flexdyn.hinges.fitted`), against which each
  profiled hinge's beam-theory stiffness is held (:func:`neck_warning`), inside the fitted range and beyond it.

Examples
--------
>>> import flexdyn as fd
>>> from flexdyn.prb import build, modal, static
>>> model = build(fd.load_example("lever-1-3"))          # pins are right here: nothing to say
>>> compliance_warnings(model, modal(model), static(model))
()
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .assembly import build
from .modal import modal
from .static import static

__all__ = ["MAC_PAIR", "MAX_MODES", "WARN_ABOVE", "compliance_warnings", "hinge_model_setting", "neck_warning",
           "working_port"]

#: Beyond this relative difference a warning says the PRB's hinge stiffness or its revolute joints are off.
WARN_ABOVE = 0.05

#: A PRB mode and a full-compliance mode are the same mode when their shapes' MAC is at least this.
MAC_PAIR = 0.5

#: The modes ``flexdyn analyze`` prints (the working mode is checked wherever it is).
MAX_MODES = 12

#: Smaller amplifications than this (in the ports' SI units) are round-off of a zero, not compared.
_ZERO_AMPLIFICATION = 1e-6


def hinge_model_setting(flag: str, value: str) -> str:
    """How to ask for the hinge model ``value``: ``--hinge-model prb`` for a flag, ``hinge_model='prb'`` for a
    Python parameter.

    Parameters
    ----------
    flag : str
        The caller's name of ``hinge_model``: a command-line flag (starts with ``-``) or the Python parameter.
    value : str
        The hinge model.

    Returns
    -------
    str

    Examples
    --------
    >>> hinge_model_setting("--hinge-model", "compliance"), hinge_model_setting("hinge_model", "compliance")
    ('--hinge-model compliance', "hinge_model='compliance'")
    """
    return f"{flag} {value}" if flag.startswith("-") else f"{flag}={value!r}"


def working_port(model) -> str | None:
    """The port the working mode is read at: a sensor's port, else "output", else the last port (None without
    ports); the rule of ``flexdyn compare``'s free decay (:func:`flexdyn.compare.output_channel`).

    Parameters
    ----------
    model : LinearModel
        From :func:`flexdyn.prb.build`.

    Returns
    -------
    str or None
    """
    ports = list(model.ports)
    for sensor in model.mechanism.sensors:
        if sensor.port in ports:
            return sensor.port
    if "output" in ports:
        return "output"
    return ports[-1] if ports else None


def _working_mode(modes, port: str | None) -> int | None:
    """The mode with the smallest effective mass at ``port`` (0-based), None when no mode moves it."""
    if port is None or port not in modes.effective_mass:
        return None
    mass = np.asarray(modes.effective_mass[port], dtype=float)
    if not np.isfinite(mass).any():
        return None
    return int(np.argmin(np.where(np.isfinite(mass), mass, np.inf)))


@dataclass(frozen=True)
class _Side:
    """One model's numbers: the model, its modes, its statics (None without a translational port)."""

    model: object
    modes: object
    statics: object = None


def compliance_warnings(model, modes, statics=None, flag: str = "hinge_model",
                        safety_factor: float = 2.0) -> tuple[str, ...]:
    """What the revolute PRB gets more than 5 % off the PRB with every hinge's full compliance: one warning per
    family of numbers (modes, port statics, amplifications), each naming the numbers and what to do.

    The full-compliance model is built once. Its modes are paired with the pins' by shape (the MAC of the
    bodies' rigid motions, mass-weighted, pairs from the largest MAC down; below :data:`MAC_PAIR` no pair).
    Checked: every mode the pins give up to their working mode (the smallest effective mass at
    :func:`working_port`; the first mode only without ports), each against its partner (the compliance model
    has modes the pins do not, along the hinges, which may move a port more: they are not the working mode);
    each port's stiffness and stroke, and each amplification, from the same load case.

    Parameters
    ----------
    model : LinearModel
        A "prb" model (:func:`flexdyn.prb.build`).
    modes : ModalResult
        Its modes.
    statics : StaticResult, optional
        Its statics (:func:`flexdyn.prb.static`); None: the modes only.
    flag : str
        The caller's name of ``hinge_model`` (the command line: ``--hinge-model``).
    safety_factor : float
        Of ``statics``' strokes (the compliance model's strokes use it too).

    Returns
    -------
    tuple of str
        The warnings (empty when every number is within 5 %, for a lumped description, or when a hinge has no
        profile or the compliance model cannot be built).
    """
    mech = model.mechanism
    if mech.lumped is not None or any(h.profile is None for h in mech.hinges) or not len(modes.frequencies):
        return ()
    try:
        full_model = build(mech, hinge_model="compliance")
        full = _Side(full_model, modal(full_model),
                     static(full_model, safety_factor=safety_factor) if statics is not None else None)
    except InputError:  # a hinge the compliance model cannot take: no claim either way
        return ()
    pins = _Side(model, modes, statics)
    advice = (f"use {hinge_model_setting(flag, 'compliance')} for these numbers, or `flexdyn compare FILE` for "
              "the FE")
    found = [_modes_warning(pins, full), _ports_warning(pins, full), _amplification_warning(pins, full)]
    return tuple(f"{text}; {advice}" for text in found if text)


def _body_shapes(side: _Side) -> tuple[np.ndarray, np.ndarray]:
    """(u_x, u_y, theta) of every moving body's centre of mass per mode, and the weights (m, m, J)."""
    bodies = [b for b in side.model.mechanism.bodies if not b.fixed]
    q = np.asarray(side.model.basis, float) @ np.asarray(side.modes.shapes, float)
    rows = [side.model.body_offsets[b.name] + k for b in bodies for k in range(3)]
    masses = np.array([max(float(b.mass), 1e-30) for b in bodies])
    inertias = np.array([max(float(b.inertia), 1e-30) for b in bodies])
    return q[rows], np.column_stack([masses, masses, inertias]).ravel()


def _pairs(pins: _Side, full: _Side) -> dict[int, tuple[int, float]]:
    """Each pin mode's full-compliance partner and their MAC, assigned from the largest MAC down."""
    a, weight = _body_shapes(pins)
    b, _ = _body_shapes(full)
    cross = (a * weight[:, None]).T @ b
    mac = cross**2 / np.outer(np.einsum("ij,i,ij->j", a, weight, a), np.einsum("ij,i,ij->j", b, weight, b))
    pairs: dict[int, tuple[int, float]] = {}
    taken: set[int] = set()
    for flat in np.argsort(-mac, axis=None):
        i, j = np.unravel_index(flat, mac.shape)
        if mac[i, j] < MAC_PAIR:
            break
        if int(i) not in pairs and int(j) not in taken:
            pairs[int(i)] = (int(j), float(mac[i, j]))
            taken.add(int(j))
    return pairs


def _off(pin: float, full: float) -> float:
    return float(full / pin - 1.0) if pin != 0 else (0.0 if full == 0 else float("inf"))


def _modes_warning(pins: _Side, full: _Side) -> str | None:
    """The modes up to the working mode that move by more than 5 % (or have no partner), each against its
    partner of the same shape; the working mode named as such."""
    f, g = pins.modes.frequencies, full.modes.frequencies
    port = working_port(pins.model)
    work = _working_mode(pins.modes, port)
    last = work if work is not None else 0
    pairs = _pairs(pins, full)
    moved = []
    for i in sorted({*range(min(last + 1, MAX_MODES)), last}):
        name = (f"the working mode (mode {i + 1}, the smallest effective mass at '{port}')" if i == work
                else f"mode {i + 1}")
        if i not in pairs:
            moved.append(f"{name} ({f[i]:.4g} Hz) has no partner of the same shape (MAC below {MAC_PAIR:g})")
            continue
        j = pairs[i][0]
        if abs(_off(f[i], g[j])) > WARN_ABOVE:
            moved.append(f"{name} {f[i]:.4g} -> {g[j]:.4g} Hz ({_off(f[i], g[j]):+.0%})")
    if not moved:
        return None
    return (f"with each hinge's full compliance (axial and shear as well as bending) the modes move "
            f"(pins -> compliance): {', '.join(moved)}: the revolute PRB is rigid along its hinges, and their "
            "translational compliance matters here (a stiff actuator in series, a leaf loaded along its length)")


def _scaled(value: float, unit: str) -> str:
    """A stiffness with its SI prefix (N/m, kN/m, MN/m; N m/rad as it is)."""
    if unit != "N/m":
        return f"{value:.4g} {unit}"
    for factor, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= factor:
            return f"{value / factor:.4g} {prefix}N/m"
    return f"{value:.4g} N/m"


def _ports_warning(pins: _Side, full: _Side) -> str | None:
    """Each port whose stiffness or stroke moves by more than 5 %."""
    if pins.statics is None or full.statics is None:
        return None
    moved = []
    for port, k in pins.statics.port_stiffness.items():
        rotational = pins.model.port_units.get(port) == "rad"
        unit, stroke_unit, factor = ("N m/rad", "mrad", 1e3) if rotational else ("N/m", "um", 1e6)
        k_full = full.statics.port_stiffness.get(port)
        parts = []
        if k_full is not None and np.isfinite(k) and abs(_off(k, k_full)) > WARN_ABOVE:
            parts.append(f"stiffness {_scaled(k, unit)} -> {_scaled(k_full, unit)} ({_off(k, k_full):+.0%})")
        s, s_full = pins.statics.stroke.get(port), full.statics.stroke.get(port)
        if s and s_full and abs(_off(s, s_full)) > WARN_ABOVE:
            parts.append(f"stroke {s * factor:.4g} -> {s_full * factor:.4g} {stroke_unit} ({_off(s, s_full):+.0%})")
        if parts:
            moved.append(f"port {port} {' and '.join(parts)}")
    if not moved:
        return None
    return (f"the compliance hinge model (axial and shear as well as bending) moves the port statics "
            f"(pins -> compliance): {', '.join(moved)} (every other port free, as printed)")


def _amplification_warning(pins: _Side, full: _Side) -> str | None:
    """Each amplification that moves by more than 5 % of the larger of the two values."""
    if pins.statics is None or full.statics is None:
        return None
    moved = []
    for (source, port), a in pins.statics.amplification.items():
        b = full.statics.amplification.get((source, port))
        larger = max(abs(a), abs(b)) if b is not None else 0.0
        if b is None or larger < _ZERO_AMPLIFICATION or abs(b - a) <= WARN_ABOVE * larger:
            continue
        moved.append(f"{source}->{port} {a:.4g} -> {b:.4g}" + (f" ({_off(a, b):+.0%})" if a else ""))
    if not moved:
        return None
    return f"the compliance hinge model moves the amplification (pins -> compliance): {', '.join(moved)}"


def neck_warning(hinge, used: float, mech, flag: str = "hinge_model") -> str | None:
    """How far the PRB's stiffness of ``hinge`` is off flexdyn's fit to the plane-stress FE of its neck.

    Inside the fitted range: when above 5 %, with fit-3d recommended where it is inside its own range (else
    fe-3d alone). Beyond the range's stubby end (the neck's thickness ratio above it, t/R > 1 for a circular
    notch) beam theory is not valid, and the warning is given whatever the figure, with the fit held at its
    range end (:func:`flexdyn.hinges.fitted.correction`) and the FE recommended. There the figure is one of the
    neck alone between rigid end sections, about what flexdyn's FE of the neck gives (t/R = 1.2: +15.9 % against
    +15.8 %; it falls to +9 % at t/R = 3), and the part is softer still: its bodies deform around a stubby neck,
    which no PRB has (the single-hinge lever at R = 2 mm, t/R 1.2 to 3: the PRB's K_eq is +65 % to +155 % off
    the FE of the whole part's first mode, bench/stubby_necks.py), so the PRB is stiffer than the part by at
    least the figure.
    Outside the range otherwise (a slender neck, another shape ratio, nu): the held fit's figure, when above 5 %.

    Parameters
    ----------
    hinge : Hinge
        A profiled hinge of ``mech``.
    used : float
        The PRB's stiffness of it, N m/rad.
    mech : Mechanism
        Its mechanism (material, plate thickness).
    flag : str
        The caller's name of ``hinge_model`` (the command line: ``--hinge-model``).

    Returns
    -------
    str or None
        The warning, None when there is nothing to say (a fitted model, a contour without a fit, no Poisson's
        ratio, within 5 %).
    """
    from ..hinges.fitted import fit, fit_stiffness, fitted_types, range_notes, shape_ratios

    p, material = hinge.profile, mech.material
    if hinge.model.startswith("fit-") or p.type not in fitted_types("fit-plane-stress") or material.nu is None:
        return None
    fe = float(fit_stiffness(p, material.E, mech.thickness, material.nu, "plane-stress"))
    off = used / fe - 1 if fe > 0 else 0.0
    stated = (f"the {hinge.model} stiffness {used:.4g} N m/rad is {{how}}{off:+.0%} off flexdyn's plane-stress FE "
              f"of the neck ({{fe}})")
    if not range_notes(p, material.nu, "plane-stress"):
        if not abs(off) > WARN_ABOVE:
            return None
        outside = range_notes(p, material.nu, "3d", mech.thickness)  # b/t or a ratio beyond the fit-3d range
        advice = (f"{hinge_model_setting(flag, 'fe-3d')} follows the FE (fit-3d is extrapolated at this b/t and "
                  f"shape)" if outside else f"the hinge model fit-3d or {hinge_model_setting(flag, 'fe-3d')} "
                  "follows the FE")
        return f"{stated.format(how='', fe=f'{fe:.4g} N m/rad, fit-plane-stress')}, and the PRB with it; {advice}"
    fitted = fit(p.type, "plane-stress")
    values = {**shape_ratios(p), "nu": np.asarray(material.nu, float)}
    thickness, _, _, highest = fitted.variables[0]  # t/R, t/c, t/r, t/(H-t), t/l: the neck's thickness ratio
    stubby = float(np.max(values[thickness])) > highest * (1 + 1e-12)
    if not stubby and not abs(off) > WARN_ABOVE:
        return None
    where = f"the neck is outside the range fitted to flexdyn's FE ({', '.join(fitted.outside(values))})"
    held = f"{fe:.4g} N m/rad, the fit held at its range end"
    fe_advice = (f"`flexdyn compare FILE` has the FE of the whole part, {hinge_model_setting(flag, 'fe-plane-stress')}"
                 " the FE of each neck alone")
    if not stubby:
        return f"{where}: {stated.format(how='about ', fe=held)}, and the PRB with it; {fe_advice}"
    return (f"{where}, where beam theory is not valid: {stated.format(how='', fe=held)}, and the PRB is stiffer "
            f"than the part by at least that, as the bodies around a neck this stubby deform too; {fe_advice}")
