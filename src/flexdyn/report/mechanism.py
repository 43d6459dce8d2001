"""The HTML report of one mechanism: every method compared, every assumption stated, the pictures shown.

:func:`mechanism_document` turns a :class:`flexdyn.compare.study.MechanismComparison` into an
:class:`~flexdyn.report.html.HtmlDocument` and the JSON of every result; :func:`write_mechanism_report` writes
both into a folder (``report.html``, ``results.json``, ``figures/``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import figures
from .document import Table
from .html import HtmlDocument, HtmlSection
from .versions import versions

__all__ = ["dynamic_table", "energy_section", "energy_summary", "mechanism_document", "pretty", "static_energy_table",
           "statics_section", "versions_section", "write_mechanism_report"]

_PRETTY = figures.SOURCE_NAMES


def pretty(name: str) -> str:
    """The display name of a source of a comparison (a key of ``flexdyn compare --json``).

    Parameters
    ----------
    name : str
        "prb", "prb_compliance", "fem", "fem_plane_strain", "fem_3d", "measured", or any other key.

    Returns
    -------
    str
        Its name in :data:`flexdyn.report.figures.SOURCE_NAMES`, else the key with spaces for underscores.

    Examples
    --------
    >>> pretty("fem"), pretty("prb_compliance"), pretty("measured_2")
    ('FE plane stress', 'PRB (3-DOF compliance elements)', 'measured 2')
    """
    return _PRETTY.get(name, name.replace("_", " "))


def _description_section(doc: HtmlDocument, comparison) -> None:
    mech = comparison.mechanism
    section = doc.section("The mechanism")
    mat = mech.material
    section.paragraph(f"{mech.name} (from {mech.source}). Material {mat.name}: E = {mat.E / 1e9:.4g} GPa, "
                      f"nu = {mat.nu:g}, rho = {mat.rho:g} kg/m^3; plate thickness b = {mech.thickness * 1e3:.4g} mm.")
    if any(b.outline is not None for b in mech.bodies):
        section.figure(lambda: figures.mechanism_figure(mech), "mechanism",
                       "The mechanism as described: bodies (ground hatched), hinge notches in orange, ports as green "
                       "arrows, actuators as springs to ground along their port's direction, sensors as yellow "
                       "squares.")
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
    table, notes = comparison.hinge_stiffness()
    section = doc.section("Hinge stiffness by every model")
    models = list(dict.fromkeys(m for row in table.values() for m in row))
    if models:
        section.table(["hinge", *[f"{m} (N m/rad)" for m in models]],
                      [[h, *[row.get(m) for m in models]] for h, row in table.items()],
                      caption="Rotational stiffness K = 1 / C(theta_z, M_z) of each hinge", notes=notes)
        section.figure(lambda: figures.hinge_stiffness_figure(table), "hinge-stiffness",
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
    anchor = ("the row's PRB mode (or PRB-compliance mode where the PRB has none)" if table.base == "prb" else
              f"the row's mode of {pretty(table.base)} (the pin model did not run)")
    notes = [f"in brackets: (f - f_ref) / f_ref with f_ref = {pretty(table.reference)}; each cell names the "
             f"mode of that method on the row and its MAC against {anchor}", *table.notes,
             *table.unpaired_lines(pretty)]
    section.table(headers, rows, caption="Undamped natural frequencies of every method, modes paired by shape",
                  notes=notes)
    section.table(["row", *[pretty(name) for name in names]], damping, caption="Damping ratios",
                  notes=["models: the damping of the description (modal ratios); measured: identified, "
                         "± one standard deviation"])
    if comparison.skipped:
        section.items([f"{pretty(k)}: {v}" for k, v in comparison.skipped.items()], "Methods that did not run")
    section.figure(lambda: figures.frequency_figure(table, names={name: pretty(name) for name in names}),
                   "frequencies",
                   "Natural frequencies of every method, mode by mode, with the difference from the reference.")
    source = comparison.prb_reference  # the pin model, or the compliance model when the joints lock as pins
    prb_model, prb_modal = comparison.models.get(source), comparison.modal.get(source)
    if prb_model is not None and prb_model.hinge_model != "lumped" and prb_modal.shapes is not None:
        shown = "PRB" if source == "prb" else pretty(source)
        section.figure(lambda: figures.prb_mode_shape_figure(prb_model, prb_modal), "prb-modes",
                       f"{shown} mode shapes: rigid bodies moved by each mode (exaggerated).")
    fe_model, fe_modal = comparison.models.get("fem"), comparison.modal.get("fem")
    if fe_model is not None and fe_modal is not None and fe_model.dim == 2:
        section.figure(lambda: figures.fem_mode_shape_figure(fe_model, fe_modal), "fem-modes",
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
        section.figure(lambda: figures.velocity_figure(curves, unit=shown, scale=scale,
                                                       title="Free decay at each damping ratio: velocity"),
                       "velocity", "Velocity of the free decay at each damping ratio (the paper's Figure 16).")
        n = min(len(e) for e in errors.values())
        section.figure(lambda: figures.velocity_error_figure(t_common[:n], {k: v[:n] for k, v in errors.items()}),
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
        table_section.blocks.append(dynamic_table(dyn, unit, scale, shown))
    if comparison.dynamics:
        table_section.figure(lambda: figures.period_error_figure(comparison.dynamics), "dynamic-errors",
                             "Errors against the closed form at every period: a flat line at round-off is two "
                             "exact solutions agreeing; a rising line is a phase error (integrator) or a "
                             "frequency difference (another model).")


def _decayed_mode_lines(comparison) -> list[str]:
    """Which PRB mode the free decays release and why, and which FE mode the FE transient does."""
    source, label = comparison.prb_reference, comparison.reference_label
    lines = []
    for dyn in comparison.dynamics:
        if dyn.mode is None:
            continue
        f = float(comparison.modal[source].frequencies[dyn.mode - 1])
        lines.append(f"{label} mode {dyn.mode} ({f:.5g} Hz): {dyn.mode_reason}")
        if dyn.fem_mode_reason:
            lines.append(f"FE transient: {dyn.fem_mode_reason}")
    return list(dict.fromkeys(lines))


def dynamic_table(dyn, unit: str, scale: float, shown: str, name: str = "") -> Table:
    """The velocity peaks of a free-decay comparison, period by period, with their time and velocity errors.

    Parameters
    ----------
    dyn : DynamicComparison
        The comparison (closed form, numerical integration, optionally the FE transient).
    unit : str
        The unit of the velocities in ``dyn`` (m/s, rad/s).
    scale : float
        Factor to the unit shown (1e3 for mm/s).
    shown : str
        The unit shown in the headers.
    name : str
        Names the comparison in the caption (default: its integrator's label).

    Returns
    -------
    Table
    """
    has_fem = dyn.fem is not None
    headers = ["period", "t closed form (s)", "t numerical (s)", *(["t FE (s)"] if has_fem else []),
               f"v closed form ({shown})", f"v numerical ({shown})", *([f"v FE ({shown})"] if has_fem else []),
               "time error / T_d", "velocity error", *(["FE time error / T_d", "FE velocity error"] if has_fem
                                                        else [])]
    rows = []
    for row in dyn.rows():
        rows.append((row["period"], f"{row['time_closed_form']:.8f}", f"{row['time_numerical']:.8f}",
                     *([f"{row['time_fem']:.8f}"] if has_fem else []),
                     row["velocity_closed_form"] * scale, row["velocity_numerical"] * scale,
                     *([row["velocity_fem"] * scale] if has_fem else []),
                     f"{row['time_error']:.3e}", f"{row['velocity_error']:.3e}",
                     *([f"{row['time_error_fem']:.3e}", f"{row['velocity_error_fem']:.3e}"] if has_fem else [])))
    notes = [f"T_d = {dyn.damped_period:.6g} s; {dyn.count} periods in the record",
             f"numerical: {dyn.numerical.method}; drift {dyn.drift('numerical'):.3e} of a period per period"]
    if has_fem:
        method = dyn.fem.method.removeprefix("FE transient: ")
        notes.append(f"FE transient: {method}; drift {dyn.drift('fem'):.3e} of a period per period (a different "
                     "natural frequency, not an integration error); released from the same displacement, its "
                     "peak velocities differ by about the ratio of the frequencies")
    name = name or dyn.label
    return Table(f"zeta = {dyn.zeta:.4g}, {name}: velocity peaks and errors", tuple(headers), tuple(rows),
                 tuple(notes), digits=6)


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
            section.figure(lambda result=result: figures.identification_figure(result), f"identification-{i + 1}",
                           f"Record {i + 1} and the free decay identified from it ({result.method}), residual.")
            _stabilisation_figure(section, comparison, result, i + 1)
        section.items(list(getattr(result, "assumptions", ())) + list(getattr(result, "warnings", ())),
                      f"Assumptions and warnings, record {i + 1}")


def _stabilisation_figure(section: HtmlSection, comparison, result, number: int) -> None:
    """The stabilisation diagram of an identified record beside its fit: are the reported modes stable columns?"""
    diagram = comparison.stabilisation(number - 1)
    section.figure(lambda: diagram.plot(modes=result.modes), f"stabilisation-{number}",
                   f"Stabilisation diagram of record {number}: matrix-pencil poles at model orders "
                   f"{diagram.orders[0]}-{diagram.orders[-1]}, the reported modes dashed ({diagram.criteria}).")


def _assumptions_section(doc: HtmlDocument, comparison) -> None:
    section = doc.section("Every assumption")
    for name, result in comparison.modal.items():
        section.items(result.assumptions, pretty(name))
    dyn_notes = list(dict.fromkeys(a for d in comparison.dynamics for a in d.assumptions))
    section.items(dyn_notes, "Dynamic comparison")
    extra = [a for a in comparison.assumptions if not any(a.startswith(f"{n}: ") for n in comparison.modal)]
    if extra:
        section.items(extra, "Study")


def _percent(x) -> str:
    return "-" if x is None else f"{100 * x:.3g} %"


def _shares_text(shares: dict, minimum: float = 0.005) -> str:
    """``name 61 %, name 13 %`` for the shares above ``minimum``, largest first."""
    shown = sorted(((k, v) for k, v in shares.items() if v >= minimum), key=lambda item: -item[1])
    return ", ".join(f"{k} {_percent(v)}" for k, v in shown) or "-"


def energy_summary(comparison, rows: int = 3) -> list[str]:
    """Summary lines: for the first rows with an FE mode, where its strain energy is, and the warnings.

    Parameters
    ----------
    comparison : MechanismComparison
        The comparison (:func:`flexdyn.compare.study.compare_mechanism`), with its energy study.
    rows : int
        How many rows of the mode table to look at, the lowest first.

    Returns
    -------
    list of str
        Per row with an FE mode: the shares of the strain energy in the hinges, bodies and actuator springs,
        then that mode's warnings; empty without an FE model.
    """
    lines = []
    for entry in comparison.energy_rows()[:rows]:
        energy = entry.get("energy")
        if not energy:
            continue
        hinges, bodies = sum(energy["hinges"].values()), sum(energy["bodies"].values())
        lines.append(f"row {entry['mode']}, FE mode {energy['fem_mode']}: strain energy in the hinges "
                     f"{_percent(hinges)}, the bodies {_percent(bodies)}, the actuator springs "
                     f"{_percent(sum(energy['springs'].values()))}")
        lines += energy["warnings"]
    return lines


def energy_section(doc: HtmlDocument, comparison) -> None:
    """Where each mode stores its energy in the FE model and in the PRB model on the same row, and what it says.

    A section "Where the energy is" with one row per mode: the FE strain energy in hinges, bodies and springs,
    how each hinge deforms (bending, axial, shear), the FE kinetic energy in lumped masses and the PRB mode's
    strain energy on the same row; then what the shares say about the PRB premises (rigid links, hinges that
    only turn). Nothing is added without an FE model.

    Parameters
    ----------
    doc : HtmlDocument
        The report the section is added to.
    comparison : MechanismComparison
        The comparison, with its energy study (``details["energy"]``).
    """
    rules = comparison.energy_thresholds
    rows = [entry for entry in comparison.energy_rows() if entry.get("energy")]
    if not rows:
        return
    source = comparison.prb_reference  # the pin model, or the compliance model when the joints lock as pins
    section = doc.section("Where the energy is: why PRB and FE differ")
    which = "the PRB mode" if source == "prb" else f"the mode of {pretty(source)} (the pin model did not run)"
    section.paragraph(
        "For every FE mode, the share of its strain energy in each hinge zone (the neck and its two short end "
        "strips), each body and each actuator spring, and the share of its kinetic energy in the lumped masses; "
        f"beside it, the same shares of {which} on the same row (paired by shape). The PRB model assumes "
        f"rigid links: when the bodies hold more than {100 * rules['body']:g} % of the FE strain energy, that "
        "premise fails. A revolute PRB hinge only turns: a hinge holding more than "
        f"{100 * rules['hinge']:g} % of the strain energy with less than {100 * rules['bending']:g} % of its own in "
        "bending works axially or in shear, which the pin model does not have.")
    table = []
    for entry in rows:
        e = entry["energy"]
        prb = e.get(source)
        fe_f = entry[e["source"]]["frequency"]
        prb_f = entry[source]["frequency"] if isinstance(entry.get(source), dict) else None
        kinds = "; ".join(f"{h}: bending {_percent(k['bending'])}, axial {_percent(k['axial'])}, shear "
                          f"{_percent(k['shear'])}" for h, k in e["hinge_kinds"].items()
                          if e["hinges"].get(h, 0) >= 0.01)
        table.append([entry["mode"], f"{fe_f:.5g}" + (f" / {prb_f:.5g}" if prb_f is not None else " / -"),
                      _shares_text(e["hinges"]), _shares_text(e["bodies"]) if e["bodies"] else "-",
                      _shares_text(e["springs"]) or "-", kinds or "-", _shares_text(e["masses"]),
                      "-" if prb is None else _shares_text({**prb["hinges"], **prb["springs"]})])
    section.table(["row", "FE / PRB (Hz)", "FE strain: hinges", "FE strain: bodies", "FE strain: springs",
                   "FE hinge deformation", "FE kinetic: lumped masses", "PRB strain (same row)"], table,
                  caption=f"Energy shares of every mode ({pretty(rows[0]['energy']['source'])} and PRB)",
                  notes=["shares below 0.5 % are not listed; strain shares (hinges, bodies, springs) sum to 1",
                         "hinge deformation: the hinge's strain energy split into bending (linear part of the "
                         "axial stress across each slice of the neck), axial (its mean), shear and the rest "
                         "(flexdyn.fem.energy)"])
    warnings = [w for entry in rows for w in entry["energy"]["warnings"]]
    section.items(warnings or ["no mode breaks the PRB premises by these rules"], "What the shares say")


def _frf_figure(frf: dict):
    """|H| and phase of the receptance from the input to the output of every model, overlaid."""
    fig = figures.new_figure((7.5, 5))
    mag, phase = fig.subplots(2, 1, sharex=True)
    for name, response in frf["responses"].items():
        h = np.asarray(response.H[(frf["input"], frf["output"])])
        mag.loglog(frf["f"], np.abs(h) * 1e6, lw=0.9, label=pretty(name))
        phase.semilogx(frf["f"], np.degrees(np.angle(h)), lw=0.9)
    mag.set_ylabel("|H| (um/N)")
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency (Hz)")
    for ax in (mag, phase):
        ax.grid(alpha=0.3, which="both")
    mag.set_title(f"Receptance from {frf['input']} to {frf['output']}", fontsize=9)
    handles, _ = mag.get_legend_handles_labels()
    fig.legend(handles=handles, fontsize=7, loc="outside lower center", ncols=min(len(handles), 3), frameon=False)
    return fig


def static_energy_table(section, energy: dict) -> None:
    """Where the FE strain energy of each port's load case is, and what it says about the rigid links.

    One row per port (a force there, every other port free, as the port stiffness): the shares of the FE strain
    energy in the hinges (and how each deforms), the bodies and the actuator springs; then the warnings of
    :func:`flexdyn.compare.energy.static_energy_warnings`. Nothing is added without the FE statics.

    Parameters
    ----------
    section : HtmlSection
        The report section the table is added to (:meth:`HtmlDocument.section`).
    energy : dict
        ``statics_study(...)["energy"]`` (:func:`flexdyn.compare.energy.static_energy_study`).
    """
    if not energy:
        return
    rows = []
    for port, e in energy.items():
        kinds = "; ".join(f"{h}: bending {_percent(k['bending'])}, axial {_percent(k['axial'])}, shear "
                          f"{_percent(k['shear'])}" for h, k in e["hinge_kinds"].items()
                          if e["hinges"].get(h, 0) >= 0.01)
        near = sum((e.get("near_forces") or {}).values())
        rows.append([port, _shares_text(e["hinges"]), kinds or "-", _shares_text(e["bodies"]) if e["bodies"] else "-",
                     _percent(near) if near >= 0.005 else "-",
                     _shares_text(e["springs"]) if e["springs"] else "-", e["strain_energy"]])
    threshold = next(iter(energy.values()))["body_threshold"]
    section.table(["force at", "FE strain: hinges", "FE hinge deformation", "FE strain: bodies",
                   "bodies next to point forces", "FE strain: springs", "work F u / 2 (J)"], rows,
                  caption="Where the FE strain energy of each port's load case is (plane stress)",
                  notes=["shares below 0.5 % are not listed; strain shares (hinges, bodies, springs) sum to 1",
                         f"the PRB model's links are rigid: when the bodies hold more than {100 * threshold:g} % of "
                         "the strain energy, their bending adds compliance the PRB stiffness leaves out",
                         "next to point forces: within a quarter of the body's smaller extent of the node the port's "
                         "force or an actuator spring acts on, where the FE's concentrated force has a local field "
                         "of its own (flexdyn.fem.energy.energy_near)"])
    warnings = [w for e in energy.values() for w in e["warnings"]]
    section.items(warnings or ["no load case breaks the PRB premises by these rules"],
                  "What the shares say about the statics")


def statics_section(doc: HtmlDocument, comparison) -> dict:
    """Amplification, port stiffness and stroke of every model, the neck stresses, and the FRF at the output.

    The neck stresses are the FE von Mises and principal maxima in each notch beside the closed form from the
    FE section forces, and the PRB bending stress. Nothing is added when no model has a port.

    Parameters
    ----------
    doc : HtmlDocument
        The report the section is added to.
    comparison : MechanismComparison
        The comparison, with its statics (``details["statics"]``, :func:`flexdyn.compare.statics.statics_study`).

    Returns
    -------
    dict
        The frequency response as JSON: ``input``, ``output``, ``f`` (Hz) and ``magnitude`` (name -> |H|,
        m/N); empty without statics or a port pair.
    """
    study = comparison.details.get("statics") or {}
    if not study.get("sources"):
        return {}
    section = doc.section("Statics and the frequency response at the output")
    load = study["load"]
    names = list(study["sources"])
    section.paragraph("; ".join(study["assumptions"]) + ".")
    ports = list(dict.fromkeys(p for src in study["sources"].values() for p in src["port_stiffness"]))
    section.table(["quantity", *[pretty(n) for n in names]],
                  [*[[f"stiffness at {p} (N/m)", *[study["sources"][n]["port_stiffness"].get(p) for n in names]]
                     for p in ports],
                   *[[f"amplification {key}", *[study["sources"][n]["amplification"].get(key) for n in names]]
                     for key in dict.fromkeys(k for src in study["sources"].values() for k in src["amplification"])
                     if key.startswith(f"{load['port']} ->")],
                   *[[f"stroke at {p} (um)", *[(study["sources"][n]["stroke"].get(p, np.nan) * 1e6) for n in names]]
                     for p in ports]],
                  caption=f"Port stiffness (every other port free), amplification for a force at {load['port']}, "
                          f"stroke at safety factor {load.get('safety_factor', '-')}")
    static_energy_table(section, study.get("energy") or {})
    neck = study.get("neck", {})
    hinges = list(dict.fromkeys([*neck, *(h for src in study["sources"].values() for h in src["hinge_stresses"])]))
    if hinges:
        rows = []
        largest = max([v for src in study["sources"].values() for v in src["hinge_stresses"].values()] or [0.0])
        for h in hinges:
            fe = neck.get(h, {})
            prb = [study["sources"][n]["hinge_stresses"].get(h, np.nan) for n in names if n != "fem"]
            peaks = [fe.get("von_mises", np.nan) / 1e6, fe.get("principal", np.nan) / 1e6]
            if fe.get("singular"):  # a number that grows with the mesh is not shown as a plain number
                peaks = [f"{v:.4g} (sharp corner: singular)" for v in peaks]
            rows.append([h, *[0.0 if abs(v) < 1e-9 * largest else v / 1e6 for v in prb],  # round-off shown as 0
                         *peaks,
                         fe.get("closed_form", np.nan) / 1e6, fe.get("kt"), fe.get("moment"), fe.get("axial")])
        section.table(["hinge", *[f"{pretty(n)} (MPa)" for n in names if n != "fem"], "FE von Mises (MPa)",
                       "FE principal (MPa)", "closed form from FE forces (MPa)", "K_t", "FE moment (N m)",
                       "FE axial force (N)"], rows,
                      caption=f"Peak stress in every neck for {load.get('force', 1):g} N at {load['port']}",
                      notes=["FE: the largest stress over the notch, at the elements' nodes; closed form: K_t 6 |M| / "
                             "(b t^2) + |N| / (b t) with the FE section forces at the thinnest section (the "
                             "axial part without a concentration factor)",
                             "sharp corner: where a leaf meets a body the elastic stress is singular, so the FE "
                             "peak grows with every mesh refinement; the FE stroke then uses the closed form",
                             "PRB: the largest stress along the hinge from its moment, shear and axial force at "
                             "the neck centre (revolute model: K theta and the joint force from the bodies' "
                             "equilibrium; compliance model: the element's end forces)"])
    frf = comparison.output_frf()
    if not frf:
        return {}
    section.figure(lambda: _frf_figure(frf), "frf", f"Receptance from {frf['input']} to {frf['output']}: PRB models by "
                   "direct solution with their damping, FE by modal superposition of its computed modes.")
    return {"input": frf["input"], "output": frf["output"], "f": frf["f"].tolist(),
            "magnitude": {n: np.abs(r.H[(frf["input"], frf["output"])]).tolist() for n, r in frf["responses"].items()}}


def versions_section(doc: HtmlDocument, found: dict | None = None) -> dict:
    """A section "Versions": flexdyn and its dependencies as installed.

    Parameters
    ----------
    doc : HtmlDocument
        The report the section is added to.
    found : dict of str to str, optional
        The versions to show; default :func:`flexdyn.report.versions.versions`.

    Returns
    -------
    dict of str to str
        The versions shown (for the JSON beside the report).
    """
    found = found or versions()
    section = doc.section("Versions")
    section.table(["package", "version"], [[k, v] for k, v in found.items()],
                  caption="flexdyn and its dependencies")
    return found


def mechanism_document(comparison, progress=None, png: bool = False) -> tuple[HtmlDocument, dict]:
    """The report of a :class:`~flexdyn.compare.study.MechanismComparison` and its JSON data.

    The sections: a summary, the mechanism (drawing, bodies, hinges, ports), hinge stiffness by every model,
    natural frequencies and mode shapes, energy shares, statics and the frequency response, the damped free
    responses and their comparison period by period, the identification from measurement, every assumption
    and the versions.

    Parameters
    ----------
    comparison : MechanismComparison
        From :func:`flexdyn.compare.study.compare_mechanism`.
    progress : callable, optional
        ``progress(stage)`` before each figure is drawn ("figure NAME").
    png : bool
        Also draw every figure as PNG (the page embeds the SVG).

    Returns
    -------
    document : HtmlDocument
        The report, its figures drawn.
    data : dict
        ``comparison.to_json()`` (the JSON of ``flexdyn compare``) with ``hinges`` (stiffness table, N m/rad),
        ``versions`` and ``frf``.
    """
    mech = comparison.mechanism
    doc = HtmlDocument(f"flexdyn report: {mech.name}",
                       f"Comparison of methods from {mech.source}: PRB, FE, time integration and measurement.",
                       progress=progress, png=png)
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
    if comparison.prb_reference != "prb":
        lines.append(f"reference PRB model: {pretty(comparison.prb_reference)} (output channel, released mode, free "
                     "decays, energy shares and statics), the pin model not running")
    lines += energy_summary(comparison)
    summary.items(lines)
    _description_section(doc, comparison)
    hinges = _hinge_section(doc, comparison)
    _modes_section(doc, comparison)
    energy_section(doc, comparison)
    frf = statics_section(doc, comparison)
    if comparison.dynamics:
        _dynamics_sections(doc, comparison)
    _identification_section(doc, comparison)
    _assumptions_section(doc, comparison)
    found = versions_section(doc)
    data = {**comparison.to_json(), "hinges": hinges, "versions": found, "frf": frf}
    return doc, data


def write_mechanism_report(comparison, folder: str | Path, progress=None, png: bool = False) -> Path:
    """Write ``report.html``, ``results.json`` and ``figures/`` for ``comparison`` into ``folder``.

    Parameters
    ----------
    comparison : MechanismComparison
        From :func:`flexdyn.compare.study.compare_mechanism`.
    folder : str or Path
        Where to write (created if needed; files of the same names are replaced). For all-or-nothing output,
        write into :func:`flexdyn.outputs.output_folder`'s staging folder.
    progress : callable, optional
        ``progress(stage)`` before each figure is drawn ("figure NAME") and before the files are written.
    png : bool
        Also write every figure as ``figures/NAME.png`` (the SVG is always written, and embedded in the page).

    Returns
    -------
    Path
        The ``report.html`` written.
    """
    doc, data = mechanism_document(comparison, progress, png=png)
    if progress is not None:
        progress("report.html, results.json and figures/")
    return doc.write(folder, data)
