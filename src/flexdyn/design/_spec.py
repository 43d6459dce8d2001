"""What ``optimize`` and ``update`` share: the design variables they vary (``t``, ``t=0.6 mm``, ``t=0.3 mm:1 mm``),
a quantity with units read into SI, and the model of a design (a parametrised description loaded with the
variables set).

A variable is a parameter of the description's ``[parameters]`` table or a dotted path to a scalar entry
(``hinge.H1.profile.t``, ``lumped.inertia``), as :meth:`flexdyn.mechanism.Template.load` takes them.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import InputError, lookup
from .engine import template_of  # the one the sweeps use: a Template as it is, else loaded
from .space import check_units_written
from .space import quantity as _quantity

__all__ = ["Variable", "described", "invalid_design", "quantity", "template_of", "variables"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*(\.[A-Za-z0-9_\-]+)*$")


@dataclass(frozen=True)
class Variable:
    """One design variable: its name, unit and where it starts, with optional bounds (SI).

    Parameters
    ----------
    name : str
        A parameter of the description or the dotted path of a scalar entry.
    unit : str
        Its SI unit (``"m"``; ``""`` dimensionless).
    start : float
        The value the search starts from, SI.
    lower, upper : float or None
        Bounds, SI (None: unbounded on that side).
    """

    name: str
    unit: str
    start: float
    lower: float | None = None
    upper: float | None = None


def invalid_design(tpl, vs: Sequence[Variable], values, error: Exception, advice: str) -> InputError:
    """The error of a design the search reached that is not valid: the design, the loader's message (without the
    file, which the command line puts in front) and ``advice``."""
    at = ", ".join(f"{v.name} = {x:.6g}" for v, x in zip(vs, values, strict=True))
    where = f"{getattr(tpl, 'where', '')}: "
    lines = list(dict.fromkeys(line.removeprefix(where) for line in str(error).splitlines() if line.strip()))
    text = lines[0] if lines else str(error)
    if len(lines) > 1:  # one design's problems, often one per hinge face: the first, and how many more
        sets = " ".join(f"--set '{v.name}={f'{x:.6g} {v.unit}'.strip()}'" for v, x in zip(vs, values, strict=True))
        file = getattr(tpl, "where", "") or "FILE"
        text += f" (and {len(lines) - 1} more problem{'s' if len(lines) > 2 else ''}: flexdyn check {file} {sets})"
    return InputError(f"vary: the design at {at} (SI) is not valid: {text}; {advice}", parameter="vary")


def quantity(text: Any, unit: str, name: str, parameter: str) -> float:
    """``text`` ("0.6 mm", a bare SI number) in the SI ``unit``; an InputError naming ``parameter`` otherwise
    (:func:`flexdyn.design.space.quantity`, the one reader of the design loop's quantities)."""
    return _quantity(text, unit, name, parameter)


def described(tpl, name: str) -> tuple[float | None, str | None]:
    """The description's value (SI) and SI unit of a parameter or dotted entry, ``(None, None)`` when it has no
    such scalar (the caller's own checks say so): what the unit rule of the text grammars checks against.

    Parameters
    ----------
    tpl : Template
        The parametrised description.
    name : str
        A parameter or a dotted path.

    Returns
    -------
    tuple of (float or None, str or None)
    """
    try:
        return _described(tpl, name, "vary", name)
    except Exception:  # no such entry (InputError), or pint's several types for one it cannot read
        return None, None


def _entry(tpl, path: str, parameter: str, text: str) -> tuple[float, str]:
    """The value (SI) and SI unit of the scalar entry at the dotted ``path`` of the description at its defaults."""
    from ..units import registry

    node: Any = tpl.resolved()
    for key in path.split("."):
        if isinstance(node, list):
            node = next((e for e in node if isinstance(e, dict) and e.get("name") == key), None)
        else:
            node = node.get(key) if isinstance(node, dict) else None
        if node is None:
            raise InputError(f"{parameter}={text!r}: the description has no entry {path!r} (a list entry is "
                             "named by its name: hinge.H1.profile.t)", parameter=parameter)
    if isinstance(node, bool) or not isinstance(node, int | float | str):
        raise InputError(f"{parameter}={text!r}: {path!r} is not a single value", parameter=parameter)
    if not isinstance(node, str):
        return float(node), ""
    q = registry().Quantity(node.replace("^", "**")).to_base_units()
    if q.dimensionless:  # an angle is dimensionless to pint, but a bare 1 is not 1 rad to a reader
        return float(q.magnitude), ("rad" if f"{q.units:~}" == "rad" else "")
    from ..mechanism.parameters import compile_expression, si_unit

    # the SI name of the dimension ("Pa", "kg/m^3"), not pint's base units ("kg / m / s ** 2")
    return float(q.magnitude), si_unit(compile_expression(node).evaluate({}).dims)


def _described(tpl, name: str, parameter: str, text: str) -> tuple[float, str]:
    """The value (SI) and SI unit of variable ``name`` in the description: a parameter's or an entry's."""
    if name in tpl.parameters:
        unit = tpl.units.get(name, "")
        return float(tpl.parameters[name]), ("" if unit == "1" else unit)
    if "." in name:
        return _entry(tpl, name, parameter, text)
    try:
        lookup(dict(tpl.parameters), name, "parameter", parameter=parameter)
    except InputError as error:
        raise InputError(f"{parameter}={text!r}: {error} (or give the dotted path of an entry, "
                         "hinge.NAME.profile.t)", parameter=parameter) from None
    raise AssertionError("unreachable: lookup raised")


def _variable(tpl, text: str, parameter: str, bounded: bool, si_numbers: bool = False) -> Variable:
    """One ``NAME``, ``NAME=START`` or ``NAME=LOW:HIGH`` (``bounded``: only the last); bare numbers of a
    dimensional parameter refused unless ``si_numbers`` (the Python API's floats)."""
    name, _, rest = (part.strip() for part in str(text).partition("="))
    form = "NAME=LOW:HIGH (e.g. 't=0.3 mm:1 mm')" if bounded else "NAME, NAME=START or NAME=LOW:HIGH"
    if not _NAME.match(name):
        raise InputError(f"{parameter}={text!r}: expected {form}", parameter=parameter)
    default, unit = _described(tpl, name, parameter, text)
    pieces = [p.strip() for p in rest.split(":")] if rest else []
    if (bounded and len(pieces) != 2) or len(pieces) > 2 or any(not p for p in pieces):
        raise InputError(f"{parameter}={text!r}: expected {form}", parameter=parameter)
    if not si_numbers:
        check_units_written(str(text), pieces, unit, name, parameter, default)
    values = [quantity(p, unit, name, parameter) for p in pieces]
    if len(values) == 2:
        lower, upper = values
        if not lower < upper:
            raise InputError(f"{parameter}={text!r}: the lower bound must be below the upper one", parameter=parameter)
        start = default if lower <= default <= upper else (lower + upper) / 2
        return Variable(name, unit, start, lower, upper)
    start = values[0] if values else default
    if start == 0:
        raise InputError(f"{parameter}={text!r}: starts at 0; give a nonzero start or bounds", parameter=parameter)
    return Variable(name, unit, start)


def variables(tpl, specs: Sequence[str | Variable] | Mapping[str, Any], parameter: str = "vary", *,
              bounded: bool = False) -> tuple[Variable, ...]:
    """The design variables of ``specs`` (text as ``--vary`` takes it, or Variables), each named once.

    A mapping is read as ``{name: "LOW:HIGH"}`` or ``{name: START}`` (a float START is SI, the Python API's
    contract); in text a bound or start of a dimensional parameter needs its unit
    (:func:`flexdyn.design.space.check_units_written`).
    """
    if isinstance(specs, Mapping):
        out = [_variable(tpl, f"{k}={v!r}" if isinstance(v, int | float) else f"{k}={v}", parameter, bounded,
                         si_numbers=isinstance(v, int | float)) for k, v in specs.items()]
    else:
        specs = [specs] if isinstance(specs, str | Variable) else specs
        out = [s if isinstance(s, Variable) else _variable(tpl, s, parameter, bounded) for s in specs]
    if not out:
        raise InputError(f"{parameter}: give at least one variable", parameter=parameter)
    names = [v.name for v in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"{parameter}: {', '.join(twice)} given more than once", parameter=parameter)
    if bounded and any(v.lower is None or v.upper is None for v in out):
        raise InputError(f"{parameter}: every variable needs bounds, NAME=LOW:HIGH", parameter=parameter)
    return tuple(out)
