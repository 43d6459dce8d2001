"""Design spaces: the parameters a sweep varies and the design points it visits.

A varied parameter is written ``NAME=LOW:HIGH[:COUNT]`` (``"t=0.4 mm:0.8 mm:5"``): ``NAME`` a parameter of the
description's ``[parameters]`` table or the dotted path of a scalar entry (``hinge.H1.profile.t``), ``LOW`` and
``HIGH`` quantities with units (a bare number only for a dimensionless parameter: :func:`check_units_written`),
``COUNT`` the number of grid values (a grid needs it; the sampled designs do not). A ``grid`` visits every
combination of the values (``numpy.linspace`` per parameter); ``lhs`` (Latin hypercube) and ``sobol`` (scrambled
Sobol' sequence) draw ``samples`` points in the box from :mod:`scipy.stats.qmc` with a fixed seed, so the same
arguments give the same points.

Examples
--------
>>> from flexdyn.design.space import design_points, parse_vary
>>> t = parse_vary("t=0.4 mm:0.8 mm:3", unit="m")
>>> t.low, t.high, t.count
(0.0004, 0.0008, 3)
>>> [round(p["t"] * 1e3, 2) for p in design_points([t])]
[0.4, 0.6, 0.8]
"""

from __future__ import annotations

import itertools
import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["BYTES_PER_POINT", "DESIGNS", "MAX_POINTS", "Vary", "check_units_written", "design_points", "parse_vary",
           "quantity"]

#: The kinds of design space.
DESIGNS: tuple[str, ...] = ("grid", "lhs", "sobol")

#: A sweep visits at most this many designs (a grid multiplies its counts): a sweep keeps every design's point and
#: row in memory (about 3 kB each, measured on single-hinge-lever: 15 MB more for 5000 more designs), and a PRB
#: design takes a few ms, so a million is 3 GB and about an hour of one core.
MAX_POINTS = 1_000_000

#: Memory a design of a sweep holds, bytes (see :data:`MAX_POINTS`), for the estimate of a refused space.
BYTES_PER_POINT = 3e3

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*(\.[A-Za-z0-9_\-]+)*$")


@dataclass(frozen=True)
class Vary:
    """One varied parameter: its name, SI unit, range and (for a grid) number of values.

    Parameters
    ----------
    name : str
        A parameter of the description or the dotted path of a scalar entry.
    unit : str or None
        Its SI unit (``"m"``; ``""`` dimensionless; None: the SI base unit of what was written).
    low, high : float
        The range, SI, ``low <= high``.
    count : int or None
        Grid values from low to high (None: a range for a sampled design).
    """

    name: str
    unit: str | None
    low: float
    high: float
    count: int | None = None

    def values(self) -> np.ndarray:
        """The grid values, SI (``numpy.linspace(low, high, count)``)."""
        return np.linspace(self.low, self.high, self.count or 1)


def _dimension(unit: str | None) -> str | None:
    """What a dimensional SI ``unit`` measures ("a length"), None for a dimensionless one (or no unit known)."""
    if unit in (None, "", "1"):
        return None
    if unit == "rad":                                  # dimensionless to pint, but 1 is 57 deg to a reader
        return "an angle"
    from ..units import registry

    try:
        dims = registry().Quantity(1.0, unit.replace("^", "**")).dimensionality
    except Exception:  # pint's several types for a unit it cannot read: no rule to apply
        return None
    if not dims:
        return None
    names = {"[length]": "a length", "[mass]": "a mass", "[time]": "a time",
             "[mass] / [length] / [time] ** 2": "a stress or modulus", "[mass] / [length] ** 3": "a density",
             "[mass] / [time] ** 2": "a stiffness (N/m)", "[length] * [mass] / [time] ** 2": "a force",
             "[length] ** 2 * [mass]": "an inertia"}
    return names.get(str(dims), f"a quantity in {unit}")


def _bare(piece: str) -> bool:
    try:
        float(piece)
    except ValueError:
        return False
    return True


def _written(piece: str, unit: str) -> str:
    """A bare number with the unit people write it in: mm for a length, MPa for a stress, deg for an angle, else
    the SI unit; a value far below that unit's range was meant in SI, so it is shown converted (0.0004 -> 0.4 mm,
    2e8 -> 200 MPa, 0.0175 -> 1.003 deg)."""
    value = float(piece)
    if unit == "m":
        return f"{value * 1e3:.6g} mm" if abs(value) < 1e-2 else f"{piece} mm"
    if unit == "Pa":
        return f"{value / 1e6:.6g} MPa" if abs(value) >= 1e5 else f"{piece} MPa"
    if unit == "rad":
        return f"{math.degrees(value):.4g} deg" if abs(value) < 0.2 else f"{piece} deg"
    return f"{piece} {unit}"


