"""The whole study of the seed paper, as one HTML report: what ``flexdyn paper`` writes.

:func:`paper_study` assembles

1. the lumped-level reproduction with its errata (:func:`flexdyn.paper.reproduce`: hinge stiffness, K_eq,
   omega_n, the accelerometer's added inertia, Table 5 recomputed, the responses);
2. the fully drawn 1:3 lever (example ``lever-1-3``) with the paper's hinges through the PRB model (both hinge
   models) and FE (plane stress and strain): its frequency, and the accelerometer mass at the output that turns
   it into the paper's measured 39.4 Hz, checked by rebuilding both models with that mass;
3. the emulated experiment: synthetic accelerometer decays at zeta_1 and zeta_2 identified back with the paper's
   single-period log decrement and with flexdyn's estimator (NLS, CRLB uncertainties);
4. the dynamic comparison next to the paper's Table 5: the lumped model loaded to 39.4 Hz (closed form, a tight
   DOP853 integration, and a coarse fixed-step Newmark integration whose phase error grows) and the loaded lever
   (PRB closed form, DOP853, FE transient);
5. the paper's figures redone: velocity at zeta_1 and zeta_2, and the percent error against time.

Examples
--------
>>> import tempfile
>>> study = paper_study(tempfile.mkdtemp())          # doctest: +SKIP
>>> study.html.name                                   # doctest: +SKIP
'report.html'
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import figures
from .html import HtmlDocument
from .mechanism import _dynamic_table, hinge_stiffness_table, pretty, versions_section

__all__ = ["LEVER_EXAMPLE", "PERIODS", "PaperStudy", "paper_study"]

LEVER_EXAMPLE = "lever-1-3"
#: Table 5's columns (periods 1, 10, "32"), the 39th peak where its last column really is, and the last one.
PERIODS = (1, 10, 32, 39, "last")
#: The paper's records last about 2 s ("in 2 seconds the mechanism vibrated nearly 78 periods").
DURATION = 2.0
#: A coarse fixed step, 25 per period at 39.4 Hz: the kind of step a rigid-dynamics solver may take.
COARSE_STEP = 1e-3
#: FE mesh density for the study (elements across the thinnest section of each neck).
ELEMENTS_ACROSS_NECK = 3


@dataclass(frozen=True, eq=False)
class PaperStudy:
    """Everything the paper study computed, the report it wrote and a terminal summary.

    Attributes
    ----------
    paper : flexdyn.paper.PaperReport
        The lumped-level reproduction.
    lever, loaded : MechanismComparison
        The drawn lever without sensor, and with the accelerometer mass that gives 39.4 Hz.
    accelerometer : dict
        The mass, its arm, and the frequencies with it (PRB and FE).
    lumped_dynamics : tuple of DynamicComparison
        The lumped model loaded to 39.4 Hz: DOP853 and coarse Newmark at zeta_2 and zeta_1.
    experiment : list of dict
        The emulated test per state: truth and each estimator's result.
    html : Path or None
    data : dict
        The JSON written as ``results.json``.
    seconds : float
        Wall time of the study.
    """

    paper: Any
    lever: Any
    loaded: Any
    accelerometer: dict
    lumped_dynamics: tuple
    experiment: list
    html: Path | None = None
    data: dict = field(default_factory=dict)
    seconds: float = 0.0

    def summary(self) -> list[str]:
        """The findings in a few lines, for the terminal."""
        lines = []
        lumped = self.paper["lumped"].data if _has(self.paper, "lumped") else {}
        if lumped:
            lines.append(f"lumped model: K_eq = {lumped.get('K_eq', float('nan')):.5g} N m/rad, "
                         f"f_n = {lumped.get('f_n', float('nan')):.4g} Hz (the paper's 247.17 rad/s is the "
                         "accelerometer-loaded frequency)")
        rows = self.lever.modes.rows()[0]
        lines.append("lever 1:3, mode 1: " + ", ".join(f"{pretty(k)} {v['frequency']:.5g} Hz"
                                                       for k, v in rows.items() if isinstance(v, dict)))
        acc = self.accelerometer
        lines.append(f"accelerometer mass for {acc['target_frequency']:g} Hz at the output: "
                     f"{acc['mass'] * 1e3:.4g} g (PRB {acc['frequency_prb']:.4g} Hz, FE "
                     f"{acc.get('frequency_fem', float('nan')):.4g} Hz with it)")
        for state in self.experiment:
            parts = [f"{m['method']} {m['damping_ratio']:.5f} ± {m['damping_ratio_std']:.1g} "
                     f"({100 * m['relative_error']:+.1f} %)" for m in state["methods"]]
            lines.append(f"emulated test, zeta = {state['zeta']:g}: " + "; ".join(parts))
        for dyn in self.lumped_dynamics:
            last = dyn.rows()[-1]
            lines.append(f"Table 5 redone, zeta {dyn.zeta:g}, {dyn.label}: time error "
                         f"at period {last['period']} = {last['time_error']:.2e} of a period")
        for dyn in self.loaded.dynamics:
            if dyn.fem is not None:
                last = dyn.rows()[-1]
                lines.append(f"loaded lever, zeta {dyn.zeta:g}: FE vs PRB drift {dyn.drift('fem'):.3g} of a period "
                             f"per period (a frequency difference of the models), {last['time_error_fem']:.3g} at "
                             f"period {last['period']}")
        return lines


def _has(report, key: str) -> bool:
    try:
        report[key]
    except KeyError:
        return False
    return True


def _lumped_dynamics(paper, zetas, say) -> tuple:
    """The paper's lumped model loaded to 39.4 Hz, released as Table 5's systems: exact vs integrators."""
    from ..compare import Integrator, compare_free_decay

    accelerometer = paper["accelerometer"].result
    table5 = paper["table5"].result
    omega = float(accelerometer.omega_loaded)
    found = []
    for zeta in zetas:
        say(f"lumped free decay zeta = {zeta:g}")
        system = next(s for s in table5.systems if s.omega_n == omega and s.zeta == zeta)
        M, K, C = [[1.0]], [[omega**2]], [[2 * zeta * omega]]
        for integrator in (Integrator(), Integrator("newmark", step=COARSE_STEP)):
            found.append(compare_free_decay(
                M, C, K, [system.x0], [system.v0], [1.0], DURATION, integrator, periods=PERIODS,
                assumptions=(f"lumped model loaded by the accelerometer: f_n = {omega / 2 / np.pi:.4g} Hz "
                             f"(J_eff = {accelerometer.J_ratio:.3f} J_eq)",
                             f"output y released as Table 5's systems: y(0) = {system.x0 * 1e3:.5f} mm, "
                             f"y'(0) = {system.v0 * 1e3:.5f} mm/s (first velocity peak 44.79 mm/s)",
                             f"duration {DURATION:g} s")))
    return tuple(found)


def _accelerometer_mass(comparison, target: float) -> tuple[float, float, Any]:
    """The point mass at the output that brings the PRB model's first mode to ``target`` Hz, and its arm."""
    from .. import vibration
    from ..mechanism import Sensor

    model = comparison.models["prb"]
    mech = comparison.mechanism
    shape = np.asarray(comparison.modal["prb"].shapes)[:, 0]
    port = mech.port(comparison.output)
    # generalised mass of a point mass at the port per unit modal coordinate: |displacement of the point|^2
    # (for the 1:3 lever the output point moves along y only, so this is m r^2 with r the port's arm)
    row = np.asarray(model.ports[comparison.output], dtype=float)
    arm = float(abs(row @ shape))
    f0 = float(comparison.modal["prb"].frequencies[0])
    mass = float(vibration.added_mass_for_frequency(1.0, f0, target, arm))  # shapes are mass-normalised: J = 1
    loaded = dataclasses.replace(mech, name=f"{mech.name} with a {mass * 1e3:.4g} g accelerometer",
                                 sensors=(Sensor("accelerometer", port.name, mass),))
    return mass, arm, loaded


