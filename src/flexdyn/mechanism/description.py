"""A parsed description compiled for its parameters: where its expressions are, and how overrides change it.

:class:`Description` holds a parsed file (the dict TOML gives) without its ``[parameters]`` table, the table
compiled (:class:`~flexdyn.mechanism.parameters.ParameterTable`), and every *site*: a string of the file, at a key
that holds a quantity or a coordinate, that is an expression of the parameters (or names something that is
neither a parameter nor a unit: a typo, reported with the closest parameter). :meth:`Description.resolve` gives
the dict the schema validates, each site replaced by its :class:`~flexdyn.mechanism.parameters.Evaluated` value
(or :class:`~flexdyn.mechanism.parameters.Failed` reason), after the overrides:

- a parameter's name -> a new value for it (``"0.5 mm"``, an expression of the other parameters, or a float in
  SI), of the parameter's dimension; the expressions that use it follow;
- a dotted path to any single value of the file (``plate.thickness``, ``hinge.H1.profile.t``,
  ``sensor.accelerometer.mass``, ``body.lever.outline.2.0``): an entry of an array of tables by its ``name``, a
  list item by its index. A key the entry does not give yet may be set if the entry's table has it
  (``hinge.H1.damping``). Text is read as the file reads it (a quantity, or an expression of the parameters);
  a float is SI (metres for a coordinate).

Strings at keys that hold text (``name``, ``body``, ``model``, ...) are never read as expressions.

Examples
--------
>>> data = {"parameters": {"t": "0.6 mm"}, "plate": {"thickness": "10 * t"}}
>>> description, problems = Description.compile(data, "m.toml")
>>> resolved, _ = description.resolve()
>>> resolved["plate"]["thickness"].si
0.006
>>> resolved, _ = description.resolve({"t": "0.5 mm"})
>>> resolved["plate"]["thickness"].si
0.005
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError, lookup
from . import schema
from .parameters import (
    LENGTH,
    Evaluated,
    Expression,
    ExpressionError,
    Failed,
    ParameterTable,
    Quantity,
    compile_expression,
    describe,
    references,
    si_unit,
)

__all__ = ["COORDINATE_KEYS", "TEXT_KEYS", "Description", "Override", "evaluate", "put"]

#: Keys whose strings are text (names, choices), never quantities: their values are not read as expressions.
TEXT_KEYS = frozenset({"name", "description", "length_unit", "hinge_model", "body", "port", "between", "model",
                       "type", "source", "coordinate", "hinge", "fixed", "material"})
#: Keys that hold coordinates (bare numbers in the file's ``length_unit``; a float override is in metres).
COORDINATE_KEYS = frozenset({"outline", "holes", "at", "centroid", "center", "radius"})
_TOP_TEXT = frozenset({"name", "description", "length_unit", "hinge_model"})

#: Where a value is in a parsed description: its keys and list indexes.
EntryPath = tuple[str | int, ...]


@dataclass(frozen=True)
class Override:
    """One override, parsed: a parameter's new expression, or a value at a path of the file.

    Parameters
    ----------
    label : str
        How messages name it (``--set t=0.5 mm`` or ``overrides['t'] = '0.5 mm'``).
    parameter : str or None
        The parameter it sets, or None.
    path : tuple
        The path it sets (keys and list indexes), when not a parameter.
    value : object
        The parameter's :class:`~flexdyn.mechanism.parameters.Expression`, or the value to put at the path.
    """

    label: str
    parameter: str | None
    path: EntryPath
    value: Any


@dataclass(frozen=True)
class Description:
    """A parsed description, its parameter table and its expression sites (see the module docstring).

    Parameters
    ----------
    data : dict
        The parsed file without ``[parameters]``.
    table : ParameterTable
        The compiled ``[parameters]`` table (empty when the file has none).
    sites : dict
        Where each site is (keys and list indexes) -> the compiled
        :class:`~flexdyn.mechanism.parameters.Expression` there, or a :class:`~flexdyn.mechanism.parameters.Failed`
        that cannot be read.
    where : str
        How messages name the description.
    defaults : dict
        Each parameter's value at the table's defaults (lengths counted in ``scale``).
    scale : float
        The description's ``length_unit``, m: expressions count lengths in it
        (:class:`~flexdyn.mechanism.parameters.Quantity`).
    """

    data: dict
    table: ParameterTable
    sites: dict
    where: str
    defaults: dict = field(default_factory=dict)
    scale: float = 1.0

    @classmethod
    def compile(cls, data: Mapping[str, Any], where: str, scale: float = 1.0) -> tuple[Description, list[str]]:
        """Compile a parsed description: its parameters, then every expression that uses them.

        Parameters
        ----------
        data : mapping
            The parsed file (with its ``[parameters]`` table, if any).
        where : str
            How messages name it.
        scale : float
            Its ``length_unit``, m: expressions count lengths in it
            (:class:`~flexdyn.mechanism.parameters.Quantity`).

        Returns
        -------
        description : Description
            The compiled description.
        problems : list of str
            Top-level keys that sit in a table (:func:`~flexdyn.mechanism.schema.misplaced_keys`), else the
            parameter table's problems (``FILE: [parameters]: rule``); empty when it compiled and evaluated.
        """
        data = dict(data)
        misplaced = schema.misplaced_keys(data)  # before the tables they make wrong: one message each
        if misplaced:
            return cls(data, ParameterTable({}, (), where, scale), {}, where, {}, scale), [
                f"{where}: {m}" for m in misplaced]
        table, problems = ParameterTable.from_table(data.pop("parameters", {}), where, scale)
        if problems:
            return cls(data, table, {}, where, {}, scale), problems
        try:
            defaults = table.values()
        except InputError as error:
            return cls(data, table, {}, where, {}, scale), [str(error)]
        sites: dict = {}
        if table.expressions:
            _find_sites(data, (), set(table.expressions), sites, scale)
        return cls(data, table, sites, where, defaults, scale), []

    @property
    def parametric(self) -> bool:
        """Whether the description has parameters or expressions (else it is validated as written)."""
        return bool(self.table.expressions or self.sites)

    def uses(self, path: EntryPath) -> frozenset[str]:
        """The parameters the site at ``path`` depends on, directly or through other parameters."""
        site = self.sites.get(path)
        if not isinstance(site, Expression):
            return frozenset()
        found: set[str] = set()
        todo = [n for n in site.names if n in self.table.expressions]
        while todo:
            name = todo.pop()
            if name not in found:
                found.add(name)
                todo += [n for n in self.table.expressions[name].names if n in self.table.expressions]
        return frozenset(found)

    def parse_overrides(self, overrides: Mapping[str, Any] | None, option: str | None = None) -> list[Override]:
        """Check ``overrides`` (names or paths -> text or SI floats) and parse them.

        Parameters
        ----------
        overrides : mapping of str to str or float, optional
            See the module docstring.
        option : str, optional
            How messages name an override (``"--set"``: ``--set t=0.5 mm``); by default
            ``overrides['t'] = '0.5 mm'``.

        Returns
        -------
        list of Override
            In the given order.

        Raises
        ------
        InputError
            An unknown name or path (with the closest one and the known ones), a value that is not a number
            or text, an expression that cannot be read, a parameter given a value of another dimension
            (``parameter`` is ``"overrides"``).
        """
        if overrides is None:
            return []
        if not isinstance(overrides, Mapping):
            raise InputError(f"overrides = {overrides!r}: expected a mapping of names or paths to values",
                             parameter="overrides")
        return [self._override(name, value, option) for name, value in overrides.items()]

    def _override(self, name: Any, value: Any, option: str | None) -> Override:
        label = f"{option} {name}={value}" if option else f"overrides[{name!r}] = {value!r}"
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"{self.where}: {label}: the name must be a parameter or an entry's path",
                             parameter="overrides")
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise InputError(f"{self.where}: {label}: the value must be a number (SI) or text like '0.5 mm'",
                             parameter="overrides")
        if isinstance(value, str) and not value.strip():
            raise InputError(f"{self.where}: {label}: the value is empty", parameter="overrides")
        if isinstance(value, int | float) and not math.isfinite(value):
            raise InputError(f"{self.where}: {label}: the value is not finite", parameter="overrides")
        try:
            parameter = name.removeprefix("parameters.")  # parameters.t is the parameter t
            if parameter in self.table.expressions:
                return Override(label, parameter, (), self._parameter_value(parameter, value))
            if name.startswith("parameters"):
                self._unknown_name(parameter)
            path = self._path(name.strip())
            return Override(label, None, path, self._path_value(path, value))
        except InputError as error:
            raise InputError(f"{self.where}: {label}: {error}", parameter="overrides") from None

    def _parameter_value(self, name: str, value: Any) -> Expression:
        dims = self.defaults[name].dims
        number = _number(value)
        if number is not None:  # SI: lengths counted in the file's unit, as the expressions count them
            magnitude = number / self.scale ** dims[0] if dims[0] else number
            return Expression(str(value), ("num", magnitude, dims, str(value)), frozenset())
        try:
            expression = compile_expression(value, set(self.table.expressions), self.scale)
            if not expression.names & (self.table.expressions.keys() - {name}):
                found = expression.evaluate({})
                if found.dims != dims:
                    raise ExpressionError(f"is {describe(found.dims)}, and the parameter {name} is "
                                          f"{describe(dims)} (its default is {self.table.expressions[name].text})")
        except ExpressionError as error:
            raise InputError(str(error)) from None
        return expression

    def _path(self, name: str) -> EntryPath:
        parts = name.split(".")
        head = parts[0]
        if len(parts) == 1 and head not in self.data:
            self._unknown_name(head)
        if head not in self.data and head not in schema.Document.model_fields:
            self._unknown_name(head)
        if head in schema.ARRAY_TABLES:
            index, rest = self._entry(head, parts[1:])
            return self._walk((head, index), rest)
        return self._walk((head,), parts[1:])

    def _unknown_name(self, name: str):
        example = "plate.thickness"
        hinges = self.data.get("hinge")
        if isinstance(hinges, list) and hinges and isinstance(hinges[0], dict) and "name" in hinges[0]:
            example += f" or hinge.{hinges[0]['name']}.profile.t"
        same = [p for p in self.table.expressions if p.lower() == name.lower()]
        try:
            lookup(dict.fromkeys(self.table.expressions), name, "parameter")
        except InputError as error:
            message = str(error)
            if same and "(did you mean" not in message:  # names differ in case only: "T" for "t"
                message = message.replace(f"{name!r};", f"{name!r} (did you mean {same[0]!r}?);", 1)
            raise InputError(f"{message}; or give the path of an entry, like {example}") from None

    def _entry(self, kind: str, parts: list[str]) -> tuple[int, list[str]]:
        entries = self.data.get(kind)
        names = [e.get("name") for e in entries if isinstance(e, dict)] if isinstance(entries, list) else []
        for cut in range(len(parts), 0, -1):  # a name may contain dots: the longest that matches
            candidate = ".".join(parts[:cut])
            if candidate in names:
                return names.index(candidate), parts[cut:]
        if not parts:
            raise InputError(f"name the {kind}: {kind}.NAME.KEY")
        lookup(dict.fromkeys(n for n in names if isinstance(n, str)), parts[0], kind)
        raise AssertionError("unreachable")  # pragma: no cover

    def _walk(self, path: EntryPath, parts: list[str]) -> EntryPath:
        node = self._at(path)
        if isinstance(node, str) and path == ("material",) and parts:
            node = {"name": node}  # material = "AISI 1045" given overrides: the table form
        for i, part in enumerate(parts):
            if isinstance(node, list):
                if not part.lstrip("-").isdigit() or not -len(node) <= int(part) < len(node):
                    raise InputError(f"{self._dotted(path)} is a list of {len(node)}; {part!r} is not an index in it")
                path, node = (*path, int(part) % len(node)), node[int(part)]
            elif isinstance(node, dict):
                if part not in node:
                    allowed = _allowed(path, node)
                    if part not in allowed or i != len(parts) - 1:
                        close = difflib.get_close_matches(part, allowed, n=1)
                        hint = f" (did you mean {close[0]!r}?)" if close else ""
                        raise InputError(f"{self._dotted(path)} has no key {part!r}{hint}; its keys are: "
                                         + ", ".join(allowed))
                path, node = (*path, part), node.get(part)
            else:
                raise InputError(f"{self._dotted(path)} is a single value; it has no {part!r}")
        if isinstance(node, dict | list):
            what = "table" if isinstance(node, dict) else "list"
            raise InputError(f"{self._dotted(path)} is a {what}, not a single value; give the path of one of its "
                             "values")
        return path

    def _dotted(self, path: EntryPath) -> str:
        """``path`` as written: an entry of an array of tables by its name (``hinge.H1.profile``)."""
        parts = [str(p) for p in path]
        if len(path) > 1 and path[0] in schema.ARRAY_TABLES and isinstance(path[1], int):
            parts[1] = str(self._at(path[:2]).get("name", f"#{path[1] + 1}"))
        return ".".join(parts)

    def _at(self, path: EntryPath) -> Any:
        node: Any = self.data
        for part in path:
            node = node[part] if isinstance(node, list) or part in node else None
        return node

    def _path_value(self, path: EntryPath, value: Any) -> Any:
        key = next((p for p in reversed(path) if isinstance(p, str)), "")
        current = self._at(path)
        parent = path[:max(i for i, p in enumerate(path) if isinstance(p, str))]
        if _is_text(parent, key, current) or (path == ("material",)):
            if key == "fixed":
                return _boolean(value)
            if not isinstance(value, str):
                raise InputError(f"{key} is text; give it as text")
            return value
        number = _number(value)
        if number is not None:
            # A bare number is SI: metres for a coordinate, whether the file wrote that coordinate as 78 or 78.0;
            # an integer entry (a hole's segments) stays an integer.
            if key in COORDINATE_KEYS:
                return Evaluated(f"{value} m", number, LENGTH)
            if isinstance(current, int) and not isinstance(current, bool) and number.is_integer():
                return int(number)
            return number
        try:
            expression = compile_expression(value, set(self.table.expressions), self.scale)
        except ExpressionError:
            return value  # as the file would have it: the schema reports what is wrong with it
        if not expression.names:  # a plain quantity ("0.5 mm"): its value now, shown as the file's own text
            found = expression.evaluate({})
            return Evaluated(value, found.si(self.scale), found.dims, plain=True)
        return expression

    def resolve(self, overrides: list[Override] | Mapping[str, Any] | None = None,
                option: str | None = None) -> tuple[dict, dict[str, Quantity]]:
        """The description with every expression evaluated, after ``overrides``.

        Parameters
        ----------
        overrides : list of Override or mapping, optional
            Parsed overrides (:meth:`parse_overrides`), or a mapping that is parsed first.
        option : str, optional
            How messages name an override (see :meth:`parse_overrides`).

        Returns
        -------
        data : dict
            The description for the schema (no ``[parameters]``): each site an ``Evaluated`` or ``Failed``.
        values : dict of str to Quantity
            Every parameter's value.

        Raises
        ------
        InputError
            A bad override (see :meth:`parse_overrides`) or a parameter that cannot be evaluated.
        """
        parsed = overrides if isinstance(overrides, list) else self.parse_overrides(overrides, option)
        values = self.parameter_values(parsed)
        data = self.data
        placed = {o.path: o.value for o in parsed if o.parameter is None}
        for path, site in self.sites.items():
            if path not in placed:
                data = put(data, path, evaluate(site, values, self.scale))
        for path, value in placed.items():
            data = put(data, path, evaluate(value, values, self.scale))
        return data, values

    def parameter_values(self, parsed: list[Override]) -> dict[str, Quantity]:
        """Every parameter's value with the parameter overrides of ``parsed`` (checked for their dimension)."""
        given = {o.parameter: o.value for o in parsed if o.parameter is not None}
        if not given:
            return self.defaults
        values = self.table.values(given)
        for o in parsed:
            if o.parameter is not None and values[o.parameter].dims != self.defaults[o.parameter].dims:
                raise InputError(f"{self.where}: {o.label}: is {describe(values[o.parameter].dims)}, and the "
                                 f"parameter {o.parameter} is {describe(self.defaults[o.parameter].dims)} "
                                 f"(its default is {self.table.expressions[o.parameter].text})",
                                 parameter="overrides")
        return values

    def si_defaults(self) -> dict[str, float]:
        """Each parameter's default in SI base units."""
        return {name: value.si(self.scale) for name, value in self.defaults.items()}

    def units(self) -> dict[str, str]:
        """Each parameter's SI unit as text ("m", "kg", "Pa", "1")."""
        return {name: si_unit(value.dims) for name, value in self.defaults.items()}


