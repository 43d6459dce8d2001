"""Parameters of a description and the expressions that use them, evaluated with units (never Python's eval).

A description may start with a ``[parameters]`` table of named quantities (``R = "4.7 mm"``); any quantity or
coordinate of the file may then be an expression of them (``"2 * R + t"``). An expression is read by pint's own
tokenizer and expression-tree builder (:func:`pint.pint_eval.build_eval_tree`), and only numbers, names (a
parameter, else a unit pint knows), ``+ - * / **`` (or ``^``) and parentheses are accepted: there is no
attribute access, call, string or subscript, so no text can run code. The tree is compiled once into SI factors
and evaluated on floats with the dimension carried beside each value (a vector of exponents of the base
dimensions), so that evaluating a design is a few float operations, and adding a length to a mass is refused
with the names of both sides.

:class:`Evaluated` (an expression's value) and :class:`Failed` (why it has none) are ``str`` subclasses that
stand in the parsed description for the text the user wrote: the schema (:mod:`flexdyn.mechanism.schema`) takes
their SI value, or reports their message, at the entry that holds them, and every message shows the text.

Examples
--------
>>> table, problems = ParameterTable.from_table({"R": "4.7 mm", "t": "0.6 mm", "h": "2 * R + t"}, "lever.toml")
>>> values = table.values()
>>> round(values["h"].value, 12), si_unit(values["h"].dims)
(0.01, 'm')
>>> compile_expression("-(2*R + t) / 2", set(values)).evaluate(values).value
-0.005
>>> compile_expression("2 * R + 1 kg", set(values)).evaluate(values)
Traceback (most recent call last):
...
flexdyn.mechanism.parameters.ExpressionError: cannot add 2 * R (a length) and 1 kg (a mass)
"""

from __future__ import annotations

import difflib
import functools
import math
import re
import tokenize
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError, lookup

__all__ = [
    "LENGTH",
    "NONE",
    "Evaluated",
    "Expression",
    "ExpressionError",
    "Failed",
    "ParameterTable",
    "Quantity",
    "compile_expression",
    "describe",
    "si_unit",
]

#: The base dimensions a value's dimension vector counts, in pint's names.
_BASE = ("[length]", "[mass]", "[time]", "[current]", "[temperature]", "[substance]", "[luminosity]")
#: A dimensionless number, and a length, as dimension vectors.
NONE: tuple[float, ...] = (0.0,) * len(_BASE)
LENGTH: tuple[float, ...] = (1.0,) + (0.0,) * (len(_BASE) - 1)

#: The longest expression read (no description needs more; it bounds the parser's recursion).
_MAX_LENGTH = 500
_OPERATORS = {"+", "-", "*", "/", "**"}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

#: SI units by dimension, for messages and :func:`si_unit` (the first of a dimension is its name there).
_WORDS = {
    "m": "a length", "kg": "a mass", "s": "a time", "1": "a dimensionless number", "Pa": "a pressure or modulus",
    "N": "a force", "N m": "a moment, torque or energy", "kg m^2": "a moment of inertia",
    "kg/m^3": "a density", "Hz": "a frequency", "m/s": "a velocity", "m/s^2": "an acceleration",
    "N/m": "a stiffness", "N s/m": "a damping coefficient", "N m s": "a rotational damping coefficient",
    "m^2": "an area", "m^3": "a volume", "m^4": "a second moment of area",
}


class ExpressionError(InputError):
    """An expression that cannot be read or evaluated; the message says why (the caller adds where).

    Parameters
    ----------
    message : str
        Why (``cannot add 2 * R (a length) and 1 kg (a mass)``).
    parameter : str, optional
        The Python parameter the expression came in by, if any.
    """