def _experiment(seed: int, say) -> tuple[list, list]:
    from ..identify import synthetic

    states, results = [], []
    for state in ("before", "after"):
        say(f"emulated test ({state})")
        record = synthetic.paper_record(state, seed=seed)
        comparison = synthetic.paper_vs_ours(record, methods=("logdec-paper", "nls"), seed=seed)
        truth = record.truth[0]
        states.append({"state": state, "zeta": truth.damping_ratio, "frequency": truth.frequency,
                       "noise_std": record.noise_std, "fs": record.fs, "duration": record.duration,
                       "methods": comparison.rows(),
                       "assumptions": list(record.assumptions) + list(comparison.results["nls"].assumptions)})
        results.append(comparison)
    return states, results


def _paper_sections(doc: HtmlDocument, paper) -> None:
    for section in paper.sections:
        html_section = doc.section(f"Lumped level: {section.title}")
        if section.summary:
            html_section.items(section.summary)
        for table in section.tables:
            html_section.table(table.columns, table.rows, caption=table.title, notes=table.notes)
        for spec in section.figures:
            html_section.figure(spec.draw(), f"paper-{spec.name}", spec.caption)
        if section.assumptions:
            html_section.items(section.assumptions, "Assumptions")


def _lever_section(doc: HtmlDocument, lever, loaded, accelerometer) -> None:
    section = doc.section("The fully drawn 1:3 lever with the paper's hinges")
    mech = lever.mechanism
    section.paragraph(f"The paper gives no drawing, so flexdyn ships one: example '{LEVER_EXAMPLE}' ({mech.name}),"
                      " four circular hinges R = 4.7 mm, t = 0.6 mm in a 10 mm AISI 1045 plate, output / input = 3."
                      " It is computed end to end by the PRB model (revolute + torsional spring, and 3-DOF "
                      "compliance elements) and by FE (plane stress and plane strain).")
    section.figure(figures.mechanism_figure(mech), "lever", "The drawn lever: bodies, hinge notches, ports.")
    table, notes = hinge_stiffness_table(mech, lever.models.get("prb"))
    models = list(dict.fromkeys(m for row in table.values() for m in row))
    section.table(["hinge", *[f"{m} (N m/rad)" for m in models]],
                  [[h, *[row.get(m) for m in models]] for h, row in table.items()],
                  caption="Hinge stiffness by every model", notes=notes)
    _modes_table(section, lever, "Natural frequencies of the bare lever (no sensor)")
    prb_model, prb_modal = lever.models.get("prb"), lever.modal.get("prb")
    if prb_model is not None and prb_modal.shapes is not None:
        section.figure(figures.prb_mode_shape_figure(prb_model, prb_modal, modes=1), "lever-prb-mode",
                       "PRB mode 1 of the lever.")
    fe_model, fe_modal = lever.models.get("fem"), lever.modal.get("fem")
    if fe_model is not None and fe_modal is not None:
        section.figure(figures.fem_mode_shape_figure(fe_model, fe_modal, modes=3), "lever-fem-modes",
                       "FE modes of the lever (plane stress).")
    acc = accelerometer
    section.paragraph(
        f"Accelerometer: a point mass at the output port '{lever.output}' lowers mode 1 to the paper's measured "
        f"{acc['target_frequency']:g} Hz when it weighs {acc['mass'] * 1e3:.4g} g (PRB, modal arm "
        f"{acc['arm']:.4g} m per unit modal coordinate). Rebuilt with that mass, the PRB model gives "
        f"{acc['frequency_prb']:.5g} Hz and the FE model {acc.get('frequency_fem', float('nan')):.5g} Hz; a "
        f"typical 5 g accelerometer would give {acc['frequency_5g']:.4g} Hz (PRB).")
    _modes_table(section, loaded, f"Natural frequencies with the {acc['mass'] * 1e3:.4g} g accelerometer")


