"""Every number and formula the paper prints, next to what flexdyn computes, with the errata explained.

Examples
--------
>>> from flexdyn.paper.lumped import lumped_model
>>> checks = formula_checks(lumped_model())
>>> round(checks["eq16_printed_error"], 2) > 0.9, checks["eq17_error"] < 1e-12
(True, True)
"""

from __future__ import annotations

import numpy as np

from .. import vibration as vib
from .accelerometer import AccelerometerEffect
from .inputs import HINGES, INPUTS, TABLE5
from .lumped import LumpedModel
from .report import Table
from .table5 import Table5Recomputation

__all__ = ["errata_table", "formula_checks"]


def formula_checks(model: LumpedModel) -> dict[str, float]:
    """Eq. 15-17 and 18 as printed, checked against the exact response and the definition of c_c.

    Returns the largest deviation of the printed Eq. 16 from the derivative of Eq. 15 and of Eq. 17 from the
    second derivative, relative to the amplitude of the velocity and acceleration (zeta_2, phi0 = 0.3 rad so
    that both sine and cosine terms matter), the deviations of the corrected Eq. 16, the ratio of the printed
    Lobontiu formula (with "4H+h") to the correct one, and the value of the printed "2 K_eq omega_n".
    """
    zeta = model.cases[-1].zeta
    wn = model.omega_n
    t = np.linspace(0.0, 5 * 2 * np.pi / wn, 2001)
    r = vib.free_response_from_amplitude(t, wn, zeta, amplitude=1.0, phase=0.3)
    s = np.sqrt(1 - zeta**2)
    theta = wn * s * t - 0.3
    decay = np.exp(-zeta * wn * t)
    eq16_printed = -wn * decay * (zeta * np.cos(theta) + 2 * zeta * s * np.sin(theta))
    eq16_corrected = -wn * decay * (zeta * np.cos(theta) + s * np.sin(theta))
    eq17 = wn**2 * decay * ((2 * zeta**2 - 1) * np.cos(theta) + 2 * zeta * s * np.sin(theta))
    v_amp, a_amp = np.max(np.abs(r.v)), np.max(np.abs(r.a))
    hinge = HINGES[0]
    return {
        "eq16_printed_error": float(np.max(np.abs(eq16_printed - r.v)) / v_amp),
        "eq16_corrected_error": float(np.max(np.abs(eq16_corrected - r.v)) / v_amp),
        "eq17_error": float(np.max(np.abs(eq17 - r.a)) / a_amp),
        # the printed formula differs from Lobontiu's only in the numerator factor (4H+h)^3 for (4R+h)^3
        "lobontiu_printed_ratio": float(((4 * hinge.H + hinge.t) / (4 * hinge.R + hinge.t)) ** 3),
        "two_K_omega": 2 * model.K_eq * model.omega_n,
    }


def _f(value: float, digits: int = 5) -> str:
    return f"{value:.{digits}g}"