@dataclass(frozen=True)
class Quantity:
    """A value with its dimension, in the units expressions are evaluated in: SI base units (kg, s, ...; radians
    are dimensionless) but for lengths, which are in the description's ``length_unit`` (``scale`` metres).

    Lengths are counted in the file's unit so that an expression of lengths that are round numbers there gives
    what the file would give written out: ``"R + L"`` with R 4.7 mm and L 60 mm is 64.7 mm, then 64.7 * 1e-3 m,
    as the coordinate 64.7 is.

    Parameters
    ----------
    value : float
        The magnitude.
    dims : tuple of float
        Exponents of length, mass, time, current, temperature, substance, luminosity.
    """

    value: float
    dims: tuple[float, ...]

    def si(self, scale: float = 1.0) -> float:
        """The value in SI base units, lengths having been counted in units of ``scale`` metres."""
        return self.value * scale ** self.dims[0] if self.dims[0] else self.value


class Evaluated(str):
    """An expression of a description as the user wrote it (the ``str``), with its value.

    Parameters
    ----------
    text : str
        The expression as written.
    si : float
        Its value in SI base units.
    dims : tuple of float
        Its dimension vector (see :class:`Quantity`).
    plain : bool
        The text is a plain quantity (``"0.5 mm"``, no parameter): messages show it as the file's own text.
    """

    si: float
    dims: tuple[float, ...]
    plain: bool

    def __new__(cls, text: str, si: float, dims: tuple[float, ...], plain: bool = False):
        self = super().__new__(cls, text)
        self.si, self.dims, self.plain = si, dims, plain
        return self

    def __reduce__(self):
        return (Evaluated, (str(self), self.si, self.dims, self.plain))

    def value_in(self, unit: str, field: str) -> float:
        """Its value in the SI unit ``unit`` (whose dimension it must have), for the entry ``field``."""
        expected = _unit(unit).dims
        if self.dims != expected:
            if self.dims == NONE and not self.plain:  # 't' is 5 (no unit), not "a dimensionless number (5 1)"
                found = f"{self.si:.6g} (no unit)"
            else:
                found = describe(self.dims) + ("" if self.plain else f" ({self.si:.6g} {si_unit(self.dims)})")
            raise InputError(f"{field} = {str(self)!r} is {found}, expected {describe(expected)}"
                             + (f" (unit like {unit})" if unit else " (no unit)"))
        return self.si


class Failed(str):
    """An expression of a description as written (the ``str``) that has no value, with the reason.

    Parameters
    ----------
    text : str
        The expression as written.
    message : str
        Why it cannot be evaluated (an unknown name, an ill-dimensioned sum, a syntax error).
    """

    message: str

    def __new__(cls, text: str, message: str):
        self = super().__new__(cls, text)
        self.message = message
        return self

    def __reduce__(self):
        return (Failed, (str(self), self.message))


def describe(dims: tuple[float, ...]) -> str:
    """What a dimension is called in messages ("a length").

    Parameters
    ----------
    dims : tuple of float
        A dimension vector (see :class:`Quantity`).

    Returns
    -------
    str
        Its name, or ``"the dimension m^2 kg"`` when it has none.

    Examples
    --------
    >>> describe(LENGTH), describe(NONE)
    ('a length', 'a dimensionless number')
    """
    unit = si_unit(dims)
    return _WORDS.get(unit, f"the dimension {unit}")


def si_unit(dims: tuple[float, ...]) -> str:
    """The SI unit of a dimension, as text pint reads ("m", "kg m^2", "Pa", "1" for a number).

    Parameters
    ----------
    dims : tuple of float
        A dimension vector (see :class:`Quantity`).

    Returns
    -------
    str
        A named SI unit where there is one, else the base units with their powers (``"m^2 kg s^-3"``).

    Examples
    --------
    >>> si_unit(LENGTH), si_unit(NONE), si_unit((-1.0, 1.0, -2.0, 0.0, 0.0, 0.0, 0.0))
    ('m', '1', 'Pa')
    """
    named = _named_units().get(tuple(dims))
    if named is not None:
        return named
    symbols = ("m", "kg", "s", "A", "K", "mol", "cd")
    return " ".join(s if p == 1 else f"{s}^{p:g}" for s, p in zip(symbols, dims, strict=True) if p)


@functools.cache
def _named_units() -> dict[tuple[float, ...], str]:
    found: dict[tuple[float, ...], str] = {}
    for unit in _WORDS:
        found.setdefault(_unit(unit).dims, unit)
    return found