def evaluate(site: Any, values: Mapping[str, Quantity], scale: float = 1.0) -> Any:
    """What stands in the description for ``site``.

    Parameters
    ----------
    site : Expression or object
        A compiled expression, or a value placed as it is.
    values : mapping of str to Quantity
        The parameters' values.
    scale : float
        The length unit the expressions count lengths in, m.

    Returns
    -------
    Evaluated, Failed or object
        The expression's value, or why it has none; anything else as it is.

    Examples
    --------
    >>> from flexdyn.mechanism.parameters import LENGTH, Quantity, compile_expression
    >>> evaluate(compile_expression("2 * t", {"t"}), {"t": Quantity(0.5e-3, LENGTH)}).si
    0.001
    """
    if not isinstance(site, Expression):
        return site
    try:
        found = site.evaluate(values)
    except InputError as error:
        return Failed(site.text, str(error))
    return Evaluated(site.text, found.si(scale), found.dims)


def _find_sites(node: Any, path: EntryPath, names: set[str], sites: dict, scale: float) -> None:
    """Collect every string of ``node`` (not at a text key) that is an expression of ``names`` or uses a name
    that is neither a parameter nor a unit."""
    if isinstance(node, dict):
        for key, item in node.items():
            if not _is_text(path, key, item):
                _find_sites(item, (*path, key), names, sites, scale)
    elif isinstance(node, list):
        for i, item in enumerate(node):
            _find_sites(item, (*path, i), names, sites, scale)
    elif isinstance(node, str):
        try:
            expression = compile_expression(node, names, scale)
        except ExpressionError as error:
            if references(node, names):
                sites[path] = Failed(node, str(error))
            return
        if expression.names:
            sites[path] = expression


