"""Quantities with units at the edges, SI floats inside.

Users write quantities as strings with units ("4.7 mm", "205 GPa", "1.83e-3 kg m^2") or as bare numbers, which
are taken as SI. :func:`to_si` checks the dimension against the SI unit expected and returns a float (or an
array for lists), so nothing past the loading layer ever sees a unit.

Examples
--------
>>> to_si("4.7 mm", "m")
0.0047
>>> to_si("205 GPa", "Pa")
205000000000.0
>>> to_si(0.29, "")
0.29
>>> to_si("0.0047", "m")
0.0047
>>> to_si("4.7 kg", "m", name="R")
Traceback (most recent call last):
...
flexdyn.errors.InputError: R = '4.7 kg' is a mass, expected a length (unit like m)
"""

from __future__ import annotations

import functools
import math
import re
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import InputError

if TYPE_CHECKING:
    import pint

__all__ = ["InputError", "format_number", "format_share", "format_si", "registry", "to_si"]


def _import_pint():
    """pint (heavy, 0.3-0.5 s: imported when a quantity is first parsed, not when flexdyn or its CLI starts),
    without its optional dask support.

    ``pint.compat`` imports ``dask.base`` whenever dask is installed (flexdyn's design loop needs it), which
    costs every command 0.2 s at start-up; flexdyn hands pint no dask arrays. So while pint is imported, ``dask``
    is marked absent in ``sys.modules`` (``importlib.util.find_spec`` then answers None), and the mark is removed
    at once: dask imports normally afterwards. In a process that has imported dask already (a design worker),
    pint finds it as usual.
    """
    import sys

    if "pint" in sys.modules or "dask" in sys.modules:
        import pint

        return pint
    sys.modules["dask"] = None
    try:
        import pint
    finally:
        del sys.modules["dask"]
    return pint


@functools.cache
def registry() -> pint.UnitRegistry:
    """The shared pint registry, built once per process (from pint's disk cache when it can).

    Returns
    -------
    pint.UnitRegistry
    """
    pint = _import_pint()
    try:  # pint's own disk cache of its parsed definitions (user cache folder): 0.4 s -> 0.05 s per process
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an unwritable or damaged cache: parse the definitions afresh
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


# What each dimension is called in messages, keyed by an SI unit of that dimension.
_DIMENSION_WORDS = {
    "m": "a length",
    "kg": "a mass",
    "s": "a time",
    "": "a dimensionless number",
    "Pa": "a pressure or modulus",
    "N": "a force",
    "N m": "a moment, torque or energy",
    "kg m^2": "a moment of inertia",
    "kg/m^3": "a density",
    "Hz": "a frequency",
    "m/s": "a velocity",
    "m/s^2": "an acceleration",
    "N/m": "a stiffness",
    "N m s": "a rotational damping coefficient",
    "N s/m": "a damping coefficient",
    "m^2": "an area",
}


@functools.cache
def _dimension_names() -> dict:
    ureg = registry()
    return {
        (ureg.Unit(unit.replace("^", "**")) if unit else ureg.dimensionless).dimensionality: words
        for unit, words in _DIMENSION_WORDS.items()
    }


def _describe(dimensionality: Any) -> str:
    return _dimension_names().get(dimensionality, f"the dimension {dimensionality}")


_NOT_FINITE = re.compile(r"[+-]?\s*(inf(inity)?|nan)(?![a-z])", re.IGNORECASE)