@functools.cache
def _unit(name: str) -> Quantity:
    """One ``name`` (a unit pint knows, "mm", "GPa", "kg m^2") in SI base units; InputError if it is none."""
    from ..units import registry

    ureg = registry()
    text = name.replace("^", "**")
    if text in ("", "1"):
        return Quantity(1.0, NONE)
    try:
        one = ureg.Quantity(1.0, ureg.parse_units(text)).to_base_units()
        two = ureg.Quantity(2.0, ureg.parse_units(text)).to_base_units()
    except Exception:  # pint raises several types for names it does not know
        raise InputError(f"{name!r} is not a unit") from None
    if not math.isclose(float(two.magnitude), 2 * float(one.magnitude), rel_tol=1e-12):
        raise InputError(f"{name!r} is a unit with an offset (a temperature scale); an expression cannot use it")
    dims = [0.0] * len(_BASE)
    for dimension, power in one.dimensionality.items():
        if dimension not in _BASE:
            raise InputError(f"{name!r} has the dimension {dimension}, which no description uses")
        dims[_BASE.index(dimension)] = float(power)
    return Quantity(float(one.magnitude), tuple(dims))


# ----------------------------------------------------------------------------------------------- expressions


@dataclass(frozen=True)
class Expression:
    """An expression compiled to a tree of SI constants, parameter names and operators.

    Parameters
    ----------
    text : str
        The expression as written.
    tree : tuple
        ``("num", value, dims, text)`` (a number or a unit, SI), ``("par", name, text)``,
        ``("neg", node, text)``, ``("op", operator, left, right, text)``.
    names : frozenset of str
        The names it uses that are not units pint knows, or that ``parameters`` named at compilation (those are
        parameters, or unknown).
    known : frozenset of str
        The ``parameters`` named at compilation: an unknown name evaluated without their values (an override
        ``--set t=abc``) is reported against them, not against an empty list.
    """

    text: str
    tree: tuple
    names: frozenset[str]
    known: frozenset[str] = field(default=frozenset(), compare=False)

    def evaluate(self, values: Mapping[str, Quantity]) -> Quantity:
        """The expression's value, given the parameters' ``values``.

        Parameters
        ----------
        values : mapping of str to Quantity
            The parameters' values.

        Returns
        -------
        Quantity
            The value, finite, in SI base units.

        Raises
        ------
        ExpressionError
            An unknown name (with the closest parameter), an ill-dimensioned sum or power, a division by zero,
            a value that is not finite.
        """
        try:
            result = _evaluate(self.tree, values)
        except _Unknown as unknown:
            raise _unknown_error(unknown.args[0], values, self.known) from None
        except ZeroDivisionError:
            raise ExpressionError("divides by zero") from None
        except OverflowError:
            raise ExpressionError("overflows (a number too large for a float)") from None
        if not math.isfinite(result.value):
            raise ExpressionError("is not finite")
        return result


def _evaluate(node: tuple, values: Mapping[str, Quantity]) -> Quantity:
    kind = node[0]
    if kind == "num":
        return Quantity(node[1], node[2])
    if kind == "par":
        found = values.get(node[1])
        if found is None:
            raise _Unknown(node[1])
        return found
    if kind == "neg":
        value = _evaluate(node[1], values)
        return Quantity(-value.value, value.dims)
    _, op, left_node, right_node, _ = node
    left, right = _evaluate(left_node, values), _evaluate(right_node, values)
    if op == "*":
        return Quantity(left.value * right.value, tuple(a + b for a, b in zip(left.dims, right.dims, strict=True)))
    if op == "/":
        return Quantity(left.value / right.value, tuple(a - b for a, b in zip(left.dims, right.dims, strict=True)))
    if op in ("+", "-"):
        if left.dims != right.dims:
            verb = "add" if op == "+" else "subtract"
            raise ExpressionError(f"cannot {verb} {left_node[-1]} ({describe(left.dims)}) and {right_node[-1]} "
                                  f"({describe(right.dims)})")
        return Quantity(left.value + right.value if op == "+" else left.value - right.value, left.dims)
    return _power(left, right, left_node, right_node)


