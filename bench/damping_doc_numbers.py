"""The numbers docs/damping.md quotes for the five pyFRF hammer impacts, computed as the docs say.

Prints, in the docs' format, the table across the five impacts (``flexdyn damping measurements_*.npy --band
700:1000``: mean, std across impacts, 95 % t-interval and scatter of the mean over its CRLB, for the modes found
in every impact) and the damping ratio of the well separated 851.6 Hz mode of impact 1 by every estimator.
tests/test_identify_real.py recomputes both and compares them with docs/damping.md, so the docs cannot drift.

Run:  .venv/bin/python bench/damping_doc_numbers.py [FOLDER]   (default ../shared/data/pyfrf-impacts)
"""

from __future__ import annotations

import sys
from pathlib import Path

from flexdyn.identify import identify, read_record, summarize

BAND = (700.0, 1000.0)
NARROW = (835.0, 870.0)  # the band the single-mode estimators use around 851.6 Hz
SEPARATED = 851.6  # Hz: 28 Hz from its neighbours, 20 half-power bandwidths
ESTIMATORS = ("logdec", "logdec-regression", "hilbert", "half-power", "logdec-paper")

__all__ = ["BAND", "estimator_values", "five_impact_rows", "main", "markdown_table"]


def five_impact_rows(results) -> list[dict]:
    """The docs' table: modes found in all the records, with mean, relative std, 95 % CI and scatter/CRLB."""
    rows = []
    for s in summarize(results):
        if s.records < len(results):
            continue
        rows.append({"frequency": s.frequency, "zeta": s.damping_ratio,
                     "relative_std": s.damping_ratio_std / s.damping_ratio,
                     "ci": s.damping_ratio_ci, "scatter_over_bound": s.scatter_over_bound})
    return rows


def markdown_table(rows) -> str:
    """The rows as the docs print them (the digits shown are the digits compared)."""
    lines = ["| f_d [Hz] | zeta | std across impacts | 95 % CI | scatter / CRLB |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['frequency']:.2f} | {r['zeta']:.6f} | {100 * r['relative_std']:.1f} % | "
                     f"{r['ci'][0]:.6f} .. {r['ci'][1]:.6f} | {r['scatter_over_bound']:.1f} |")
    return "\n".join(lines)


def _near(result, frequency):
    return min(result.modes, key=lambda m: abs(m.frequency - frequency))


def estimator_values(record, nls_result) -> dict[str, float]:
    """zeta of the 851.6 Hz mode by NLS and the pencil (wide band) and the single-mode estimators (narrow)."""
    values = {"nls": _near(nls_result, SEPARATED).damping_ratio,
              "pencil": _near(identify(record, method="pencil", band=BAND), SEPARATED).damping_ratio}
    for method in ESTIMATORS:
        values[method] = _near(identify(record, method=method, band=NARROW, bootstrap=0), SEPARATED).damping_ratio
    return values


def main(folder: Path) -> None:
    files = sorted(folder.glob("measurements_*.npy"))
    results = [identify(read_record(path), band=BAND) for path in files]
    print(markdown_table(five_impact_rows(results)))
    print()
    values = estimator_values(read_record(files[0]), results[0])
    print(", ".join(f"{method} {value:.5f}" for method, value in values.items()))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "shared" / "data"
         / "pyfrf-impacts")