def _scalar_to_si(value: Any, unit: pint.Unit, name: str, shown: str) -> float:
    ureg = registry()
    import pint  # loaded by registry()
    if isinstance(value, bool):  # as TOML and JSON write it
        raise InputError(f"{name} = {str(value).lower()} is not a number")
    if isinstance(value, int | float | np.floating | np.integer):
        magnitude = _float(value, value, name)
    else:
        if isinstance(value, pint.Quantity):
            quantity = value
        elif isinstance(value, str):
            text = value.strip().replace("^", "**")
            if not text:
                raise InputError(f"{name} is empty, expected a number with a unit like {unit:~}")
            try:
                # A bare number is SI, whether it comes as a number (TOML) or as text (a command-line option).
                bare = float(text)
            except ValueError:
                bare = None
            if bare is not None:
                return _finite(bare, value, name)
            if _NOT_FINITE.match(text):  # "inf mm", "-nan m": a unit, but no finite number
                raise InputError(f"{name} = {value!r} is not finite")
            if not any(c.isdigit() for c in text):  # pint reads a bare unit ("mm") as 1 of it
                raise InputError(f"{name} = {value!r} has no number; write the value with its unit, "
                                 f"e.g. '1 {shown or unit}'")
            try:
                quantity = ureg.Quantity(text)
            except Exception as error:  # pint raises several unrelated types for bad text
                raise InputError(f"{name} = {value!r} is not a quantity pint understands ({error})") from None
        else:
            raise InputError(f"{name} = {value!r} is not a number or a quantity string")
        if not isinstance(quantity, pint.Quantity):
            quantity = ureg.Quantity(_float(quantity, value, name), "")
        if quantity.dimensionality != unit.dimensionality:
            example = f"unit like {shown}" if shown else "no unit"
            raise InputError(
                f"{name} = {value!r} is {_describe(quantity.dimensionality)}, "
                f"expected {_describe(unit.dimensionality)} ({example})"
            )
        try:
            converted = quantity.to(unit).magnitude * _cycle_factor(quantity, unit, name, value)
        except OverflowError:  # an exact integer times the unit's factor
            converted = math.inf
        magnitude = _float(converted, value, name)
    return _finite(magnitude, value, name)


@functools.lru_cache(maxsize=256)
def _angle_exponents(units: Any) -> tuple[int, int]:
    """(hertz, angle) exponents of pint ``units``: how many times they hold a hertz (or kHz, MHz) and the power of
    the angle they carry, a hertz counting as one cycle per second.

    pint's hertz is 1/s and its radian dimensionless (a cycle, turn or revolution is 2 pi rad), so pint alone
    converts "30 rad/s" to 30 Hz and "60 rpm" to 6.28 Hz. The radian stays a root unit of pint's registry (its
    ``get_root_units`` keeps it), which is how the angle is told apart here, and the hertz is found by name among
    the units as written.
    """
    ureg = registry()
    hertz = 0
    for name, power in units._units.items():
        if any(parsed[1] == "hertz" for parsed in ureg.parse_unit_name(name)):
            hertz += power
    radian = ureg.get_root_units(units)[1]._units.get("radian", 0)
    return round(hertz), round(radian + hertz)


def _cycle_factor(quantity: Any, unit: Any, name: str, value: Any) -> float:
    """The factor pint's conversion of ``quantity`` to ``unit`` misses when one of them is a frequency in hertz and
    the other carries an angle: 1 Hz is one cycle per second, 2 pi rad/s (1 rpm = 1/60 Hz, 1 Hz = 2 pi rad/s).

    A value without an angle ("30 /s") converts as pint has it, and so does any conversion without a hertz on
    either side (rad/s to deg/s). A value whose angle has another power than the unit's ("1 rad Hz" for a
    frequency) is refused.
    """
    value_hertz, value_angle = _angle_exponents(quantity.units)
    unit_hertz, unit_angle = _angle_exponents(unit)
    if not (value_hertz or unit_hertz) or value_angle == 0 or unit_angle == 0:
        return 1.0
    if value_angle != unit_angle:
        raise InputError(f"{name} = {value!r} carries an angle to the power {value_angle}, and {unit:~} to the power "
                         f"{unit_angle} (a hertz is one cycle, 2 pi rad, per second): write it in {unit:~}")
    return (2.0 * math.pi) ** (value_hertz - unit_hertz)


def _float(number: Any, value: Any, name: str) -> float:
    """``float(number)``; an integer beyond the largest float (1.8e308: pint and TOML keep integers exact) is an
    input error, not an OverflowError."""
    try:
        return float(number)
    except OverflowError:
        raise InputError(f"{name} = {_shown(value)} is too large a number (beyond 1.8e308)") from None


def _shown(value: Any) -> str:
    """A value for a message; an integer of hundreds of digits by its digit count."""
    text = str(value)
    return f"{text[:12]}... ({len(text)} characters)" if len(text) > 40 else repr(value)


def _finite(magnitude: float, value: Any, name: str) -> float:
    if math.isinf(magnitude) and not re.search(r"inf", str(value), re.IGNORECASE):
        raise InputError(f"{name} = {_shown(value)} is too large a number (beyond 1.8e308)")
    if not math.isfinite(magnitude):
        raise InputError(f"{name} = {_shown(value)} is not finite")
    return magnitude