def _modes_table(section, comparison, caption: str) -> None:
    table = comparison.modes
    names = list(table.sources)
    rows = []
    for entry in table.rows():
        row = [entry["mode"]]
        for name in names:
            item = entry.get(name)
            row.append(None if item is None else
                       f"{item['frequency']:.5g} ({100 * item['relative_difference']:+.2f} %)"
                       if name != table.reference and item["relative_difference"] is not None
                       else f"{item['frequency']:.5g}")
        rows.append(row)
    section.table(["mode", *[f"{pretty(n)} (Hz)" for n in names]], rows, caption=caption,
                  notes=[f"differences against {pretty(table.reference)}"] +
                        [f"{pretty(k)} not run: {v}" for k, v in comparison.skipped.items()])


def _experiment_section(doc: HtmlDocument, states, comparisons) -> None:
    section = doc.section("The emulated experiment: identification with uncertainties")
    first = states[0]
    section.paragraph(
        f"The paper's test emulated: a piezo pulse, an accelerometer record at {first['fs']:g} Hz for "
        f"{first['duration']:g} s of a {first['frequency']:g} Hz mode at zeta_1 (bare hinges) and zeta_2 "
        "(damping material), with a weak 180 Hz mode, an offset and white noise of 5 % of the peak. Each record "
        "is identified with the paper's single-period log decrement (Eq. 13-14) and with flexdyn's estimator "
        "(variable-projection least squares, uncertainty from the Cramer-Rao bound).")
    rows = []
    for state in states:
        for m in state["methods"]:
            rows.append([state["state"], state["zeta"], m["method"], m["frequency"],
                         f"{m['damping_ratio']:.5f} ± {m['damping_ratio_std']:.2g}",
                         f"{100 * m['relative_error']:+.2f} %",
                         m["uncertainty"]])
    section.table(["state", "true zeta", "method", "damped frequency (Hz)", "zeta ± 1 std", "error", "uncertainty"],
                  rows, caption="Damping identified back from the synthetic decays")
    for state, comparison in zip(states, comparisons, strict=True):
        result = comparison.results["nls"]
        section.figure(figures.identification_figure(result), f"experiment-{state['state']}",
                       f"Synthetic record ({state['state']}, zeta = {state['zeta']:g}) and the identified decay.")
    section.items(list(dict.fromkeys(a for s in states for a in s["assumptions"])), "Assumptions")


