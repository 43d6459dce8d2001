"""Load a mechanism description (TOML) into a validated :class:`~flexdyn.mechanism.model.Mechanism`.

Loading goes in three steps, each reporting every problem it finds at once, in the form
``FILE: hinge 'H1' (hinge #2): t = 0 mm, must be > 0``:

1. TOML syntax (file, line, column);
2. structure and values (:mod:`flexdyn.mechanism.schema`, pydantic): unknown or missing keys, types, units,
   bounds;
3. references and geometry (:mod:`flexdyn.mechanism.validation`).

Examples
--------
>>> mech = loads('''
... name = "one hinge"
... material = "AISI 1045"
... plate = { thickness = "10 mm" }
... [[body]]
... name = "ground"
... fixed = true
... outline = [[-20, -10], [-4.7, -10], [-4.7, 10], [-20, 10]]
... [[body]]
... name = "lever"
... outline = [[4.7, -5], [64.7, -5], [64.7, 5], [4.7, 5]]
... [[hinge]]
... name = "H1"
... between = ["lever", "ground"]
... at = [0, 0]
... profile = { type = "circular", R = "4.7 mm", t = "0.6 mm" }
... ''')
>>> mech.hinge("H1").between        # ordered (body at -l/2, body at +l/2)
('ground', 'lever')
>>> round(mech.body("lever").mass, 4)
0.0471
>>> loads('material = "AISI 1045"\\nplate = { thickness = "0 mm" }\\n[lumped]\\ninertia = 1\\n'
...       'springs = [{ hinge = "H", coefficient = 1 }]\\n[[hinge]]\\nname = "H"\\nstiffness = 1',
...       source="m.toml")
Traceback (most recent call last):
...
flexdyn.mechanism.loader.MechanismError: m.toml: [plate]: thickness = 0 mm, must be > 0
"""

from __future__ import annotations

import difflib
import functools
import math
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from .. import hinges
from ..errors import InputError
from ..materials import PRESETS, Material, is_bare, material
from ..outputs import read_text
from ..units import to_si
from . import geometry, schema, validation
from .description import COORDINATE_KEYS, Description
from .examples import EXAMPLES, example_path
from .model import (
    Actuator,
    Body,
    Damping,
    Hinge,
    Lumped,
    LumpedSpring,
    Mechanism,
    PointMass,
    Port,
    Sensor,
)
from .parameters import LENGTH

__all__ = ["FE_HINGE_MODELS", "HINGE_MODELS", "MechanismError", "from_dict", "load", "load_example", "load_file",
           "loads", "resolve"]

#: The PRB engine's own hinge models (values of the top-level ``hinge_model`` key and of
#: ``load(..., hinge_model=...)``, with :data:`FE_HINGE_MODELS`).
HINGE_MODELS = schema.PRB_HINGE_MODELS
#: Hinge models of a PRB whose hinges take their 3x3 compliance from flexdyn's FE hinge model (docs/prb.md);
#: like ``"compliance"`` they need every hinge's profile.
FE_HINGE_MODELS = schema.FE_HINGE_MODELS


class MechanismError(InputError):
    """Every problem of one mechanism description, one per entry; ``str()`` gives all of them, one a line.

    Parameters
    ----------
    problems : list of str
        One message per problem, ``FILE: entry: rule``.
    parameter : str, optional
        The Python parameter the problems came in by (``"hinge_model"``), when it was not the file.

    Attributes
    ----------
    problems : tuple of str
        As given.
    parameter : str or None
        As given.
    """

    def __init__(self, problems: list[str], *, parameter: str | None = None):
        self.problems = tuple(problems)
        super().__init__("\n".join(self.problems), parameter=parameter)

    def __reduce__(self):  # rebuilt from its problems (str() joins them), so that pickling round-trips
        return (type(self), (list(self.problems),), {"parameter": self.parameter})


def _hinges_api():
    return hinges.make_profile, hinges.MODELS + hinges.FIT_MODELS, hinges.models_for


# ------------------------------------------------------------------------------------------------ locating