def _power(base: Quantity, exponent: Quantity, base_node: tuple, exponent_node: tuple) -> Quantity:
    if exponent.dims != NONE:
        raise ExpressionError(f"the exponent {exponent_node[-1]} of {base_node[-1]} is {describe(exponent.dims)}; "
                              "an exponent is a dimensionless number")
    value = base.value ** exponent.value
    if isinstance(value, complex):
        raise ExpressionError(f"{base_node[-1]} ** {exponent_node[-1]}: a negative number to a fractional power")
    return Quantity(value, tuple(d * exponent.value for d in base.dims))


class _Unknown(Exception):
    """A name of an expression with no value (raised inside :func:`_evaluate`, reported by ``evaluate``)."""


def _unknown_error(name: str, values: Mapping[str, Quantity], known: frozenset[str]) -> ExpressionError:
    if not values and known - {name}:  # an override evaluated alone: name the file's parameters
        listed = sorted(known)
        close = difflib.get_close_matches(name, listed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return ExpressionError(f"{name!r} is not a number, a quantity or a parameter of the file ({', '.join(listed)})"
                               f"{hint}")
    try:
        lookup(dict.fromkeys(sorted(values)), name, "parameter")
    except InputError as error:
        return ExpressionError(f"{name!r} is neither a parameter nor a unit: {error}")
    return ExpressionError(f"{name!r} has no value")  # not reached: a name with a value is not unknown


def compile_expression(text: str, parameters: frozenset[str] | set[str] = frozenset(),
                       scale: float = 1.0) -> Expression:
    """Read an expression with pint's tokenizer and tree builder, and compile it.

    Parameters
    ----------
    text : str
        ``"2 * R + t"``, ``"-(2*R + t) / 2"``, ``"4.7 mm"``; ``^`` is the same as ``**``.
    parameters : set of str
        Names that are parameters: they win over units of the same name (``t`` is not a tonne, ``L`` not a
        litre).
    scale : float
        The description's length unit, m: lengths are counted in it (see :class:`Quantity`).

    Returns
    -------
    Expression
        The compiled expression; a name that is neither in ``parameters`` nor a unit is kept as a parameter
        name, reported (with the closest parameter) when evaluated.

    Raises
    ------
    ExpressionError
        Anything but numbers, names, ``+ - * / **`` and parentheses, or text pint cannot build a tree of.

    Examples
    --------
    >>> sorted(compile_expression("2 * R + t", {"R", "t"}).names)
    ['R', 't']
    >>> compile_expression("__import__('os')")
    Traceback (most recent call last):
    ...
    flexdyn.mechanism.parameters.ExpressionError: 'os' (a text string) is not allowed in an expression (numbers, \
parameters, units, + - * / ** and parentheses)
    """
    from pint import pint_eval

    if len(text) > _MAX_LENGTH:
        raise ExpressionError(f"is {len(text)} characters long; an expression has at most {_MAX_LENGTH}")
    source = text.strip().replace("^", "**")
    if not source:
        raise ExpressionError("is empty")
    try:
        tokens = list(pint_eval.tokenizer(source))
    except (tokenize.TokenError, SyntaxError, IndentationError) as error:
        raise ExpressionError(f"cannot be read ({error})") from None
    for token in tokens:
        _check_token(token)
    try:
        tree = pint_eval.build_eval_tree(tokens)
    except (Exception, RecursionError):  # pint's builder raises DefinitionSyntaxError, AssertionError, IndexError
        raise ExpressionError("is not a complete expression (check the operators and parentheses)") from None
    names: set[str] = set()
    return Expression(text, _compile(tree, source, set(parameters), names, scale), frozenset(names),
                      frozenset(parameters))


def _check_token(token) -> None:
    kind, string = token.type, token.string
    if kind in (tokenize.NUMBER, tokenize.NAME, tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER):
        return
    if kind == tokenize.OP and (string in _OPERATORS or string in "()"):
        return
    what = {tokenize.STRING: "a text string", tokenize.OP: "an operator"}.get(kind, "a symbol")
    if kind == tokenize.OP and string == ".":
        what = "attribute access"
    shown = string if kind == tokenize.STRING else repr(string)
    raise ExpressionError(f"{shown} ({what}) is not allowed in an expression (numbers, parameters, units, "
                          "+ - * / ** and parentheses)")


def _span(node, source: str) -> str:
    tokens = []

    def walk(n):
        if n is None:
            return
        if hasattr(n, "left") and not hasattr(n, "type"):
            walk(n.left)
            if n.operator is not None:
                tokens.append(n.operator)
            walk(n.right)
        else:
            tokens.append(n)

    walk(node)
    start = min(t.start[1] for t in tokens)
    end = max(t.end[1] for t in tokens)
    text = source[start:end].strip()
    # A group in parentheses keeps them ("(-R/m) ** 0.5", not "-R/m ** 0.5"), when they enclose just it.
    before, after = source[:start].rstrip(), source[end:].lstrip()
    if before.endswith("(") and after.startswith(")") and text.count("(") == text.count(")"):
        text = f"({text})"
    return text


def _compile(node, source: str, parameters: set[str], names: set[str], scale: float) -> tuple:
    text = _span(node, source)
    if node.right is not None:
        op = node.operator.string if node.operator is not None else "*"
        if op not in _OPERATORS:
            raise ExpressionError(f"{op!r} is not an operator an expression may use (+ - * / **)")
        return ("op", op, _compile(node.left, source, parameters, names, scale),
                _compile(node.right, source, parameters, names, scale), text)
    if node.operator is not None:
        sign = node.operator.string
        if sign not in ("+", "-"):
            raise ExpressionError(f"{sign!r} has nothing on its left in {text!r} (a sign is + or -)")
        inner = _compile(node.left, source, parameters, names, scale)
        return inner if sign == "+" else ("neg", inner, text)
    token = node.left
    if token.type == tokenize.NUMBER:
        try:
            value = float(token.string)
        except ValueError:
            raise ExpressionError(f"{token.string!r} is not a number") from None
        return ("num", value, NONE, text)
    name = token.string
    if name in parameters:
        names.add(name)
        return ("par", name, text)
    try:
        unit = _unit(name)
    except InputError as error:
        if "is not a unit" not in str(error):
            raise ExpressionError(str(error)) from None
        names.add(name)  # unknown: reported, with the closest parameter, when evaluated
        return ("par", name, text)
    if any(unit.dims[3:]):
        # A current, temperature, amount or luminosity: no quantity of a description has one, and pint's
        # prefixes make such units of many typos ("RR" is ronna-R, the gas constant).
        close = difflib.get_close_matches(name, sorted(parameters), n=1)
        hint = f"; did you mean the parameter {close[0]!r}?" if close else ""
        raise ExpressionError(f"{name!r} is not a parameter, and pint reads it as a unit of {describe(unit.dims)}, "
                              f"which no quantity of a description has{hint}")
    factor = unit.value / scale ** unit.dims[0] if unit.dims[0] else unit.value  # "mm" in a file in mm: 1
    return ("num", factor, unit.dims, text)


def references(text: str, parameters: Mapping[str, Any] | set[str]) -> bool:
    """Whether ``text`` names one of ``parameters`` as a word (so that it is meant as an expression of them)."""
    return any(word in parameters for word in _WORD.findall(text))


# ------------------------------------------------------------------------------------------- the parameters


@dataclass(frozen=True)
class ParameterTable:
    """The ``[parameters]`` table compiled: each parameter's expression, in an order that evaluates each after
    the parameters it uses.

    Parameters
    ----------
    expressions : dict of str to Expression
        Each parameter's expression (a bare number is a dimensionless constant), in the file's order.
    order : tuple of str
        The names in dependency order.
    where : str
        How messages name the description (its file).
    scale : float
        The description's length unit, m (see :class:`Quantity`).
    """

    expressions: dict[str, Expression]
    order: tuple[str, ...]
    where: str
    scale: float = 1.0

    @classmethod
    def from_table(cls, table: Any, where: str, scale: float = 1.0) -> tuple[ParameterTable, list[str]]:
        """Compile a ``[parameters]`` table (names to quantity strings or numbers).

        Parameters
        ----------
        table : mapping
            The table as TOML parses it.
        where : str
            How messages name the description.
        scale : float
            The description's length unit, m (see :class:`Quantity`).

        Returns
        -------
        table : ParameterTable
            The compiled table (empty when there are problems).
        problems : list of str
            Every problem, ``FILE: [parameters]: rule``: a name that is not an identifier, a value that is not a
            quantity, an expression that cannot be read, a cycle of parameters.
        """
        if not isinstance(table, Mapping):
            return cls({}, (), where, scale), [f"{where}: parameters must be a table: [parameters] with lines "
                                        'NAME = "4.7 mm"']
        problems, expressions = [], {}
        for name, value in table.items():
            try:
                expressions[name] = _parameter_expression(name, value, set(table), scale)
            except InputError as error:
                problems.append(f"{where}: [parameters]: {error}")
        if problems:
            return cls({}, (), where, scale), problems
        order, cycle = _dependency_order(expressions)
        if cycle:
            return cls({}, (), where, scale), [f"{where}: [parameters]: {', '.join(sorted(set(cycle)))} depend on each "
                                        f"other ({' -> '.join(cycle)}); a parameter may use others, not itself "
                                        "through them"]
        return cls(expressions, order, where, scale), []

    def values(self, given: Mapping[str, Expression] | None = None) -> dict[str, Quantity]:
        """Every parameter's value, with ``given`` expressions in place of the table's for some of them.

        Parameters
        ----------
        given : mapping of str to Expression, optional
            Overrides (already checked to name parameters).

        Returns
        -------
        dict of str to Quantity
            By name, in the table's order.

        Raises
        ------
        InputError
            A parameter that cannot be evaluated (``FILE: [parameters]: NAME = 'EXPRESSION': reason``), or
            overrides that make parameters depend on each other.
        """
        expressions = self.expressions if not given else {**self.expressions, **given}
        order = self.order
        if given and any(e.names for e in given.values()):
            order, cycle = _dependency_order(expressions)
            if cycle:
                raise InputError(f"{self.where}: [parameters]: the overrides make {' -> '.join(cycle)} depend on "
                                 "each other")
        values: dict[str, Quantity] = {}
        for name in order:
            expression = expressions[name]
            try:
                values[name] = expression.evaluate(values)
            except InputError as error:
                raise InputError(f"{self.where}: [parameters]: {name} = {expression.text!r}: {error}") from None
        return {name: values[name] for name in expressions}


def _parameter_expression(name: Any, value: Any, names: set[str], scale: float) -> Expression:
    if not isinstance(name, str) or not _NAME.match(name):
        raise InputError(f"{name!r} is not a parameter name (letters, digits and _, not starting with a digit)")
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        shown = "a table" if isinstance(value, dict) else "a list" if isinstance(value, list) else repr(value)
        raise InputError(f"{name} = {shown}: a parameter is a quantity like \"4.7 mm\" or a number")
    if not isinstance(value, str):
        if not math.isfinite(value):
            raise InputError(f"{name} = {value}: is not finite")
        return Expression(repr(value), ("num", float(value), NONE, repr(value)), frozenset())
    try:
        return compile_expression(value, names, scale)
    except ExpressionError as error:
        raise InputError(f"{name} = {value!r}: {error}") from None


def _dependency_order(expressions: Mapping[str, Expression]) -> tuple[tuple[str, ...], list[str]]:
    """The names ordered so that each follows those it uses, and a cycle (names, the first repeated) if any.

    A depth-first search with its own stack (a chain of thousands of parameters must not exhaust Python's
    recursion). Names an expression uses that are not parameters are left for its evaluation to report."""
    order: list[str] = []
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in expressions:
        if state.get(root) == 2:
            continue
        path: list[str] = [root]
        pending = [iter(sorted(expressions[root].names & expressions.keys()))]
        state[root] = 1
        while pending:
            used = next(pending[-1], None)
            if used is None:
                done = path.pop()
                pending.pop()
                state[done] = 2
                order.append(done)
            elif state.get(used) == 1:
                return tuple(order), [*path[path.index(used):], used]
            elif state.get(used) != 2:
                state[used] = 1
                path.append(used)
                pending.append(iter(sorted(expressions[used].names & expressions.keys())))
    return tuple(order), []