def _table5_section(doc: HtmlDocument, paper, lumped_dynamics, loaded) -> None:
    from ..paper import TABLE5

    section = doc.section("Dynamic comparison next to the paper's Table 5")
    section.paragraph(
        "Table 5 as printed, then flexdyn's comparison of the same kind. The k-th velocity peak is located where "
        "the acceleration crosses zero (analytically for the closed form, by root finding on the dense output "
        "of an integrator). The exact solution and a tight integration agree to round-off at every period; a "
        "coarse fixed-step integrator has a phase error that grows period after period; and two models with "
        "different natural frequencies (PRB and FE) drift apart by their frequency ratio: that, not an "
        "'accumulative error', is what the paper's growing time error is.")
    columns = (1, 10, 32, 39)
    lever_by_zeta = {d.zeta: d for d in loaded.dynamics}
    by_zeta: dict[float, list] = {}
    for dyn in lumped_dynamics:
        by_zeta.setdefault(dyn.zeta, []).append(dyn)
    for zeta, dyns in by_zeta.items():
        rows = [["paper: time, ANSYS (s)", *TABLE5["time_ansys"], "(under 32)"],
                ["paper: time, analytical (s)", *TABLE5["time_am"], "(under 32)"],
                ["paper: velocity, ANSYS (mm/s)", *(f"{1e3 * v:.4g}" for v in TABLE5["velocity_ansys"]), "(under 32)"],
                ["paper: velocity, analytical (mm/s)", *(f"{1e3 * v:.4g}" for v in TABLE5["velocity_am"]),
                 "(under 32)"],
                ["paper: time error / T_d", *(f"{p / 100:.4f}" for p in TABLE5["time_error_percent"]), "–"],
                ["paper: velocity error", *(f"{p / 100:.4f}" for p in TABLE5["velocity_error_percent"]), "–"]]
        reference = {r["period"]: r for r in dyns[0].rows()}
        rows.append(["flexdyn closed form: time (s)", *(_cell(reference, k, "time_closed_form") for k in columns)])
        rows.append(["flexdyn closed form: velocity (mm/s)",
                     *(None if k not in reference else f"{1e3 * reference[k]['velocity_closed_form']:.4f}"
                       for k in columns)])
        for dyn in dyns:
            found = {r["period"]: r for r in dyn.rows()}
            rows.append([f"{dyn.label}: time error / T_d", *(_cell(found, k, "time_error", "e") for k in columns)])
            rows.append([f"{dyn.label}: velocity error", *(_cell(found, k, "velocity_error", "e") for k in columns)])
        lever = next((d for z, d in lever_by_zeta.items() if abs(z - zeta) < 1e-9 * zeta), None)
        if lever is not None and lever.fem is not None:
            found = {r["period"]: r for r in lever.rows()}
            rows.append(["loaded lever, FE transient vs PRB: time error / T_d",
                         *(_cell(found, k, "time_error_fem", "e") for k in columns)])
            rows.append(["loaded lever, FE transient vs PRB: velocity error",
                         *(_cell(found, k, "velocity_error_fem", "e") for k in columns)])
        section.table(["", "period 1", "period 10", "period 32", "period 39"], rows,
                      caption=f"Table 5 next to flexdyn, zeta = {zeta:g}, lumped model loaded to 39.4 Hz",
                      notes=["the paper's last column is labelled 32 but its times are those of peak 39; its "
                             "errors are percentages in the paper, fractions here",
                             "errors are signed: (other - closed form) / T_d and (other - closed form) / |closed "
                             "form|"], digits=7)
    unit = lumped_dynamics[0].velocity_unit if lumped_dynamics else "m/s"
    for dyn in lumped_dynamics:
        _dynamic_table(section, dyn, unit, 1e3, "mm/s", "lumped model loaded to 39.4 Hz, " + dyn.label)
    for dyn in loaded.dynamics:
        _dynamic_table(section, dyn, dyn.velocity_unit, 1e3, "mm/s",
                       f"drawn lever with the accelerometer, PRB: {dyn.label}; FE transient")
    section.figure(figures.period_error_figure(list(lumped_dynamics) + list(loaded.dynamics),
                                               prefixes=["lumped"] * len(lumped_dynamics)
                                               + ["lever"] * len(loaded.dynamics)), "table5-errors",
                   "Time and velocity errors at every period: flat at round-off for a tight integration, rising "
                   "linearly for a coarse step and for the FE model's different frequency.")