def _example(whole: str, pieces: Sequence[str], unit: str) -> str:
    """``whole`` with each bare number given its unit (:func:`_written`); ``NAME=...`` or ``OUTPUT <= ...``."""
    name, _, rest = whole.partition("=")
    out = rest
    for piece in sorted(set(pieces), key=len, reverse=True):
        out = re.sub(rf"(?<![\w.]){re.escape(piece)}(?![\w.]|\s*[A-Za-zµ])", _written(piece, unit), out)
    if name.rstrip().endswith(("<", ">")):             # a constraint: 'max_stress <= 300 MPa'
        return f"{name.rstrip()}= {out.strip()}"
    return f"{name.strip()}={out.strip()}"


def check_units_written(whole: str, pieces: Sequence[str], unit: str | None, name: str, option: str,
                        described: float | None = None) -> None:
    """The text grammar's rule: a bound, start or std of a dimensional parameter must carry its unit.

    ``--vary 't=0.5:0.7:3'`` would read 0.5 as 0.5 m and build designs of a 609 mm neck; it is refused up front
    with the option, the value, the parameter's dimension and the same text with units. A dimensionless
    parameter (Poisson's ratio, a count, a ratio) keeps bare numbers. The Python API's floats are SI and do not
    pass through here.

    Parameters
    ----------
    whole : str
        The option's text, ``"t=0.5:0.7:3"``.
    pieces : sequence of str
        The quantities in it, as written.
    unit : str or None
        The parameter's SI unit (``""``, ``"1"`` or None: dimensionless or not known, no rule).
    name : str
        The parameter.
    option : str
        The option, ``"vary"``, ``"tol"`` or ``"constraint"`` (shown as ``--vary``).
    described : float, optional
        The description's value of the parameter, SI, quoted in the message.

    Raises
    ------
    InputError
        For a bare number of a dimensional parameter.

    Examples
    --------
    >>> check_units_written("nu=0.3:0.35:2", ["0.3", "0.35"], "", "nu", "vary")   # dimensionless: fine
    """
    dimension = _dimension(unit)
    bare = [p for p in pieces if _bare(p)]
    if dimension is None or not bare:
        return
    given = ""
    if described is not None:
        from ..units import format_si

        given = f" (the description gives {format_si(described, unit, 'mm' if unit == 'm' else None, 4)})"
    raise InputError(f"--{option} {whole!r}: {bare[0]} has no unit, and {name} is {dimension}{given}: write "
                     f"{_example(whole, bare, unit)!r}", parameter=option)


def quantity(text, unit: str | None, name: str, parameter: str) -> float:
    """``text`` (``"0.6 mm"``; a bare number or a float is SI) as a float in the SI ``unit``; InputError naming
    ``parameter``. The text grammars check :func:`check_units_written` first.

    Parameters
    ----------
    text : str or float
        The quantity.
    unit : str or None
        The SI unit it must have (None: the SI base unit of what was written).
    name : str
        What it is, for the message.
    parameter : str
        The Python parameter it came in by.

    Returns
    -------
    float
    """
    from ..units import registry, to_si

    try:
        if unit is not None:
            return float(to_si(text, unit, name=name))
        value = registry().Quantity(str(text).replace("^", "**")).to_base_units().magnitude
        if not math.isfinite(float(value)):
            raise InputError(f"{name} = {text!r} is not finite")
        return float(value)
    except InputError as error:
        raise InputError(f"{parameter}: {error}", parameter=parameter) from None
    except Exception as error:  # pint raises several types for text it cannot read
        raise InputError(f"{parameter}: {name} = {text!r} is not a quantity ({error})", parameter=parameter) from None


def parse_vary(text: str, unit: str | None = None, *, parameter: str = "vary", described: float | None = None,
               check_unit: str | None = None) -> Vary:
    """A varied parameter from ``"NAME=LOW:HIGH[:COUNT]"``.

    Parameters
    ----------
    text : str
        ``"t=0.4 mm:0.8 mm:5"``, ``"R=2 mm:6 mm"``.
    unit : str or None
        The parameter's SI unit (the description's; None: the SI base unit of what was written).
    parameter : str
        The Python parameter the text came in by, for the messages.
    described : float, optional
        The description's value, SI, quoted when a bound of a dimensional parameter has no unit.
    check_unit : str, optional
        The SI unit the bounds' units are checked against (default ``unit``; a dotted entry's, which the sweep
        reads in the unit written).

    Returns
    -------
    Vary

    Raises
    ------
    InputError
        For text not of that shape, a bad name, a bound of a dimensional parameter without a unit, a quantity
        of the wrong dimension, LOW > HIGH, or a COUNT that is not an integer >= 1 (COUNT 1 needs LOW == HIGH).
    """
    name, sep, rest = str(text).partition("=")
    name = name.strip()
    shape = "NAME=LOW:HIGH[:COUNT], e.g. 't=0.4 mm:0.8 mm:5'"
    if not sep or not _NAME.match(name):
        raise InputError(f"{parameter} {text!r}: write {shape}", parameter=parameter)
    parts = [p.strip() for p in rest.split(":")]
    if len(parts) not in (2, 3) or not all(parts):
        raise InputError(f"{parameter} {text!r}: write {shape}", parameter=parameter)
    check_units_written(str(text), parts[:2], unit if check_unit is None else check_unit, name, parameter,
                        described)
    low = quantity(parts[0], unit, f"{name} low", parameter)
    high = quantity(parts[1], unit, f"{name} high", parameter)
    if low > high:
        raise InputError(f"{parameter} {text!r}: low {parts[0]} is above high {parts[1]}", parameter=parameter)
    count = None
    if len(parts) == 3:
        if not parts[2].isdigit() or int(parts[2]) < 1:
            raise InputError(f"{parameter} {text!r}: COUNT {parts[2]!r} must be an integer >= 1",
                             parameter=parameter)
        count = int(parts[2])
        if count == 1 and low != high:
            raise InputError(f"{parameter} {text!r}: one value needs LOW == HIGH (or a COUNT >= 2)",
                             parameter=parameter)
    return Vary(name, unit, low, high, count)