def to_si(value: Any, unit: str, *, name: str = "value") -> float | np.ndarray:
    """Convert a quantity to a float in the SI unit ``unit``.

    Parameters
    ----------
    value : str, float, int, pint.Quantity or a list of these
        ``"4.7 mm"``, ``4.7e-3`` or ``"4.7e-3"`` (bare numbers are SI), ``"1.83e-3 kg m^2"``. Lists give arrays.
    unit : str
        The SI unit expected, e.g. ``"m"``, ``"Pa"``, ``"kg m^2"``, ``""`` for dimensionless. It fixes the
        dimension that ``value`` must have.
    name : str
        What the value is, for the error message ("hinge 'H1' R").

    Returns
    -------
    float or ndarray
        The value in ``unit`` (an array for a list).

    Raises
    ------
    InputError
        Wrong dimension, unparseable text, or a value that is not finite.

    Notes
    -----
    A hertz is one cycle per second: a frequency written with an angle converts by 2 pi rad per cycle
    ("60 rpm" and "6.283 rad/s" are 1 Hz, "1 turn/s" and "1 cycle/s" are 1 Hz), and an angular rate written in
    hertz likewise ("1 Hz" is 6.283 rad/s). pint alone reads a hertz as 1/s and a radian as the number 1.

    Examples
    --------
    >>> to_si("4.7 mm", "m"), to_si(["1 mm", 2e-3], "m")
    (0.0047, array([0.001, 0.002]))
    >>> to_si("60 rpm", "Hz"), round(to_si("30 rad/s", "Hz"), 4), to_si("30 cycle/s", "Hz")
    (1.0, 4.7746, 30.0)
    """
    target = registry().Unit(unit.replace("^", "**")) if unit else registry().dimensionless
    if isinstance(value, list | tuple | np.ndarray):
        return np.array([to_si(v, unit, name=f"{name}[{i}]") for i, v in enumerate(value)], dtype=float)
    return _scalar_to_si(value, target, name, unit)


def format_si(value: float, unit: str, display: str | None = None, digits: int = 5) -> str:
    """Format an SI value for people, optionally converted to the unit ``display``.

    Parameters
    ----------
    value : float
        The value, in ``unit``.
    unit : str
        Its unit (SI inside flexdyn), e.g. ``"N m/rad"``.
    display : str, optional
        The unit to show it in, of the same dimension (``"N mm/rad"``); default ``unit``.
    digits : int
        Significant digits.

    Returns
    -------
    str
        ``"VALUE UNIT"``.

    Examples
    --------
    >>> format_si(18.96099, "N m/rad", "N mm/rad", digits=7)
    '18960.99 N mm/rad'
    """
    if display is not None and display != unit:
        ureg = registry()
        value = float(ureg.Quantity(value, unit.replace("^", "**")).to(display.replace("^", "**")).magnitude)
        unit = display
    return f"{value:.{digits}g} {unit}".strip()


def format_number(value: float | None, spec: str = ".4g", missing: str = "-") -> str:
    """``value`` formatted by ``spec`` for a table cell; ``missing`` for None, NaN or inf (never "nan" or "inf").

    Parameters
    ----------
    value : float or None
        The number.
    spec : str
        A format specification (``".4g"``).
    missing : str
        What to show when there is no finite number.

    Returns
    -------
    str
        The cell text.

    Examples
    --------
    >>> format_number(0.0146391, ".4g"), format_number(float("inf")), format_number(None), format_number(float("nan"))
    ('0.01464', '-', '-', '-')
    """
    if value is None or not math.isfinite(value):
        return missing
    return f"{value:{spec}}"


def format_share(part: float, total: float, missing: str = "-") -> str:
    """``part`` as a percentage of ``total`` with one decimal, ``missing`` when that is not a number.

    Parameters
    ----------
    part : float
        The share, in any unit.
    total : float
        The whole, in the same unit.
    missing : str
        What to show for a zero total or a value that is not finite.

    Returns
    -------
    str
        ``"12.3 %"``, or ``missing``.

    Examples
    --------
    >>> format_share(18.961, 417.142), format_share(1.0, 0.0), format_share(float("nan"), 1.0)
    ('4.5 %', '-', '-')
    """
    if not (math.isfinite(part) and math.isfinite(total)) or total == 0:
        return missing
    return f"{100.0 * part / total:.1f} %"