def _cell(rows, period, key, style="f"):
    if period not in rows:
        return None
    value = rows[period][key]
    return f"{value:.3e}" if style == "e" else f"{value:.6f}"


def _figures_section(doc: HtmlDocument, lumped_dynamics, loaded) -> None:
    section = doc.section("The paper's figures redone")
    curves, integration, models = {}, {}, {}
    t = np.linspace(0.0, DURATION, 4000)
    for dyn in lumped_dynamics:
        responses = dyn.details["responses"]
        first = abs(dyn.closed_form.velocities[0])
        key = f"zeta = {dyn.zeta:g}"
        if key not in curves:
            curves[key] = (t, responses["closed_form"].velocity(t))
        integration[f"{key}, {dyn.label}"] = \
            (responses["numerical"].velocity(t) - responses["closed_form"].velocity(t)) / first
    for dyn in loaded.dynamics:
        responses = dyn.details["responses"]
        if responses.get("fem") is not None:
            first = abs(dyn.closed_form.velocities[0])
            models[f"zeta = {dyn.zeta:g}: FE transient vs PRB closed form"] = \
                (responses["fem"].velocity(t) - responses["closed_form"].velocity(t)) / first
    section.figure(figures.velocity_figure(curves, title="Free vibration at zeta_1 and zeta_2 (the paper's Fig. 16)"),
                   "fig16-velocity", "Velocity of the output at zeta_1 and zeta_2, lumped model at 39.4 Hz.")
    section.figure(figures.velocity_error_figure(t, integration, title="Integrators against the exact solution "
                                                                       "(the paper's Fig. 15, done right)"),
                   "fig15-integrators", "The paper's Fig. 15 redone: velocity difference against the exact solution "
                                        "of the same model, in "
                                        "percent of the first peak: the tight integration is flat at zero, the "
                                        "coarse fixed step's phase error grows.")
    if models:
        section.figure(figures.velocity_error_figure(t, models, title="Two models: loaded lever, FE against PRB"),
                       "fig15-models", "Velocity difference between the FE transient and the PRB closed form of "
                                       "the loaded lever: their natural frequencies differ, so they drift apart "
                                       "and back as the phases slip; this is the paper's growing 'time error'.")


