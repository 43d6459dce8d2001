"""``flexdyn update``: the parameters of a description that reproduce measured natural frequencies.

Parse the options -> :func:`flexdyn.design.update.update` -> print its lines, or its ``to_dict()`` with ``--json``.
"""

from __future__ import annotations

import typer

from ..errors import InputError
from ._common import console, loaded, parse_set, print_json, set_option
from ._design import hinge_model_option
from ._stages import stage_clock

__all__ = ["register", "update"]


def _measured(items: list[str]) -> list:
    """``--measured`` items: each ``fK=VALUE [+- STD]`` as written, and each .json file (flexdyn damping --json)
    as its identified modes, or those it names (``damping.json:f1,f2``)."""
    import json
    from pathlib import Path

    from ..design.update import identified

    out: list = []
    for item in items:
        path, picked = _json_item(item)
        if path is None:
            out.append(item)
            continue
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, ValueError) as error:
            raise InputError(f"--measured {item}: cannot read it as JSON ({error})", parameter="measured") from None
        modes = identified(data, parameter="measured") if isinstance(data, dict) else \
            identified({}, parameter="measured")
        out.extend(_pick(modes, picked, item))
    return out


def _json_item(item: str) -> tuple[str | None, list[str] | None]:
    """``FILE.json`` -> (FILE.json, None); ``FILE.json:f1,f2`` -> (FILE.json, [f1, f2]); else (None, None)."""
    text = item.strip()
    if text.lower().endswith(".json"):
        return text, None
    head, sep, tail = text.rpartition(":")
    if sep and head.lower().endswith(".json"):
        return head, [p.strip().lower() for p in tail.split(",") if p.strip()]
    return None, None


def _pick(modes, picked: list[str] | None, item: str) -> list:
    """The identified modes named by ``picked`` (all when None)."""
    if picked is None:
        return list(modes)
    by_name = {m.name: m for m in modes}
    unknown = [p for p in picked if p not in by_name]
    if unknown or not picked:
        raise InputError(f"--measured {item}: {', '.join(unknown) or 'no mode named'}: the file holds "
                         f"{', '.join(by_name)} (write FILE.json:f1,f2)", parameter="measured")
    return [by_name[p] for p in picked]


def update(
    file: str = typer.Argument(..., help="Mechanism description (TOML path) or a shipped example name."),
    measured: list[str] = typer.Option(..., "--measured", help="A measured mode, 'f1=75 Hz +- 0.1 Hz' (the +- std "
                                       "optional, for every mode or none), or the JSON of flexdyn damping "
                                       "(FILE.json: every mode; FILE.json:f1,f2: those); repeat. "
                                       "fK is the model's K-th mode from the lowest."),
    vary: list[str] = typer.Option(..., "--vary", help="A parameter to update: 't' (from the file's value), "
                                   "'t=0.6 mm' (from that start) or 't=0.3 mm:1 mm' (bounded); repeat."),
    analysis: str = typer.Option("prb", "--analysis", help="prb (the PRB model) or fem (plane-stress FE)."),
    hinge_model: str = hinge_model_option(),
    sets: list[str] = set_option(),
    json_output: bool = typer.Option(False, "--json", help="Print machine-readable results (SI units)."),
) -> None:
    """Model updating: least squares for the parameters that reproduce the measured modes, with their std."""
    from ..mechanism import resolve

    loaded.append(str(resolve(file)))
    with stage_clock(json_output) as clock:
        clock(f"load {file}")
        from ..design._spec import template_of  # scipy and pint: when the command runs, in its first stage
        from ..design.update import update as run

        tpl = template_of(file, hinge_model)
        result = run(tpl, _measured(measured), vary, analysis=analysis, fixed=parse_set(sets), progress=clock)
    if json_output:
        print_json(result.to_dict())
        return
    for line in result.lines():
        console.print(line)
    console.print("assumptions: " + "; ".join(result.assumptions))


def register(app: typer.Typer) -> None:
    """Add ``flexdyn update`` to the app."""
    app.command()(update)
