"""Per-mode comparison of natural frequencies and damping ratios across models and measurement.

Every source is a :class:`flexdyn.results.ModalResult` (PRB with either hinge model, FE in plane stress, plane
strain or 3D, measurement); the comparison lines their modes up and gives each source's frequency, damping ratio
and relative difference from a reference source, with the assumptions that produced it.

Model modes are matched by order; measured modes, which may be fewer and may miss some, are matched to the
nearest model frequency (one to one, on the log-frequency distance).

Examples
--------
>>> import numpy as np
>>> from flexdyn.results import ModalResult
>>> prb = ModalResult(np.array([76.0, 400.0]), np.zeros(2), model="prb")
>>> fem = ModalResult(np.array([76.6, 390.0]), np.zeros(2), model="fem")
>>> table = compare_modes({"prb": prb, "fem": fem})
>>> table.reference
'fem'
>>> round(table.rows()[0]["prb"]["relative_difference"], 5)
-0.00783
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import InputError
from ..results import ModalResult

__all__ = ["REFERENCE_ORDER", "ModeComparison", "combine_measured", "compare_modes"]

# The relative differences are taken against the most trustworthy source present: measurement, then the FE
# model (plane stress is the usual idealisation of a thin plate), then the PRB model.
REFERENCE_ORDER = ("measured", "fem", "fem_plane_strain", "fem_3d", "prb_compliance", "prb")


@dataclass(frozen=True, eq=False)
class ModeComparison:
    """Frequencies and damping ratios of every source, mode by mode.

    Attributes
    ----------
    sources : dict of str to ModalResult
        In display order ("prb", "prb_compliance", "fem", ..., "measured").
    reference : str
        The source the relative differences are taken against.
    base : str
        The source whose modes define the rows (the model with the most modes).
    matches : dict of str to ndarray of int
        For each source, the index of its mode matched to each row (-1: none).
    """

    sources: dict[str, ModalResult]
    reference: str
    base: str
    matches: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def count(self) -> int:
        return len(self.matches[self.base])

    def frequency(self, source: str, row: int) -> float:
        index = self.matches[source][row]
        return float(self.sources[source].frequencies[index]) if index >= 0 else float("nan")

    @property
    def unmatched(self) -> dict[str, list[float]]:
        """Frequencies (Hz) of each source's modes that match no row (measured modes far from every model)."""
        found = {}
        for name, result in self.sources.items():
            used = set(int(i) for i in self.matches[name] if i >= 0)
            rest = [float(f) for i, f in enumerate(result.frequencies) if i not in used]
            if rest and name.startswith("measured"):
                found[name] = rest
        return found

    def rows(self) -> list[dict]:
        """One dict per mode; each source an object with frequency (Hz), damping_ratio, relative_difference."""
        rows = []
        for row in range(self.count):
            entry = {"mode": row + 1}
            f_ref = self.frequency(self.reference, row)
            for name, result in self.sources.items():
                index = self.matches[name][row]
                if index < 0:
                    continue
                f = float(result.frequencies[index])
                item = {"frequency": f, "damping_ratio": float(result.damping_ratios[index]),
                        "relative_difference": (f - f_ref) / f_ref if np.isfinite(f_ref) else None,
                        "model": result.model, "assumptions": list(result.assumptions)}
                for key in ("frequency_std", "damping_ratio_std"):
                    if key in result.details:
                        item[key] = float(np.asarray(result.details[key])[index])
                entry[name] = item
            rows.append(entry)
        return rows

    def frequency_text(self, name: str, item: dict) -> str:
        """A cell of a frequency table: ``f ± std (+x.xx %)``, the difference against the reference source."""
        text = f"{item['frequency']:.5g}"
        if item.get("frequency_std") is not None and np.isfinite(item["frequency_std"]):
            text += f" ± {item['frequency_std']:.2g}"
        if name != self.reference and item["relative_difference"] is not None:
            text += f" ({100 * item['relative_difference']:+.2f} %)"
        return text

    def plot(self, ax=None):
        """Frequencies of every source, grouped by mode (bars); returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
        names = list(self.sources)
        width = 0.8 / len(names)
        for j, name in enumerate(names):
            x = np.arange(self.count) + 1 + (j - (len(names) - 1) / 2) * width
            f = np.array([self.frequency(name, row) for row in range(self.count)])
            bars = ax.bar(x, f, width, label=name.replace("_", " "))
            for bar, value in zip(bars, f, strict=True):
                if np.isfinite(value):
                    ax.annotate(f"{value:.4g}", (bar.get_x() + bar.get_width() / 2, value), ha="center",
                                va="bottom", fontsize=6, rotation=90)
        ax.set_xticks(np.arange(1, self.count + 1))
        ax.set_xlabel("mode")
        ax.set_ylabel("natural frequency (Hz)")
        ax.set_yscale("log")
        ax.legend(fontsize=7)
        ax.set_title(f"Natural frequencies (differences against {self.reference.replace('_', ' ')})", fontsize=9)
        return ax


def compare_modes(sources: dict[str, ModalResult], reference: str | None = None,
                  modes: int | None = None) -> ModeComparison:
    """Line up the modes of several sources.

    Parameters
    ----------
    sources : dict of str to ModalResult
        Keys as in ``flexdyn compare --json``: "prb", "prb_compliance", "fem", "fem_plane_strain", "fem_3d",
        "measured" (any other name is allowed too).
    reference : str, optional
        Source the differences are taken against; default the first of :data:`REFERENCE_ORDER` present.
    modes : int, optional
        Number of rows (default: all modes of the base source).
    """
    sources = {name: result for name, result in sources.items() if result is not None}
    if not sources:
        raise InputError("compare: no modal result to compare")
    if reference is None:
        reference = next((name for name in REFERENCE_ORDER if name in sources), next(iter(sources)))
    if reference not in sources:
        raise InputError(f"compare: reference {reference!r} is not among the sources {sorted(sources)}")
    models = [name for name in sources if not name.startswith("measured")]
    base = max(models or list(sources), key=lambda name: len(sources[name].frequencies))
    count = len(sources[base].frequencies) if modes is None else min(modes, len(sources[base].frequencies))
    base_f = np.asarray(sources[base].frequencies[:count], dtype=float)
    matches = {}
    for name, result in sources.items():
        f = np.asarray(result.frequencies, dtype=float)
        if name.startswith("measured"):
            matches[name] = _nearest(base_f, f)
        else:
            matches[name] = np.array([i if i < len(f) else -1 for i in range(count)])
    return ModeComparison(sources, reference, base, matches)


#: A measured mode is matched to a model mode only within this frequency ratio (a factor 1.5 either way);
#: further off it is listed as unmatched rather than forced onto a row.
MATCH_RATIO = 1.5


def _nearest(base: np.ndarray, other: np.ndarray) -> np.ndarray:
    """For each base frequency, the index of the matched one in ``other`` (one to one, nearest in log f)."""
    match = np.full(base.size, -1)
    if other.size == 0 or base.size == 0:
        return match
    with np.errstate(divide="ignore", invalid="ignore"):
        cost = np.abs(np.log(base[:, None] / other[None, :]))
    limit = np.log(MATCH_RATIO)
    usable = np.isfinite(cost) & (cost <= limit)
    rows, cols = scipy.optimize.linear_sum_assignment(np.where(usable, cost, 1e6))
    keep = usable[rows, cols]
    match[rows[keep]] = cols[keep]
    return match


def combine_measured(results: list[ModalResult]) -> ModalResult:
    """Several measurements of the same modes (repeated impacts) as one: mean, and spread between repeats.

    Each result's modes are matched to the first one's; the combined ``details`` hold ``frequency_std`` and
    ``damping_ratio_std`` (sample standard deviation between repeats when there are several, else the
    uncertainty the identification reported), and ``repeats`` the per-file values.

    Examples
    --------
    >>> a = ModalResult(np.array([39.0]), np.array([0.0140]), model="measured")
    >>> b = ModalResult(np.array([39.2]), np.array([0.0144]), model="measured")
    >>> m = combine_measured([a, b])
    >>> float(m.frequencies[0]), round(float(m.details["damping_ratio_std"][0]), 6)
    (39.1, 0.000283)
    """
    if not results:
        raise InputError("compare: no measurement given")
    first = results[0]
    f0 = np.asarray(first.frequencies, dtype=float)
    freq = np.full((len(results), f0.size), np.nan)
    zeta = np.full_like(freq, np.nan)
    for i, result in enumerate(results):
        match = _nearest(f0, np.asarray(result.frequencies, dtype=float))
        ok = match >= 0
        freq[i, ok] = np.asarray(result.frequencies)[match[ok]]
        zeta[i, ok] = np.asarray(result.damping_ratios)[match[ok]]
    if len(results) > 1:
        f_std, z_std = np.nanstd(freq, axis=0, ddof=1), np.nanstd(zeta, axis=0, ddof=1)
        how = f"mean of {len(results)} measurements; uncertainty = standard deviation between them"
    else:
        f_std = np.asarray(first.details.get("frequency_std", np.full(f0.size, np.nan)), dtype=float)
        z_std = np.asarray(first.details.get("damping_ratio_std", np.full(f0.size, np.nan)), dtype=float)
        how = "one measurement; uncertainty as reported by the identification"
    assumptions = (*dict.fromkeys(a for r in results for a in r.assumptions), how)
    return ModalResult(np.nanmean(freq, axis=0), np.nanmean(zeta, axis=0), model="measured",
                       assumptions=assumptions,
                       details={"frequency_std": f_std, "damping_ratio_std": z_std,
                                "repeats": {"frequency": freq, "damping_ratio": zeta},
                                "files": [r.details.get("source", "") for r in results]})
