"""The HTML report of one mechanism: every method compared, every assumption stated, the pictures shown.

:func:`mechanism_document` turns a :class:`flexdyn.compare.study.MechanismComparison` into an
:class:`~flexdyn.report.html.HtmlDocument` and the JSON of every result; :func:`write_mechanism_report` writes
both into a folder (``report.html``, ``results.json``, ``figures/``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import figures
from .html import HtmlDocument, Section
from .versions import versions

__all__ = ["hinge_stiffness_table", "mechanism_document", "write_mechanism_report"]

_PRETTY = figures.SOURCE_NAMES


def pretty(name: str) -> str:
    return _PRETTY.get(name, name.replace("_", " "))


def hinge_stiffness_table(mechanism, prb_model=None) -> tuple[dict[str, dict[str, float]], list[str]]:
    """Rotational stiffness K = 1/C_thz_Mz of every hinge by every model of ``flexdyn.hinges`` (N m/rad).

    Returns the table ``{hinge: {model: K}}`` and notes (models that do not apply to a profile, hinges given by
    their stiffness only). The model each hinge uses in the PRB is listed as "used by the PRB".
    """
    table, notes = {}, []
    try:
        from ..hinges import applicable_models, stiffness
    except ImportError:
        applicable_models, stiffness = None, None
        notes.append("the hinge library is not available: only the stiffness used by the PRB is shown")
    material, b = mechanism.material, mechanism.thickness
    for hinge in mechanism.hinges:
        row = {}
        if hinge.profile is not None and stiffness is not None:
            for model in applicable_models(hinge.profile.type):
                try:
                    row[model] = float(stiffness(hinge.profile, E=material.E, b=b, nu=material.nu, model=model))
                except (ValueError, TypeError, NotImplementedError) as error:
                    notes.append(f"hinge {hinge.name}, model {model}: not applicable ({error})")
        elif hinge.stiffness is not None:
            row["given"] = float(hinge.stiffness)
        if prb_model is not None and hinge.name in getattr(prb_model, "hinge_stiffness", {}):
            row[f"used by the PRB ({hinge.model if hinge.profile is not None else 'given'})"] = \
                float(prb_model.hinge_stiffness[hinge.name])
        table[hinge.name] = row
    return table, list(dict.fromkeys(notes))


def _description_section(doc: HtmlDocument, comparison) -> None:
    mech = comparison.mechanism
    section = doc.section("The mechanism")
    mat = mech.material
    section.paragraph(f"{mech.name} (from {mech.source}). Material {mat.name}: E = {mat.E / 1e9:.4g} GPa, "
                      f"nu = {mat.nu:g}, rho = {mat.rho:g} kg/m^3; plate thickness b = {mech.thickness * 1e3:.4g} mm.")
    if any(b.outline is not None for b in mech.bodies):
        section.figure(figures.mechanism_figure(mech), "mechanism", "The mechanism as described: bodies (ground "
                       "hatched), hinge notches in orange, ports as green arrows, actuators as springs to ground "
                       "along their port's direction, sensors as yellow squares.")
    if mech.bodies:
        section.table(["body", "fixed", "mass (g)", "inertia about centroid (kg m^2)", "centroid (mm)"],
                      [[b.name, "yes" if b.fixed else "no", b.mass * 1e3, b.inertia,
                        ", ".join(f"{c * 1e3:.4g}" for c in np.asarray(b.centroid))] for b in mech.bodies],
                      caption="Bodies")
    rows = []
    for h in mech.hinges:
        profile = h.profile
        geometry = ("stiffness given" if profile is None else
                    f"{profile.type}: " + ", ".join(f"{k} = {v * 1e3:.4g} mm" for k, v in profile.params.items()
                                                     if isinstance(v, int | float)))
        between = " - ".join(h.between) if h.between else "(lumped)"
        rows.append([h.name, between, geometry, h.model, h.damping])
    if rows:
        section.table(["hinge", "between", "profile", "stiffness model", "damper (N m s/rad)"], rows,
                      caption="Hinges")
    if mech.lumped is not None:
        lumped = mech.lumped
        section.table(["hinge", "coefficient c_i"], [[s.hinge, s.coefficient] for s in lumped.springs],
                      caption=f"Lumped model about {lumped.coordinate}: K_eq = sum c_i K_i, "
                              f"J_eq = {lumped.inertia:.4g} kg m^2")
    if mech.ports or mech.sensors:
        section.table(["port", "body", "at (mm)", "direction"],
                      [[p.name, p.body, ", ".join(f"{c * 1e3:.4g}" for c in p.at),
                        ", ".join(f"{c:.3g}" for c in p.direction)] for p in mech.ports], caption="Ports")
        if mech.sensors:
            section.table(["sensor", "port", "mass (g)"], [[s.name, s.port, s.mass * 1e3] for s in mech.sensors],
                          caption="Sensors (point masses at their ports)")
    section.paragraph(f"Damping in the description: {mech.damping.description}.")


def _hinge_section(doc: HtmlDocument, comparison) -> dict:
    mech = comparison.mechanism
    table, notes = hinge_stiffness_table(mech, comparison.models.get("prb"))
    section = doc.section("Hinge stiffness by every model")
    models = list(dict.fromkeys(m for row in table.values() for m in row))
    if models:
        section.table(["hinge", *[f"{m} (N m/rad)" for m in models]],
                      [[h, *[row.get(m) for m in models]] for h, row in table.items()],
                      caption="Rotational stiffness K = 1 / C(theta_z, M_z) of each hinge", notes=notes)
        section.figure(figures.hinge_stiffness_figure(table), "hinge-stiffness",
                       "Rotational stiffness of each hinge by every closed form, as its difference from exact "
                       "quadrature (the quadrature values are in the legend and the table above).")
    else:
        section.paragraph("No hinge stiffness to show.")
    return {"stiffness": table, "notes": notes}


def _modes_section(doc: HtmlDocument, comparison) -> None:
    table = comparison.modes
    section = doc.section("Natural frequencies and mode shapes")
    names = table.columns  # a measurement that matched no mode gets a note, not a column of dashes
    headers = ["row", *[f"{pretty(name)} (Hz)" for name in names]]
    rows, damping = [], []
    for number, entry in enumerate(table.rows()):
        row, zeta_row = [entry["mode"]], [entry["mode"]]
        for name in names:
            item = entry.get(name)
            if item is None:
                row.append(None)
                zeta_row.append(None)
                continue
            row.append(f"{table.frequency_text(name, item)}; {table.pairing_text(name, item, number)}")
            zeta = f"{item['damping_ratio']:.4g}"
            if item.get("damping_ratio_std") is not None and np.isfinite(item["damping_ratio_std"]):
                zeta += f" ± {item['damping_ratio_std']:.2g}"
            zeta_row.append(zeta)
        rows.append(row)
        damping.append(zeta_row)
    notes = [f"in brackets: (f - f_ref) / f_ref with f_ref = {pretty(table.reference)}; each cell names the "
             "mode of that method on the row and its MAC against the row's PRB mode (or PRB-compliance mode "
             "where the PRB has none)", *table.notes, *table.unpaired_lines(pretty)]
    section.table(headers, rows, caption="Undamped natural frequencies of every method, modes paired by shape",
                  notes=notes)
    section.table(["row", *[pretty(name) for name in names]], damping, caption="Damping ratios",
                  notes=["models: the damping of the description (modal ratios); measured: identified, "
                         "± one standard deviation"])
    if comparison.skipped:
        section.items([f"{pretty(k)}: {v}" for k, v in comparison.skipped.items()], "Methods that did not run")
    section.figure(figures.frequency_figure(table, names={name: pretty(name) for name in names}), "frequencies",
                   "Natural frequencies of every method, mode by mode, with the difference from the reference.")
    prb_model, prb_modal = comparison.models.get("prb"), comparison.modal.get("prb")
    if prb_model is not None and prb_model.hinge_model != "lumped" and prb_modal.shapes is not None:
        section.figure(figures.prb_mode_shape_figure(prb_model, prb_modal), "prb-modes",
                       "PRB mode shapes: rigid bodies moved by each mode (exaggerated).")
    fe_model, fe_modal = comparison.models.get("fem"), comparison.modal.get("fem")
    if fe_model is not None and fe_modal is not None and fe_model.dim == 2:
        section.figure(figures.fem_mode_shape_figure(fe_model, fe_modal), "fem-modes",
                       "FE mode shapes (plane stress): deformed mesh coloured by displacement (exaggerated).")


def _dynamics_sections(doc: HtmlDocument, comparison) -> None:
    section = doc.section("Damped free responses")
    unit = comparison.dynamics[0].velocity_unit if comparison.dynamics else "m/s"
    scale, shown = (1e3, "mm/s") if unit == "m/s" else (1.0, unit)
    curves, errors, t_common = {}, {}, None
    seen = set()
    for dyn in comparison.dynamics:
        responses = dyn.details.get("responses", {})
        t_end = dyn.details.get("t_end", 1.0)
        t = np.linspace(0, t_end, 4000)
        if dyn.zeta not in seen:
            seen.add(dyn.zeta)
            curves[f"zeta = {dyn.zeta:.4g} (closed form)"] = (t, responses["closed_form"].velocity(t))
            if responses.get("fem") is not None:
                curves[f"zeta = {dyn.zeta:.4g} (FE transient)"] = (t, responses["fem"].velocity(t))
        reference = responses["closed_form"].velocity(t)
        first = abs(dyn.closed_form.velocities[0])
        errors[f"zeta = {dyn.zeta:.4g}, {dyn.label}"] = (responses["numerical"].velocity(t) - reference) / first
        if responses.get("fem") is not None:
            errors[f"zeta = {dyn.zeta:.4g}, FE transient"] = (responses["fem"].velocity(t) - reference) / first
        t_common = t if t_common is None or (t.size and t[-1] < t_common[-1]) else t_common
    if curves:
        section.paragraph(f"Free decays at the output {comparison.output}: " + "; ".join(
            dict.fromkeys(a for d in comparison.dynamics for a in d.assumptions[-3:])) + ".")
        section.figure(figures.velocity_figure(curves, unit=shown, scale=scale,
                                               title="Free decay at each damping ratio: velocity"),
                       "velocity", "Velocity of the free decay at each damping ratio (the paper's Figure 16).")
        n = min(len(e) for e in errors.values())
        section.figure(figures.velocity_error_figure(t_common[:n], {k: v[:n] for k, v in errors.items()}),
                       "velocity-error", "Velocity difference against the closed form, in percent of the first "
                                         "peak (the paper's Figure 15, done right).")
    table_section = doc.section("Dynamic comparison per period (the paper's Tables 4 and 5, done right)")
    table_section.paragraph(
        "The k-th velocity peak from the closed form, from numerical time integration of the PRB model and from "
        "the FE transient. Peaks are where the acceleration crosses zero (analytic for the closed form, root "
        "finding on the continuous output otherwise). Time errors are fractions of the damped period T_d. Two "
        "exact solutions of the same model agree to round-off; an integrator's phase error, or another model's "
        "different frequency, shows as a time error growing linearly with k (the drift).")
    table_section.items(_decayed_mode_lines(comparison), "The mode released")
    for dyn in comparison.dynamics:
        _dynamic_table(table_section, dyn, unit, scale, shown)
    if comparison.dynamics:
        table_section.figure(figures.period_error_figure(comparison.dynamics), "dynamic-errors",
                             "Errors against the closed form at every period: a flat line at round-off is two "
                             "exact solutions agreeing; a rising line is a phase error (integrator) or a "
                             "frequency difference (another model).")


def _decayed_mode_lines(comparison) -> list[str]:
    """Which PRB mode the free decays release and why, and which FE mode the FE transient does."""
    lines = []
    for dyn in comparison.dynamics:
        if dyn.mode is None:
            continue
        f = float(comparison.modal["prb"].frequencies[dyn.mode - 1])
        lines.append(f"PRB mode {dyn.mode} ({f:.5g} Hz): {dyn.mode_reason}")
        if dyn.fem_mode_reason:
            lines.append(f"FE transient: {dyn.fem_mode_reason}")
    return list(dict.fromkeys(lines))


def _dynamic_table(section: Section, dyn, unit: str, scale: float, shown: str, name: str = "") -> None:
    has_fem = dyn.fem is not None
    headers = ["period", "t closed form (s)", "t numerical (s)", *(["t FE (s)"] if has_fem else []),
               f"v closed form ({shown})", f"v numerical ({shown})", *([f"v FE ({shown})"] if has_fem else []),
               "time error / T_d", "velocity error", *(["FE time error / T_d", "FE velocity error"] if has_fem
                                                        else [])]
    rows = []
    for row in dyn.rows():
        rows.append([row["period"], f"{row['time_closed_form']:.8f}", f"{row['time_numerical']:.8f}",
                     *([f"{row['time_fem']:.8f}"] if has_fem else []),
                     row["velocity_closed_form"] * scale, row["velocity_numerical"] * scale,
                     *([row["velocity_fem"] * scale] if has_fem else []),
                     f"{row['time_error']:.3e}", f"{row['velocity_error']:.3e}",
                     *([f"{row['time_error_fem']:.3e}", f"{row['velocity_error_fem']:.3e}"] if has_fem else [])])
    notes = [f"T_d = {dyn.damped_period:.6g} s; {dyn.count} periods in the record",
             f"numerical: {dyn.numerical.method}; drift {dyn.drift('numerical'):.3e} of a period per period"]
    if has_fem:
        method = dyn.fem.method.removeprefix("FE transient: ")
        notes.append(f"FE transient: {method}; drift {dyn.drift('fem'):.3e} of a period per period (a different "
                     "natural frequency, not an integration error); released from the same displacement, its "
                     "peak velocities differ by about the ratio of the frequencies")
    name = name or dyn.label
    section.table(headers, rows, caption=f"zeta = {dyn.zeta:.4g}, {name}: velocity peaks and errors", notes=notes,
                  digits=6)


def _identification_section(doc: HtmlDocument, comparison) -> None:
    if not comparison.identification:
        return
    section = doc.section("Identification from measurement")
    rows = []
    for result in comparison.identification:
        source = result.record.name if getattr(result, "record", None) is not None else "(record)"
        for i, mode in enumerate(result.modes):
            rows.append([source, result.method, i + 1, f"{mode.frequency:.6g} ± {mode.frequency_std:.2g}",
                         f"{mode.damping_ratio:.5g} ± {mode.damping_ratio_std:.2g}", mode.uncertainty])
    section.table(["record", "method", "mode", "damped frequency (Hz)", "damping ratio", "uncertainty"], rows,
                  caption="Identified modes (one standard deviation)")
    for i, result in enumerate(comparison.identification):
        if getattr(result, "record", None) is not None:
            section.figure(figures.identification_figure(result), f"identification-{i + 1}",
                           f"Record {i + 1} and the free decay identified from it ({result.method}), residual.")
        section.items(list(getattr(result, "assumptions", ())) + list(getattr(result, "warnings", ())),
                      f"Assumptions and warnings, record {i + 1}")


def _assumptions_section(doc: HtmlDocument, comparison) -> None:
    section = doc.section("Every assumption")
    for name, result in comparison.modal.items():
        section.items(result.assumptions, pretty(name))
    dyn_notes = list(dict.fromkeys(a for d in comparison.dynamics for a in d.assumptions))
    section.items(dyn_notes, "Dynamic comparison")
    extra = [a for a in comparison.assumptions if not any(a.startswith(f"{n}: ") for n in comparison.modal)]
    if extra:
        section.items(extra, "Study")


def versions_section(doc: HtmlDocument, found: dict | None = None) -> dict:
    found = found or versions()
    section = doc.section("Versions")
    section.table(["package", "version"], [[k, v] for k, v in found.items()],
                  caption="flexdyn and its dependencies")
    return found


def mechanism_document(comparison) -> tuple[HtmlDocument, dict]:
    """The report of a :class:`~flexdyn.compare.study.MechanismComparison` and its JSON data."""
    mech = comparison.mechanism
    doc = HtmlDocument(f"flexdyn report: {mech.name}",
                       f"Comparison of methods from {mech.source}: PRB, FE, time integration and measurement.")
    summary = doc.section("Summary")
    lines = []
    for entry in comparison.modes.rows()[:3]:
        parts = [f"{pretty(name)} {item['frequency']:.5g} Hz" for name, item in comparison.modes.methods(entry)]
        lines.append(f"mode {entry['mode']}: " + ", ".join(parts))
    for dyn in comparison.dynamics:
        rows = dyn.rows()
        if rows:
            last = rows[-1]
            text = (f"free decay at zeta = {dyn.zeta:.4g} with {dyn.label}: at period {last['period']} "
                    f"the time error is {last['time_error']:.2e} of a period, the velocity error "
                    f"{last['velocity_error']:.2e}")
            if dyn.fem is not None:
                text += f"; the FE transient differs by {last['time_error_fem']:.3g} of a period there"
            lines.append(text)
    lines += [f"not run: {pretty(k)} ({v})" for k, v in comparison.skipped.items()]
    summary.items(lines)
    _description_section(doc, comparison)
    hinges = _hinge_section(doc, comparison)
    _modes_section(doc, comparison)
    if comparison.dynamics:
        _dynamics_sections(doc, comparison)
    _identification_section(doc, comparison)
    _assumptions_section(doc, comparison)
    found = versions_section(doc)
    data = {**comparison.to_json(), "hinges": hinges, "versions": found}
    return doc, data


def write_mechanism_report(comparison, folder: str | Path) -> Path:
    """Write ``report.html``, ``results.json`` and ``figures/`` for ``comparison`` into ``folder``."""
    doc, data = mechanism_document(comparison)
    return doc.write(folder, data)