def errata_table(model: LumpedModel, accelerometer: AccelerometerEffect,
                 table5: Table5Recomputation) -> Table:
    """The table "paper prints | flexdyn | note" over every number and formula the paper prints."""
    checks = formula_checks(model)
    K = model.hinge_stiffness["1"]
    z1, z2 = model.cases[0], model.cases[1]
    implied = table5.implied
    loaded2, loaded1, paper_omega, bare2 = table5.systems
    p = TABLE5["period"]
    mismatch = implied["frequency_mismatch_percent"]
    rows = [
        ("E, nu, b (Design of flexure mechanism)", "E = 205 GPa, nu = 0.29, b = 10 mm",
         f"E = {INPUTS['E'].value / 1e9:g} GPa, b = {INPUTS['b'].value * 1e3:g} mm",
         "inputs; nu is not used by the lumped model (the Lobontiu formula is Euler-Bernoulli with E only)"),
        ("Table 1, hinges 1, 2-1, 2-2, 3", "H = 10 mm, h = 0.6 mm, R = 4.7 mm",
         f"h = H - 2R = {HINGES[0].H * 1e3 - 2 * HINGES[0].R * 1e3:.3g} mm for each hinge",
         "values consistent; the row labels are garbled (R2-2 listed in row 3, 'Flexure 2-2' beside R2-1)"),
        ("Lobontiu formula (Static analysis)", "... (2R+h)(4H+h)^3 / (24R) ...",
         f"(4R+h)^3: K = {_f(K)} N m/rad; as printed: {_f(K * checks['lobontiu_printed_ratio'])} N m/rad",
         f"misprint: Lobontiu has 4R+h; 4H+h multiplies K by {checks['lobontiu_printed_ratio']:.4g}"),
        ("Tables 2-3, K1 = K2-1 = K2-2 = K3", "18961, unit 'N.m/m / rad/m' (Table 2), 'Nmm/rad' (Table 3)",
         f"{K * 1e3:.1f} N mm/rad = {K:.3f} N m/rad (hinge library, {model.hinge_model})",
         "value right in N mm/rad; Table 2's unit is garbled"),
        ("Tables 2-3, K_eq = 9 K3 + 12 K2 + K1", "18961",
         f"{model.K_eq:.2f} N m/rad = 22 K", "garbled: the K_eq row repeats the single-hinge value"),
        ("Tables 2-3, J_eq", "1.83e-3 kg m^2", f"{model.J_eq:g} kg m^2 (input)",
         "from the paper's CAD; cannot be recomputed without the drawing (Figs. 1-8 are not in the text)"),
        ("Eq. 11, f_n", "about 76 Hz", f"{model.f_n:.2f} Hz", "right"),
        ("Fig. 12, ANSYS modal", "f_n-AS = 76.6 Hz ('76; 6Hz')", f"lumped {model.f_n:.2f} Hz",
         f"{(76.6 / model.f_n - 1) * 100:+.2f} % from the lumped value; an FE check of a drawn lever is a "
         "later "
         "section"),
        ("Eq. 12, omega_n", "247.17 rad/s", f"{model.omega_n:.2f} rad/s",
         f"247.17 rad/s = 2 pi x {accelerometer.paper_omega_hz:.2f} Hz: the accelerometer-loaded frequency, "
         "not 2 pi x 76 Hz"),
        ("Eq. 13, zeta(delta)", "zeta = delta / sqrt(4 pi^2 + delta^2)",
         f"delta = {z1.log_decrement:.5f}, {z2.log_decrement:.5f} for zeta_1, zeta_2",
         "right (inverse of delta = 2 pi zeta / sqrt(1 - zeta^2); round trip tested)"),
        ("Eq. 14, delta", "delta = ln(x(t) / x(t + T))", "flexdyn.vibration.log_decrement_from_peaks",
         "right"),
        ("Damping measurement", "zeta_1 = 0.0088, zeta_2 = 0.0142",
         f"c = {z1.c:.6f}, {z2.c:.6f} N m s/rad", "measured inputs; c = zeta c_c is not printed"),
        ("Eq. 15, y(t)", "Y0 e^(-zeta wn t) cos(wd t - phi0)", "exact free response (flexdyn.vibration)",
         "right"),
        ("Eq. 16, v(t)", "bracket [zeta cos + 2 zeta sqrt(1-zeta^2) sin]",
         f"printed form off by {checks['eq16_printed_error'] * 100:.0f} % of the velocity amplitude; "
         "corrected "
         f"off by {checks['eq16_corrected_error']:.1e}",
         "wrong: v = -Y0 wn e^(-zeta wn t) [zeta cos(wd t - phi0) + sqrt(1-zeta^2) sin(wd t - phi0)]"),
        ("Eq. 17, a(t)", "Y0 wn^2 e^(-zeta wn t) [(2 zeta^2 - 1) cos + 2 zeta sqrt(1-zeta^2) sin]",
         f"off by {checks['eq17_error']:.1e} of the acceleration amplitude", "right"),
        ("omega_d", "wn sqrt(1 - zeta^2)", f"{z1.omega_d:.2f}, {z2.omega_d:.2f} rad/s "
         f"({z1.f_d:.3f}, {z2.f_d:.3f} Hz)", "right; the damping shifts the frequency by < 0.01 %"),
        ("Eq. 18, c_c = 2 sqrt(K_eq J_eq)", "(no value)", f"{model.c_c:.4f} N m s/rad", "right"),
        ("Eq. 18, c_c = 2 K_eq omega_n", "(no value)",
         f"2 K_eq omega_n = {checks['two_K_omega']:.4g} N m/s; 2 J_eq omega_n = {model.c_c:.4f}",
         "wrong (dimension N m/s, not N m s/rad): c_c = 2 J_eq omega_n = 2 K_eq / omega_n"),
        ("Results, f_d", "f_d = 39 Hz, 'recalculated due to the accelerometer mass'",
         f"model f_d = {z2.f_d:.2f} Hz; {accelerometer.f_measured:g} Hz needs J_eff = "
         f"{accelerometer.J_ratio:.2f} J_eq", f"added inertia {accelerometer.added_inertia:.3e} kg m^2 "
         f"(e.g. {accelerometer.arm_for_mass[1][0] * 1e3:g} g at {accelerometer.arm_for_mass[1][1]:.2f} m)"),
        ("Table 5 header, T_d", "0.0254 s", f"model T_d = {z2.T_d:.5f} s; loaded {loaded2.T_d:.5f} s",
         "the measured, accelerometer-loaded period (1 / 39.37 Hz)"),
        ("Table 5 label", "zeta_2, with damping material",
         f"decay of the printed peaks: zeta = {implied['zeta_at_paper_omega']['am']:.4f} (AM), "
         f"{implied['zeta_at_paper_omega']['ansys']:.4f} (ANSYS) at 247.17 rad/s",
         "the printed peaks decay like zeta_1 (0.0088), not zeta_2"),
        ("Table 5 column '32'", "period 32 at 0.9724 s (ANSYS), 0.9862 s (AM)",
         f"period from columns 1-10: {implied['period_1_to_10']['ansys']:.5f} s (ANSYS), "
         f"{implied['period_1_to_10']['am']:.5f} s (AM) -> peak {implied['last_column_peak_index']['ansys']}",
         f"as labelled the column implies a period of {implied['period_1_to_last_as_labelled']['am']:.4f} s; "
         "the times are those of the 39th peak"),
    ]
    last = implied["last_column_peak_index"]["ansys"]
    quarter = implied["quarter_period_times_at_paper_omega"]
    for i, n in enumerate(p):
        peak = last if n == p[-1] else n
        as_peak = f" (peak {peak})" if peak != n else ""
        rows.append((
            f"Table 5, period {n}: time ANSYS / AM",
            f"{TABLE5['time_ansys'][i]:g} / {TABLE5['time_am'][i]:g} s",
            f"exact velocity peak{as_peak}: {paper_omega.time_at(peak):.5f} s at 247.17 rad/s, "
            f"{loaded2.time_at(peak):.5f} s loaded, {bare2.time_at(peak):.5f} s model",
            f"ANSYS = T_d/4 + (n-1) T_d at 247.17 rad/s = {quarter[i]:.5f} s; AM runs "
            f"{mismatch:.2f} % slower"))
        rows.append((
            f"Table 5, period {n}: velocity ANSYS / AM",
            f"{TABLE5['velocity_ansys'][i] * 1e3:g} / {TABLE5['velocity_am'][i] * 1e3:g} mm/s",
            f"loaded{as_peak}: {loaded2.velocity_at(peak) * 1e3:.3f} (zeta_2), "
            f"{loaded1.velocity_at(peak) * 1e3:.3f} (zeta_1) mm/s",
            "the printed decay follows zeta_1" if n > 1 else "amplitude not given: Y0 chosen to give 44.79"))
        low, high = implied["time_error_percent_range"][i]
        rows.append((
            f"Table 5, period {n}: time error / velocity error",
            f"{TABLE5['time_error_percent'][i]:g} % / {TABLE5['velocity_error_percent'][i]:g} %",
            f"from the printed values: {implied['time_error_percent'][i]:.2f} % (rounding: "
            f"{low:.2f}-{high:.2f})"
            f" / {implied['velocity_error_percent'][i]:.2f} %; exact vs expm: {loaded2.expm_time_error:.0e} "
            "% / "
            f"{loaded2.expm_velocity_error:.0e} %",
            ("time error consistent with the rounded times" if low <= TABLE5["time_error_percent"][i] <= high
             else "time error not reproducible from the printed times")
            + "; two correct solutions agree to round-off, the paper's errors are a frequency mismatch"))
    rows += [
        ("Results, periods in 2 s", "nearly 78 periods", f"2 s x {accelerometer.f_measured:g} Hz = "
         f"{2 * accelerometer.f_measured:.1f}; the model without sensor: {2 * z2.f_d:.1f}",
         "consistent with the loaded 39 Hz"),
        ("Results, 'actual error'", "1/78 = 1.28 %", f"1/78 = {100 / 78:.3f} %",
         "arithmetic right; the quantity is not an error of either model"),
        ("Results, 'accumulative time error'", "may be over 100 % of a period in 2 s",
         f"exact vs DOP853 (rtol 1e-10) after {loaded2.periods[-1]} periods: "
         f"{loaded2.dop853_time_error:.1e} % of T_d",
         f"a {mismatch:.2f} % frequency mismatch accumulates {mismatch * 78:.0f} % of a period over 78 "
         "periods"),
    ]
    return Table("Errata: paper prints | flexdyn | note", ("where", "paper prints", "flexdyn", "note"),
                 tuple(rows))