def design_points(varies: Sequence[Vary], design: str = "grid", samples: int | None = None,
                  seed: int = 0) -> list[dict[str, float]]:
    """The design points of a space: every grid combination, or ``samples`` LHS or Sobol' points.

    Parameters
    ----------
    varies : sequence of Vary
        The varied parameters (distinct names).
    design : {"grid", "lhs", "sobol"}
        Full grid, Latin hypercube or scrambled Sobol' sequence (:mod:`scipy.stats.qmc`).
    samples : int, optional
        Number of points of ``lhs`` and ``sobol`` (required there; not taken by ``grid``).
    seed : int
        Seed of the sampled designs.

    Returns
    -------
    list of dict of str to float
        One ``{name: SI value}`` per design, in a fixed order.

    Raises
    ------
    InputError
        For no parameter, a repeated name, an unknown design, a grid parameter without COUNT, samples with a
        grid or without a sampled design, or more than :data:`MAX_POINTS` points.
    """
    _check_space(varies, design, samples)
    names = [v.name for v in varies]
    if design == "grid":
        grid = itertools.product(*(v.values() for v in varies))
        return [dict(zip(names, map(float, combo), strict=True)) for combo in grid]
    from scipy.stats import qmc

    sampler = qmc.LatinHypercube(d=len(varies), seed=seed) if design == "lhs" else \
        qmc.Sobol(d=len(varies), scramble=True, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Sobol' balance wants a power of 2: a note, not an error
        unit = sampler.random(samples)
    low = np.array([v.low for v in varies])
    high = np.array([v.high for v in varies])
    values = low + unit * (high - low)
    return [dict(zip(names, map(float, row), strict=True)) for row in values]


def _check_space(varies: Sequence[Vary], design: str, samples: int | None) -> None:
    if not varies:
        raise InputError("vary: no parameter to vary; give at least one NAME=LOW:HIGH[:COUNT]", parameter="vary")
    names = [v.name for v in varies]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InputError(f"vary: {', '.join(repeated)} varied twice", parameter="vary")
    if design not in DESIGNS:
        raise InputError(f"design={design!r}: use one of {', '.join(DESIGNS)}", parameter="design")
    if design == "grid":
        if samples is not None:
            raise InputError(f"samples={samples}: a grid takes no samples (its counts set its points); use "
                             "design lhs or sobol to sample", parameter="samples")
        missing = [v.name for v in varies if v.count is None]
        if missing:
            raise InputError(f"vary: a grid needs a COUNT for {', '.join(missing)} (NAME=LOW:HIGH:COUNT)",
                             parameter="vary")
        total = math.prod(v.count for v in varies)
    else:
        if samples is None or samples < 1:
            raise InputError(f"samples={samples}: design {design} needs a number of samples >= 1",
                             parameter="samples")
        total = samples
    if total > MAX_POINTS:
        raise InputError(_too_many(varies, design, total), parameter="samples" if design != "grid" else "vary")


def _too_many(varies: Sequence[Vary], design: str, total: int) -> str:
    """Why a space of ``total`` points is refused: the count, how it came, the memory it would take, the fix."""
    how = " x ".join(f"{v.name} {v.count}" for v in varies) if design == "grid" else f"--samples {total}"
    fix = ("smaller COUNTs (a coarse grid, then a finer one around the designs that matter) or --design lhs "
           "--samples N") if design == "grid" else "fewer --samples"
    return (f"the design space has {total:,} points ({how}), more than the {MAX_POINTS:,} a sweep takes: it keeps "
            f"every design in memory (about {total * BYTES_PER_POINT / 1e9:.3g} GB here); use {fix}")