def _is_text(path: EntryPath, key: str, value: Any) -> bool:
    """Whether ``key`` of the table at ``path`` holds text (the file's arrays of tables are not text)."""
    if not path:
        return key in _TOP_TEXT or (key == "material" and isinstance(value, str))
    return key in TEXT_KEYS


def put(data: Any, path: EntryPath, value: Any) -> Any:
    """``data`` with ``value`` at ``path``, copying only the containers on the path (``data`` is unchanged).

    Parameters
    ----------
    data : dict, list or object
        A parsed description, or a part of it.
    path : tuple of str and int
        Keys and list indexes; a missing key is added (``material = "NAME"`` becomes its table).
    value : object
        What to put there.

    Returns
    -------
    dict, list or object
        The changed copy.

    Examples
    --------
    >>> data = {"plate": {"thickness": "10 mm"}}
    >>> put(data, ("plate", "thickness"), 0.008), data
    ({'plate': {'thickness': 0.008}}, {'plate': {'thickness': '10 mm'}})
    """
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(data, list):
        copy = list(data)
        copy[head] = put(data[head], rest, value)
        return copy
    copy = dict(data) if isinstance(data, dict) else {"name": data}  # material = "NAME" -> its table
    copy[head] = put(copy.get(head, {} if rest else None), rest, value)
    return copy


def _allowed(path: EntryPath, node: dict) -> list[str]:
    """The keys the table at ``path`` may have (those it has, and the schema's)."""
    keys = list(node)
    if path and path[-1] == "profile":
        keys += schema.PROFILE_PARAMETERS.get(node.get("type"), ())
    else:
        model: Any = schema.Document
        for part in path:
            if isinstance(part, int):
                continue
            found = getattr(model, "model_fields", {}).get(part)
            model = None if found is None else schema._entry_model(found.annotation)
            if model is None:
                break
        if model is not None:
            keys += list(model.model_fields)
    return list(dict.fromkeys(keys))




def _number(value: Any) -> float | None:
    """A number, or text that is one (bare numbers are SI, as in the file); None for anything else."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def _boolean(value: Any) -> bool:
    if isinstance(value, str) and value.strip().lower() in ("true", "false"):
        return value.strip().lower() == "true"
    raise InputError("fixed is true or false")