def paper_study(out_dir: str | Path | None = "paper-report", *, seed: int = 0, progress=None) -> PaperStudy:
    """Run the whole study of the paper and write its HTML report and JSON into ``out_dir``.

    Parameters
    ----------
    out_dir : path or None
        Folder for ``report.html``, ``results.json`` and ``figures/``, and for the lumped reproduction's own
        files (``fig16_velocity``, ``displacement``, ``acceleration`` as PNG and SVG, ``report.md``,
        ``paper.json``), written completely or not at all; None computes without writing.
    seed : int
        Seed of the emulated experiment's noise.
    progress : callable, optional
        ``progress(stage)`` before each stage.

    Returns
    -------
    PaperStudy
    """
    from .. import paper as paper_module
    from ..compare import Integrator
    from ..compare.study import compare_mechanism
    from ..mechanism import Sensor, load_example
    from ..outputs import output_folder

    start = time.perf_counter()
    say = progress or (lambda stage: None)
    say("lumped reproduction")
    paper = paper_module.reproduce()
    zetas = (paper_module.INPUTS["zeta_2"].value, paper_module.INPUTS["zeta_1"].value)
    target = float(paper_module.INPUTS["f_d_measured"].value)
    lumped_dynamics = _lumped_dynamics(paper, zetas, say)

    say("lever 1:3: PRB and FE")
    mech = load_example(LEVER_EXAMPLE)
    lever = compare_mechanism(mech, fem_options={"elements_across_neck": ELEMENTS_ACROSS_NECK}, zetas=[],
                              modes=3, progress=say)
    mass, arm, loaded_mech = _accelerometer_mass(lever, target)
    five_gram = dataclasses.replace(mech, sensors=(Sensor("accelerometer", lever.output, 5e-3),))
    from .. import prb

    f_5g = float(prb.modal(prb.build(five_gram)).frequencies[0])
    first_peak = float(paper_module.TABLE5["velocity_am"][0])
    say("loaded lever: PRB, FE and free decays")
    loaded = compare_mechanism(loaded_mech, fem_mesh=lever.models.get("fem_mesh"), fem_idealizations=("fem",),
                               zetas=list(zetas), integrators=(Integrator(),), duration=DURATION,
                               amplitude=first_peak / (2 * np.pi * target), periods=PERIODS, modes=3, progress=say)
    accelerometer = {"target_frequency": target, "mass": mass, "arm": arm, "port": lever.output,
                     "frequency_prb": float(loaded.modal["prb"].frequencies[0]),
                     "frequency_5g": f_5g}
    if "fem" in loaded.modal:
        accelerometer["frequency_fem"] = float(loaded.modal["fem"].frequencies[0])
    states, identification = _experiment(seed, say)

    say("figures and HTML")
    doc = HtmlDocument("flexdyn: the seed paper's study, reproduced and corrected",
                       f"{paper_module.CITATION} Everything below is recomputed by flexdyn; no input beyond the paper.")
    summary = doc.section("Summary")
    partial = PaperStudy(paper, lever, loaded, accelerometer, lumped_dynamics, states)
    summary.items(partial.summary())
    _paper_sections(doc, paper)
    _lever_section(doc, lever, loaded, accelerometer)
    _experiment_section(doc, states, identification)
    _table5_section(doc, paper, lumped_dynamics, loaded)
    _figures_section(doc, lumped_dynamics, loaded)
    assumptions = doc.section("Every assumption")
    for name, comparison in (("lever", lever), ("loaded lever", loaded)):
        assumptions.items(comparison.assumptions, f"{name}: models")
    assumptions.items(list(dict.fromkeys(a for d in [*lumped_dynamics, *loaded.dynamics] for a in d.assumptions)),
                      "dynamic comparisons")
    found = versions_section(doc)
    data = {"paper": paper.to_json(), "lever": lever.to_json(), "loaded_lever": loaded.to_json(),
            "accelerometer": accelerometer, "experiment": states,
            "lumped_dynamics": [d.to_dict() for d in lumped_dynamics], "versions": found}
    html = None
    if out_dir is not None:
        with output_folder(out_dir) as staging:
            drawn = {f.name.removeprefix("paper-"): (f.svg, f.png) for f in doc.figures
                     if f.name.startswith("paper-")}
            paper.write(staging, rendered=drawn)  # the lumped figures as the HTML report drew them
            doc.write(staging, data)
        html = Path(out_dir) / "report.html"
    seconds = time.perf_counter() - start
    return PaperStudy(paper, lever, loaded, accelerometer, lumped_dynamics, states, html, data, seconds)