def resolve(name_or_path: str | Path) -> Path:
    """The file a name or path means: an existing file, or the TOML file of a shipped example.

    Parameters
    ----------
    name_or_path : str or Path
        A path to a description, or the name of a shipped example (see :data:`~flexdyn.mechanism.EXAMPLES`).
        A file that exists wins over an example of the same name.

    Returns
    -------
    pathlib.Path
        The file to read.

    Raises
    ------
    InputError
        Neither an existing file nor an example's name (the closest example is named), or a folder.

    Examples
    --------
    >>> resolve("lever-1-3").name
    'lever-1-3.toml'
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    name = str(name_or_path)
    if name in EXAMPLES:
        return example_path(name)
    if path.exists():
        raise InputError(f"{path}: is not a file", parameter="name_or_path")
    close = difflib.get_close_matches(name, EXAMPLES, n=1)
    hint = f" (did you mean the example {close[0]!r}?)" if close else ""
    raise InputError(f"{path}: no such file, and not the name of a shipped example{hint}; examples are: "
                     + ", ".join(EXAMPLES), parameter="name_or_path")


# --------------------------------------------------------------------------------------------- entry points


def load(path: str | Path, *, hinge_model: str | None = None, hinge_model_option: str | None = None,
         overrides: Mapping[str, str | float] | None = None, override_option: str | None = None) -> Mechanism:
    """Load and validate a mechanism description: a TOML file, or a shipped example by name.

    Parameters
    ----------
    path : str or Path
        A TOML file, or the name of a shipped example (see :data:`flexdyn.mechanism.EXAMPLES`).
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the file's top-level ``hinge_model``.
    hinge_model_option : str, optional
        How messages name ``hinge_model`` (the command line passes ``"--hinge-model"``); by default they name
        the argument, ``hinge_model='compliance'``.
    overrides : mapping of str to str or float, optional
        New values for parameters of the ``[parameters]`` table, or for single values of the file by their
        path (``"hinge.H1.profile.t"``, ``"plate.thickness"``): text as the file would have it (``"0.5 mm"``,
        an expression of the parameters) or a float in SI (metres for a coordinate).
    override_option : str, optional
        How messages name an override (the command line passes ``"--set"``); by default
        ``overrides['t'] = '0.5 mm'``.

    Returns
    -------
    Mechanism
        The validated mechanism, in SI units; ``source`` is the path, or ``"example:NAME"``.

    Raises
    ------
    InputError
        (a :class:`MechanismError`) naming the file, the entry and the rule for every problem found.

    Examples
    --------
    >>> import flexdyn as fd
    >>> mech = fd.load("lever-1-3")
    >>> mech.source, len(mech.hinges), mech.material.name
    ('example:lever-1-3', 4, 'AISI 1045')
    >>> fd.load("lever-13")
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: lever-13: no such file, and not the name of a shipped example (did you mean the ...
    """
    resolved = resolve(path)
    source = str(path)
    if resolved.stem in EXAMPLES and resolved.resolve() == example_path(resolved.stem).resolve():
        source = f"example:{resolved.stem}"
    return load_file(resolved, source=source, hinge_model=hinge_model, hinge_model_option=hinge_model_option,
                     overrides=overrides, override_option=override_option)


def load_file(path: str | Path, *, source: str, hinge_model: str | None = None,
              hinge_model_option: str | None = None, overrides: Mapping[str, str | float] | None = None,
              override_option: str | None = None) -> Mechanism:
    """Load the description file ``path`` (which must exist), recording ``source`` as where it came from.

    Parameters
    ----------
    path : str or Path
        The TOML file; messages name it.
    source : str
        What ``Mechanism.source`` says (a path, or ``"example:NAME"``).
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the file's top-level ``hinge_model``.
    hinge_model_option : str, optional
        How messages name ``hinge_model`` (see :func:`load`).
    overrides : mapping of str to str or float, optional
        Parameters or paths of the file to change (see :func:`load`).
    override_option : str, optional
        How messages name an override (see :func:`load`).

    Returns
    -------
    Mechanism
        The validated mechanism, in SI units.

    Raises
    ------
    InputError
        The file cannot be read (missing, unreadable, not UTF-8 text), or a :class:`MechanismError`.
    """
    text = read_text(path)
    return loads(text, source=source, hinge_model=hinge_model, where=str(path), hinge_model_option=hinge_model_option,
                 overrides=overrides, override_option=override_option)


def load_example(name: str, *, hinge_model: str | None = None) -> Mechanism:
    """Load the shipped example ``name``; its ``Mechanism.source`` is ``"example:NAME"``.

    Parameters
    ----------
    name : str
        One of :data:`~flexdyn.mechanism.EXAMPLES` ("paper-lumped", "single-hinge-lever", "lever-1-3",
        "parallelogram", "bridge-amplifier").
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the example's top-level ``hinge_model``.

    Returns
    -------
    Mechanism
        The validated example, in SI units.

    Raises
    ------
    InputError
        ``name`` is not an example (the message lists them, with the closest).

    Examples
    --------
    >>> import flexdyn as fd
    >>> fd.load_example("paper-lumped").lumped.inertia      # kg m^2
    0.00183
    >>> mech = fd.load_example("lever-1-3")
    >>> [p.name for p in mech.ports], mech.thickness          # thickness in m
    (['input', 'output'], 0.01)
    """
    return load_file(example_path(name), source=f"example:{name}", hinge_model=hinge_model)


def loads(text: str, *, source: str = "<string>", hinge_model: str | None = None,
          where: str | None = None, hinge_model_option: str | None = None,
          overrides: Mapping[str, str | float] | None = None, override_option: str | None = None) -> Mechanism:
    """Load a mechanism description from TOML text.

    Parameters
    ----------
    text : str
        The TOML description (a leading byte-order mark is ignored).
    source : str
        What ``Mechanism.source`` says.
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the description's top-level ``hinge_model``.
    where : str, optional
        How messages name the text (default: ``source``), e.g. a file path.
    hinge_model_option : str, optional
        How messages name ``hinge_model`` (see :func:`load`).
    overrides : mapping of str to str or float, optional
        Parameters or paths of the description to change (see :func:`load`).
    override_option : str, optional
        How messages name an override (see :func:`load`).

    Returns
    -------
    Mechanism
        The validated mechanism, in SI units.

    Raises
    ------
    MechanismError
        A TOML syntax error (with line and column), or every problem of the description.
    """
    where = where or source
    data = parse_toml(text, where)
    return from_dict(data, source=source, hinge_model=hinge_model, where=where, hinge_model_option=hinge_model_option,
                     overrides=overrides, override_option=override_option)


def parse_toml(text: str, where: str) -> dict[str, Any]:
    """The dict of TOML ``text`` (a leading byte-order mark ignored); a :class:`MechanismError` naming ``where``,
    the line and the column for a syntax error."""
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))  # a byte-order mark is how some editors start UTF-8
    except RecursionError:
        raise MechanismError([f"{where}: TOML nesting too deep to read (arrays or tables nested hundreds of levels; "
                              f"a description nests at most {_MAX_DEPTH} levels)"]) from None
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\(at line (\d+), column (\d+)\)", message)
        if found:
            detail = message[: found.start()].strip()
            raise MechanismError([f"{where}:{found.group(1)}:{found.group(2)}: TOML syntax error: {detail} "
                                  f"(line {found.group(1)}, column {found.group(2)})"]) from None
        raise MechanismError([f"{where}: TOML syntax error: {message}"]) from None
    huge = _huge_integers(data)
    if huge:
        raise MechanismError([f"{where}: {path} = an integer of {digits} digits, too large a number (beyond "
                              "1.8e308, the largest flexdyn computes with)" for path, digits in huge])
    return data


def _huge_integers(data: Any, path: str = "") -> list[tuple[str, int]]:
    """(entry, digit count) of every integer of ``data`` beyond the float range (TOML integers are exact)."""
    if isinstance(data, dict):
        return [h for key, value in data.items() for h in _huge_integers(value, f"{path}.{key}" if path else key)]
    if isinstance(data, list):
        return [h for i, value in enumerate(data) for h in _huge_integers(value, f"{path}[{i}]")]
    if isinstance(data, int) and not isinstance(data, bool) and abs(data) > 1.7976931348623157e308:
        return [(path, len(str(abs(data))))]
    return []


def from_dict(data: Mapping[str, Any], *, source: str = "<dict>", hinge_model: str | None = None,
              where: str | None = None, hinge_model_option: str | None = None,
              overrides: Mapping[str, str | float] | None = None, override_option: str | None = None) -> Mechanism:
    """Validate a parsed description (the dict ``tomllib`` gives) and build the :class:`Mechanism`.

    Parameters
    ----------
    data : mapping
        The description's tables and keys, as TOML parses them (quantities as numbers or ``"4.7 mm"`` strings).
    source : str
        What ``Mechanism.source`` says.
    hinge_model : {"prb", "compliance", "fe-plane-stress", "fe-plane-strain", "fe-3d"}, optional
        Overrides the description's top-level ``hinge_model``.
    where : str, optional
        How messages name the description (default: ``source``).
    hinge_model_option : str, optional
        How messages name ``hinge_model`` (see :func:`load`).
    overrides : mapping of str to str or float, optional
        Parameters or paths of the description to change (see :func:`load`).
    override_option : str, optional
        How messages name an override (see :func:`load`).

    Returns
    -------
    Mechanism
        The validated mechanism, in SI units.

    Raises
    ------
    InputError
        ``hinge_model`` is not one of :data:`HINGE_MODELS`, or (a :class:`MechanismError`) every problem of
        the description: keys, types, units and bounds first, then references and geometry.
    """
    where = where or source
    data = dict(data)
    deep = _too_deep(data)
    if deep is not None:
        raise MechanismError([f"{where}: {deep}: nested more than {_MAX_DEPTH} levels deep; no entry of a "
                              "description nests that far"])
    check_hinge_model(hinge_model)
    description = compile_description(data, where)
    if description.parametric or overrides:
        data, _ = description.resolve(overrides, override_option)
    try:
        return from_resolved(data, source=source, where=where, hinge_model=hinge_model,
                             hinge_model_option=hinge_model_option)
    except MechanismError as error:
        notes = _bare_override_notes(description, overrides, override_option, data, where)
        if not notes:
            raise
        raise MechanismError([*error.problems, *notes], parameter=error.parameter) from None


def _bare_override_notes(description: Description, overrides: Mapping[str, Any] | None, option: str | None,
                         data: Mapping, where: str) -> list[str]:
    """A note for each override that set a length to a bare number (SI: metres), for the messages of a
    description that then fails its checks: a coordinate over 1 m (the file's own bare coordinates are in its
    length_unit), and a length parameter of ``[parameters]`` (``--set t=0.6`` is 0.6 m)."""
    unit = data.get("length_unit", "mm") if isinstance(data.get("length_unit", "mm"), str) else "mm"
    notes = []
    for name, value in (overrides or {}).items():
        number = _bare_number(value)
        if number is None:
            continue
        keys = [part for part in str(name).split(".") if not part.lstrip("-").isdigit()]
        parameter = str(name).removeprefix("parameters.")
        default = description.defaults.get(parameter)
        if keys and keys[-1] in COORDINATE_KEYS and abs(number) > 1.0:
            read = "metres for a coordinate), while the file's bare coordinates are in its length_unit"
        elif default is not None and tuple(default.dims) == LENGTH:
            read = (f"metres for the length {parameter}, whose default is "
                    f"{description.table.expressions[parameter].text!r})")
        else:
            continue
        label = f"{option} {name}={value}" if option else f"overrides[{name!r}] = {value!r}"
        notes.append(f"{where}: note: {label} is {number:g} m: a bare number given as an override is SI ({read}; "
                     f"for {number:g} {unit} write '{number:g} {unit}'")
    return notes


def check_hinge_model(hinge_model: str | None) -> None:
    """Refuse a ``hinge_model`` argument that is not one of :data:`HINGE_MODELS` or :data:`FE_HINGE_MODELS`."""
    if hinge_model is not None and hinge_model not in HINGE_MODELS + FE_HINGE_MODELS:
        allowed = ", ".join(map(repr, HINGE_MODELS + FE_HINGE_MODELS))
        raise InputError(f"hinge_model = {hinge_model!r}, must be one of {allowed}", parameter="hinge_model")


def compile_description(data: Mapping[str, Any], where: str) -> Description:
    """The parsed description compiled for its ``[parameters]`` (:class:`~flexdyn.mechanism.description.
    Description`); a :class:`MechanismError` for the table's problems."""
    _, scale = length_unit(data, where)
    description, problems = Description.compile(data, where, scale)
    if problems:
        raise MechanismError(problems)
    return description


def from_resolved(data: Mapping[str, Any], *, source: str, where: str, hinge_model: str | None = None,
                  hinge_model_option: str | None = None) -> Mechanism:
    """Validate a description whose expressions are evaluated (:meth:`Description.resolve`) and build it.

    Parameters and Returns as :func:`from_dict` (``where`` required); the ``hinge_model`` argument is checked.
    """
    _, scale = length_unit(data, where)
    try:
        document = schema.Document.model_validate(data, context={"length_scale": scale})
    except ValidationError as error:
        raise MechanismError([f"{where}: {m}" for m in _messages(error.errors(include_url=False), data)]) from None
    return build(document, data, source=source, where=where, hinge_model=hinge_model,
                 hinge_model_option=hinge_model_option)


def build(document: schema.Document, data: Mapping[str, Any], *, source: str, where: str,
          hinge_model: str | None = None, hinge_model_option: str | None = None,
          bodies: Mapping[int, Body] | None = None) -> Mechanism:
    """The mechanism of a validated document: built, checked (references and geometry) and its hinges ordered.

    Parameters
    ----------
    document : schema.Document
        The validated description.
    data : mapping
        What it was validated from (messages name entries by it).
    source, where, hinge_model, hinge_model_option
        As for :func:`from_dict`.
    bodies : mapping of int to Body, optional
        Bodies already built from the same entries (by position) with the same material and plate: kept.

    Returns
    -------
    Mechanism
        The validated mechanism.

    Raises
    ------
    MechanismError
        Every problem found.
    """
    unit, scale = length_unit(data, where)
    mech, problems = _build(document, data, source, where, unit, scale, bodies or {})
    if problems:
        raise MechanismError([f"{where}: {m}" for m in problems])
    if hinge_model is not None:
        mech = replace(mech, hinge_model=hinge_model)
    given = None if hinge_model is None else _given(hinge_model_option, hinge_model)
    problems = _compliance_needs_profiles(mech, given)
    if problems:
        raise MechanismError([f"{where}: {m}" for m in problems],
                             parameter=None if hinge_model is None else "hinge_model")
    return mech


#: The model of each table and of each entry of an array of tables.
_ENTRY_MODELS: dict[str, type[BaseModel]] = {
    "material": schema.MaterialEntry, "plate": schema.PlateEntry, "damping": schema.DampingEntry,
    "lumped": schema.LumpedEntry, "body": schema.BodyEntry, "hinge": schema.HingeEntry, "port": schema.PortEntry,
    "sensor": schema.SensorEntry, "point_mass": schema.PointMassEntry, "actuator": schema.ActuatorEntry,
}


def revalidate(document: schema.Document, data: Mapping[str, Any], touched: set[tuple], *,
               where: str) -> schema.Document:
    """``document`` with the tables and entries ``touched`` validated again from ``data``.

    Each touched item is ``(table,)`` or ``(array, index)`` of a table or array that ``document`` has (the
    other keys need a whole validation). The rules, and the messages, are those of validating all of ``data``;
    the untouched entries are kept as they were validated.

    Parameters
    ----------
    document : schema.Document
        A validated description.
    data : mapping
        The description changed in the touched items only (same ``length_unit``).
    touched : set of tuple
        The items to validate again.
    where : str
        How messages name the description.

    Returns
    -------
    schema.Document
        The document with the touched items replaced.

    Raises
    ------
    MechanismError
        Every problem of the touched items.
    """
    _, scale = length_unit(data, where)
    context = {"length_scale": scale}
    errors, update = [], {}
    for key in schema.Document.model_fields:
        for item in sorted(t for t in touched if t[0] == key):
            value = data[key] if len(item) == 1 else data[key][item[1]]
            if key == "material" and isinstance(value, str):
                value = {"name": value}
            try:
                entry = _ENTRY_MODELS[key].model_validate(value, context=context)
            except ValidationError as error:
                errors += [{**e, "loc": (*item, *e["loc"])} for e in error.errors(include_url=False)]
                continue
            if len(item) == 1:
                update[key] = entry
            else:
                entries = update.setdefault(key, list(getattr(document, key)))
                entries[item[1]] = entry
    if errors:
        raise MechanismError([f"{where}: {m}" for m in _messages(errors, data)])
    return document.model_copy(update=update)


#: The deepest nesting of arrays and tables a description has (a custom contour: h = [[x, h], ...] in a table in an
#: array of tables) is 4; anything much deeper is not a description and would exhaust the recursion of the checks.
_MAX_DEPTH = 16


def _too_deep(value: Any, path: str = "", depth: int = 0) -> str | None:
    """The key path of the first value nested deeper than :data:`_MAX_DEPTH`, or None."""
    if depth > _MAX_DEPTH:
        return path or "the file"
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, item in items:
        found = _too_deep(item, f"{path}.{key}" if path and isinstance(key, str) else f"{path}[{key}]"
                          if path else str(key), depth + 1)
        if found is not None:
            return found
    return None


def _given(option: str | None, model: str) -> tuple[str, str]:
    """How messages name the ``hinge_model`` argument set to ``model``, and set to prb: the parameter, or the
    caller's ``option`` (a command-line flag)."""
    if option is None:
        return f"hinge_model={model!r} (the argument)", "hinge_model='prb'"
    return f"{option} {model}", f"{option} prb"


def _compliance_needs_profiles(mech: Mechanism, given: tuple[str, str] | None) -> list[str]:
    """The compliance and FE hinge models take every hinge's compliance matrix from its notch geometry.

    ``given`` is how the caller's ``hinge_model`` is named (that model, prb), None when the file chose it.
    """
    if mech.hinge_model == "prb" or mech.lumped is not None:
        return []
    setting, prb = given or (f'hinge_model = "{mech.hinge_model}" (top of the file)', 'hinge_model = "prb"')
    return [f"hinge '{h.name}': {setting} needs the notch geometry of every hinge, and this one has only a "
            f"stiffness; give its profile, or use the PRB hinge model ({prb})"
            for h in mech.hinges if h.profile is None]


#: The units a file's coordinates may be written in: from a nanometre to a kilometre.
_LENGTH_UNIT_RANGE = (1e-9, 1e3)


@functools.lru_cache(maxsize=64)
def _unit_scale(unit: str) -> float:
    return float(to_si(f"1 ({unit})", "m", name="length_unit"))


def length_unit(data: Mapping[str, Any], where: str) -> tuple[str, float]:
    """A description's ``length_unit`` and its size in m; a :class:`MechanismError` for a unit that is not a
    length from 1 nm to 1 km."""
    unit = data.get("length_unit", "mm")
    hint = '(use "mm", "m", "um", "in", ...)'
    if not isinstance(unit, str):
        raise MechanismError([f"{where}: length_unit = {schema.show(unit)}, expected a unit name like "
                              '"mm"'])
    if not unit.strip():
        raise MechanismError([f"{where}: length_unit is empty, expected a unit of length {hint}"])
    try:
        scale = _unit_scale(unit)
    except InputError:
        raise MechanismError([f"{where}: length_unit = {unit!r} is not a unit of length {hint}"]) from None
    low, high = _LENGTH_UNIT_RANGE
    if not low <= scale <= high:
        raise MechanismError([f"{where}: length_unit = {unit!r} is {scale:g} m; a length unit must be positive and "
                              f"between {low:g} m (nm) and {high:g} m (km) {hint}"])
    return unit, scale


# ----------------------------------------------------------------------------------------- error messages


def _entry_label(kind: str, index: int, data: Mapping) -> str:
    entries = data.get(kind)
    name = None
    if isinstance(entries, list) and index < len(entries) and isinstance(entries[index], dict):
        name = entries[index].get("name")
    if isinstance(name, str) and name:
        return f"{kind} '{name}' ({kind} #{index + 1})"
    return f"{kind} #{index + 1}"


def _allowed_keys(loc: tuple) -> list[str]:
    model: type[BaseModel] | None = schema.Document
    for part in loc:
        if isinstance(part, int) or model is None:
            continue
        field = model.model_fields.get(part)
        model = None if field is None else schema._entry_model(field.annotation)
    return list(model.model_fields) if model is not None else []


_TYPE_WORDS = {
    "bool_type": "expected true or false", "bool_parsing": "expected true or false",
    "string_type": "expected a text string", "list_type": "expected a list", "tuple_type": "expected a list",
    "dict_type": "expected a table", "model_type": "expected a table",
    "model_attributes_type": "expected a table",
    "float_type": "expected a number", "float_parsing": "expected a number", "int_type": "expected a number",
    "string_too_short": "must not be empty",
}


def _messages(errors: list[dict], data: Mapping) -> list[str]:
    messages = []
    for err in errors:
        loc = tuple(err["loc"])
        labels, rest = [], list(loc)
        if rest and rest[0] in schema.ARRAY_TABLES and len(rest) > 1 and isinstance(rest[1], int):
            labels.append(_entry_label(rest[0], rest[1], data))
            rest = rest[2:]
        elif rest and rest[0] in schema.TABLES and (len(rest) > 1 or err["type"] == "flexdyn"):
            labels.append(f"[{rest[0]}]")
            rest = rest[1:]
        # Nested lists (lumped springs): "springs #2".
        while len(rest) > 1:
            key = rest.pop(0)
            if rest and isinstance(rest[0], int):
                labels.append(f"{key} #{rest.pop(0) + 1}")
            else:
                labels.append(str(key))
        field = str(rest[0]) if rest else ""
        kind = err["type"]
        if kind == "flexdyn":
            text = err["msg"]
        elif kind == "missing":
            if not labels and field in schema.TABLES:
                text = f"the [{field}] table is required"
            else:
                text = f"{field} is required"
        elif kind == "extra_forbidden":
            allowed = _allowed_keys(loc[:-1])
            close = difflib.get_close_matches(field, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            text = f"unknown key {field!r}{hint}; allowed keys: {', '.join(allowed)}"
        elif kind == "literal_error":
            text = f"{field} = {schema.show(err['input'])}, must be one of {err['ctx']['expected']}"
        elif kind == "too_short":
            text = f"{field} is empty, give at least {err['ctx'].get('min_length', 1)} entry"
        elif kind == "list_type" and not labels and field in schema.ARRAY_TABLES:
            text = f"{field} must be an array of tables: write [[{field}]], not [{field}]"
        elif kind in _TYPE_WORDS:
            # A string where another type belongs is shown quoted, as written in TOML: fixed = "yes".
            given = err["input"]
            shown = f'"{given}"' if isinstance(given, str) else schema.show(given)
            text = f"{field} = {shown}, {_TYPE_WORDS[kind]}"
        else:
            text = f"{field}: {err['msg']}"
        messages.append(": ".join([*labels, text]))
    return messages


# -------------------------------------------------------------------------------------------------- building


def _material(entry: schema.MaterialEntry) -> tuple[Material | None, list[str]]:
    overrides = {k: getattr(entry, k) for k in ("E", "nu", "rho", "yield_strength")
                 if getattr(entry, k) is not None}
    base, why = None, "E, nu and rho must be given"
    if entry.name is not None:
        try:
            base = material(entry.name, field="name", other="give E, nu and rho")
        except InputError as error:
            why = str(error)  # not a preset, or a word for a family ("steel"): it lists the presets that fit
    if base is None:
        missing = [k for k in ("E", "nu", "rho") if k not in overrides]
        if missing:
            return None, [f"[material]: {why} (missing: {', '.join(missing)})"]
        name = entry.name or "custom"
        source = entry.source or "given in the mechanism file"
        try:
            return Material(name, overrides["E"], overrides["nu"], overrides["rho"],
                            overrides.get("yield_strength"), source), []
        except InputError as error:
            return None, [f"[material]: {error}"]
    if not overrides:
        return base, []
    source = entry.source or f"{base.source}; overridden in the mechanism file: {', '.join(overrides)}"
    try:
        return replace(base, source=source, **overrides), []
    except InputError as error:
        return None, [f"[material]: {error}"]


def _body(entry: schema.BodyEntry, mat: Material | None, thickness: float) -> Body:
    outline = None if entry.outline is None else geometry.orient_ccw(np.array(entry.outline))
    holes = tuple(np.array(h) for h in entry.holes)
    for array in (outline, *holes):  # frozen like the Body that holds them (geometry then caches their shapes)
        if array is not None:
            array.setflags(write=False)
    mass, centroid, inertia = 0.0, np.zeros(2), 0.0
    drawable = (outline is not None
                and validation.polygon_problem(outline, validation.length_tolerance(outline)) is None)
    if drawable and mat is not None:
        try:
            mass, centroid, inertia = geometry.mass_properties(outline, holes, thickness, mat.rho)
        except ValueError:
            pass  # holes as large as the outline: reported by validation
    if entry.mass is not None:
        mass = entry.mass
    if entry.inertia is not None:
        inertia = entry.inertia
    if entry.centroid is not None:
        centroid = np.array(entry.centroid)
    return Body(entry.name, entry.fixed, float(mass), np.asarray(centroid, dtype=float), float(inertia),
                outline, holes)


def _hinge(entry: schema.HingeEntry, label: str, problems: list[str]) -> Hinge:
    make_profile, models, applicable_models = _hinges_api()
    profile, model = None, entry.model
    if entry.profile is not None:
        params = {k: v for k, v in entry.profile.items() if k != "type"}
        try:
            profile = make_profile(entry.profile["type"], **params)
        except InputError as error:
            problems.append(f"{label}: profile: {error}")
    if entry.stiffness is not None and entry.model is not None:
        problems.append(f"{label}: give model (stiffness computed from the profile) or stiffness (given), "
                        "not both")
    if model is not None and model not in models:
        problems.append(f"{label}: model = {model!r}, must be one of {', '.join(models)}")
    elif model is not None and profile is not None and model not in applicable_models(profile.type):
        problems.append(f"{label}: model = {model!r} does not apply to a {profile.type} hinge; models for "
                        f"{profile.type}: {', '.join(applicable_models(profile.type))}")
    if model is None:
        if profile is None:
            model = "given"
        else:
            model = "lobontiu" if "lobontiu" in applicable_models(profile.type) else "quadrature"
    return Hinge(
        name=entry.name,
        between=entry.between,
        at=None if entry.at is None else np.array(entry.at),
        axis=float(entry.axis),
        profile=profile,
        model=model,
        stiffness=entry.stiffness,
        damping=float(entry.damping),
    )


def _build(doc: schema.Document, data: Mapping, source: str, where: str, unit: str,
           scale: float, kept: Mapping[int, Body]) -> tuple[Mechanism, list[str]]:
    problems: list[str] = []
    mat, found = _material(doc.material)
    problems += found
    thickness = doc.plate.thickness
    problems += _bare_plate_problems(data, thickness, doc.body, unit, scale)

    positions: dict[tuple[str, str], int] = {}
    for kind in schema.ARRAY_TABLES:
        for i, entry in enumerate(getattr(doc, kind)):
            positions.setdefault((kind, entry.name), i)

    def label(kind: str, name: str) -> str:
        i = positions.get((kind, name))
        return f"{kind} '{name}'" if i is None else f"{kind} '{name}' ({kind} #{i + 1})"

    bodies = tuple(kept[i] if i in kept else _body(b, mat, thickness) for i, b in enumerate(doc.body))
    hinges = tuple(_hinge(h, label("hinge", h.name), problems) for h in doc.hinge)
    ports = tuple(Port(p.name, p.body, np.array(p.at), np.array(p.direction)) for p in doc.port)
    sensors = tuple(Sensor(s.name, s.port, s.mass) for s in doc.sensor)
    point_masses = tuple(PointMass(m.name, m.body, np.array(m.at), m.mass, m.inertia) for m in doc.point_mass)
    actuators = tuple(Actuator(a.name, a.port, a.stiffness, a.moving_mass, a.damping) for a in doc.actuator)
    damping = Damping(
        modal=doc.damping.modal,
        rayleigh=None if doc.damping.rayleigh is None
        else (doc.damping.rayleigh.alpha, doc.damping.rayleigh.beta),
    )
    lumped = None
    if doc.lumped is not None:
        lumped = Lumped(doc.lumped.coordinate, doc.lumped.inertia,
                        tuple(LumpedSpring(s.hinge, s.coefficient) for s in doc.lumped.springs))
    mech = Mechanism(
        name=doc.name or Path(where).stem,
        source=source,
        material=mat if mat is not None else PRESETS["AISI 1045"],
        thickness=thickness,
        bodies=bodies,
        hinges=hinges,
        ports=ports,
        sensors=sensors,
        point_masses=point_masses,
        actuators=actuators,
        damping=damping,
        lumped=lumped,
        hinge_model=doc.hinge_model,
    )
    if problems:  # a hinge without its profile cannot be placed; report the entries first
        return mech, problems
    problems += validation.check(mech, label=label, unit=unit, scale=scale, ordered=False)
    if problems:
        return mech, _unitless_noted(problems, data, label)
    # Order every drawn hinge's bodies as (body at -l/2, body at +l/2): the hinge library's frame.
    by_name = {b.name: b for b in bodies}
    tol = validation.length_tolerance(mech)
    ordered = []
    for hinge in hinges:
        if (hinge.profile is not None and hinge.between is not None and hinge.at is not None
                and all(by_name[b].outline is not None for b in hinge.between)):
            order, _ = validation.hinge_end_bodies(hinge, by_name, tol)
            hinge = replace(hinge, between=order)
        ordered.append(hinge)
    return replace(mech, hinges=tuple(ordered)), problems


#: A plate thickness without a unit of at least 0.1 m and this many times the drawing's size (its largest extent)
#: was meant in mm: a monolithic flexure is cut from a plate thinner than, or a few times as thick as, its drawing
#: is wide (a bare thickness over 1 m is refused whatever the drawing, by the schema).
_BARE_PLATE_TO_DRAWING = 5.0
_BARE_PLATE_CHECKED = 0.1


def _bare_plate_problems(data: Mapping, thickness: float, bodies, unit: str, scale: float) -> list[str]:
    """A bare plate thickness (m) over :data:`_BARE_PLATE_TO_DRAWING` times the drawing's size: a unit slip (the
    schema refuses one over 1 m whatever the drawing)."""
    plate = data.get("plate")
    raw = plate.get("thickness") if isinstance(plate, Mapping) else None
    outlines = [np.asarray(b.outline) for b in bodies if b.outline is not None]
    if raw is None or not is_bare(raw) or not outlines:
        return []
    extent = float(np.ptp(np.vstack(outlines), axis=0).max())
    if thickness < _BARE_PLATE_CHECKED or not 0 < extent < thickness / _BARE_PLATE_TO_DRAWING:
        return []
    shown = schema.show(raw) if not isinstance(raw, str) else raw.strip()
    return [f"[plate]: thickness = {shown} means {thickness:g} m (bare numbers are SI), {thickness / extent:.3g} "
            f"times the drawing's size ({extent / scale:.6g} {unit} across), and no flexure's plate is over "
            f"{_BARE_PLATE_TO_DRAWING:g} times as thick as its drawing is wide; write it with its unit, e.g. "
            f"'{shown} mm'"]


def _unitless_noted(problems: list[str], data: Mapping, label: Callable[[str, str], str]) -> list[str]:
    """Each problem of a hinge whose profile has a length without a unit (bare numbers are SI), or whose axis is an
    angle without a unit (radians), saying how it was read: ``(t = 0.6 has no unit: read as 0.6 m = 600 mm; for
    0.6 mm write '0.6 mm')``, ``(axis = 1.5 has no unit: read as 1.5 rad = 85.9437 deg; for degrees write '1.5
    deg')``."""
    notes: dict[str, str] = {}
    for entry in data.get("hinge") or []:
        if not isinstance(entry, Mapping) or not isinstance(entry.get("name"), str):
            continue
        profile = entry.get("profile")
        read = []
        for key, raw in (profile.items() if isinstance(profile, Mapping) else ()):
            value = _bare_number(raw) if key not in ("type", "h") else None
            if value is not None:
                hint = f"; for {value:g} mm write '{value:g} mm'" if value >= 0.01 else ""
                read.append(f"{key} = {raw!r} has no unit: read as {value:g} m = {value * 1e3:g} mm{hint}")
        axis = _bare_number(entry.get("axis"))
        if axis:  # a bare 0 is 0 in every unit
            read.append(f"axis = {entry['axis']!r} has no unit: read as {axis:g} rad = {math.degrees(axis):.6g} deg; "
                        f"for degrees write '{axis:g} deg'")
        if read:
            notes[label("hinge", entry["name"]) + ":"] = "; ".join(read)
    return [next((f"{p} ({note})" for start, note in notes.items() if p.startswith(start)), p) for p in problems]


def _bare_number(raw: Any) -> float | None:
    """``raw`` as a number when it was given without a unit (a TOML number, or text that is only a number)."""
    if isinstance(raw, bool) or not isinstance(raw, int | float | str):
        return None
    try:
        value = float(raw)
    except ValueError:
        return None
    return value if math.isfinite(value) else None
