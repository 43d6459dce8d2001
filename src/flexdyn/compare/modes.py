"""Per-mode comparison of natural frequencies and damping ratios across models and measurement.

Every source is a :class:`flexdyn.results.ModalResult` (PRB with either hinge model, FE in plane stress, plane
strain or 3D, measurement); the comparison lines their modes up and gives each source's frequency, damping ratio
and relative difference from a reference source, with the assumptions that produced it.

Model modes are matched by shape, not by order (:mod:`flexdyn.compare.mac`): every mode as the rigid motion of
each moving body, compared by the mass-weighted MAC, paired by the Hungarian assignment. The rows are the PRB
modes, then the PRB-compliance modes with no PRB partner (hinge compliance the PRB does not have); every other
model is paired against the rows' shapes, and a mode whose best MAC is below :data:`~flexdyn.compare.mac.
MAC_THRESHOLD` has no partner and is listed in ``unpaired`` (body bending, out-of-plane motion). Results without
shapes in body coordinates (a lumped model, frequencies only) are matched by order, and the comparison says so.
Measured modes, which have no shape, are matched to the row's model frequency (one to one, nearest in
log-frequency, within a factor :data:`MATCH_RATIO`).

Examples
--------
>>> import numpy as np
>>> from flexdyn.results import ModalResult
>>> prb = ModalResult(np.array([76.0, 400.0]), np.zeros(2), model="prb")
>>> fem = ModalResult(np.array([76.6, 390.0]), np.zeros(2), model="fem")
>>> table = compare_modes({"prb": prb, "fem": fem})        # no shapes: matched by order, and said so
>>> table.reference, table.notes[0]
('fem', 'model modes matched by order: no mode shapes in body coordinates (prb, fem)')
>>> round(table.rows()[0]["prb"]["relative_difference"], 5)
-0.00783
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import InputError
from ..results import ModalResult
from .mac import MAC_THRESHOLD, BodyShapes, body_shapes, mac_matrix, pair_modes

__all__ = ["MATCH_RATIO", "REFERENCE_ORDER", "ModeComparison", "combine_measured", "compare_modes"]

# The relative differences are taken against the most trustworthy source present: measurement, then the FE
# model (plane stress is the usual idealisation of a thin plate), then the PRB model.
REFERENCE_ORDER = ("measured", "fem", "fem_plane_strain", "fem_3d", "prb_compliance", "prb")

#: The sources whose modes define rows, in order: the PRB, then the compliance modes the PRB does not have.
ANCHORS = ("prb", "prb_compliance")

#: A measured mode is matched to a model mode only within this frequency ratio (a factor 1.5 either way);
#: further off it is listed as unmatched rather than forced onto a row.
MATCH_RATIO = 1.5


@dataclass(frozen=True, eq=False)
class ModeComparison:
    """Frequencies and damping ratios of every source, mode by mode, modes paired by shape.

    Attributes
    ----------
    sources : dict of str to ModalResult
        In display order ("prb", "prb_compliance", "fem", ..., "measured").
    reference : str
        The source the relative differences are taken against.
    base : str
        The source whose modes are the first rows ("prb" when it has shapes).
    matches : dict of str to ndarray of int
        For each source, the index of its mode on each row (-1: none).
    macs : dict of str to ndarray of float
        For each model source, the MAC of its mode on each row against the row's anchor mode (nan: none, or the
        anchor itself, or matched without shapes).
    anchors : tuple of str
        Per row, the source whose shape the others are compared with ("prb" or "prb_compliance").
    unpaired : dict of str to list of dict
        Per model source, its modes with no partner: ``mode`` (1-based), ``frequency``, ``best_mac``,
        ``best_row``, ``rigid_share`` (FE) and ``reason``.
    notes : tuple of str
        How each source was matched (by shape, order or frequency, with the thresholds).
    """

    sources: dict[str, ModalResult]
    reference: str
    base: str
    matches: dict[str, np.ndarray] = field(default_factory=dict)
    macs: dict[str, np.ndarray] = field(default_factory=dict)
    anchors: tuple[str, ...] = ()
    unpaired: dict[str, list[dict]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def count(self) -> int:
        """Number of rows."""
        return len(self.matches[self.base])

    @property
    def columns(self) -> list[str]:
        """The sources that appear on at least one row (a measurement that matched nothing does not)."""
        return [name for name in self.sources if (np.asarray(self.matches[name]) >= 0).any()]

    def frequency(self, source: str, row: int) -> float:
        index = self.matches[source][row]
        return float(self.sources[source].frequencies[index]) if index >= 0 else float("nan")

    def row_of(self, source: str, index: int) -> int | None:
        """The row holding mode ``index`` (0-based) of ``source``, or None."""
        found = np.flatnonzero(np.asarray(self.matches.get(source, [])) == index)
        return int(found[0]) if found.size else None

    def pair_mac(self, row: int, source: str = "fem") -> float | None:
        """The MAC of the pair of :attr:`base` (the PRB model, or the compliance model when the pin model did not
        run) and ``source`` on ``row``: None when the row has no mode of the base or no such mode."""
        if self.anchors[row] != self.base or source not in self.macs:
            return None
        value = float(self.macs[source][row])
        return value if np.isfinite(value) else None

    @property
    def unmatched(self) -> dict[str, list[float]]:
        """Frequencies (Hz) of each measurement's modes that match no row (far from every model)."""
        found = {}
        for name, result in self.sources.items():
            used = set(int(i) for i in self.matches[name] if i >= 0)
            rest = [float(f) for i, f in enumerate(result.frequencies) if i not in used]
            if rest and name.startswith("measured"):
                found[name] = rest
        return found

    def methods(self, entry: dict) -> list[tuple[str, dict]]:
        """The (source, item) pairs of a row of :meth:`rows`, without the row's own keys."""
        return [(name, entry[name]) for name in self.sources if isinstance(entry.get(name), dict)]

    def rows(self) -> list[dict]:
        """One dict per row: ``mode`` (row number), ``anchor``, ``mac`` (PRB-FE pair or None) and each source's
        mode: ``mode`` (1-based, its own numbering), frequency (Hz), damping_ratio, relative_difference, ``mac``
        (against the row's anchor; None for the anchor and a measurement), model, assumptions."""
        rows = []
        for row in range(self.count):
            entry = {"mode": row + 1, "anchor": self.anchors[row], "mac": self.pair_mac(row)}
            f_ref = self.frequency(self.reference, row)
            for name, result in self.sources.items():
                index = self.matches[name][row]
                if index < 0:
                    continue
                f = float(result.frequencies[index])
                mac = self.macs.get(name, np.full(self.count, np.nan))[row]
                item = {"mode": int(index) + 1, "frequency": f,
                        "damping_ratio": float(result.damping_ratios[index]),
                        "relative_difference": (f - f_ref) / f_ref if np.isfinite(f_ref) else None,
                        "mac": float(mac) if np.isfinite(mac) else None,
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

    def pairing_text(self, name: str, item: dict, row: int) -> str:
        """Which mode of ``name`` sits on ``row`` and how well it matches: ``mode 2, MAC 0.95``."""
        text = f"mode {item['mode']}"
        if item.get("mac") is not None:
            text += f", MAC {item['mac']:.2f}"
        return text

    def unpaired_lines(self, pretty=lambda name: name) -> list[str]:
        """One line per source with modes that have no partner, and per measurement that matched nothing."""
        lines = []
        for name, found in self.unpaired.items():
            own = [f for f in found if self.row_of(name, (f.get("mode") or 0) - 1) is not None]
            if own:
                best = max(f["best_mac"] or 0.0 for f in own)
                lines.append(f"{pretty(name)}: mode{'s' if len(own) > 1 else ''} "
                             f"{', '.join(str(f['mode']) for f in own)} "
                             f"{'have' if len(own) > 1 else 'has'} no {pretty(self.base)} partner (best MAC "
                             f"{best:.2f}): motions the pinned hinges do not allow, on rows of their own")
            rest = [f for f in found if f not in own]
            if rest:
                lines.append(f"{pretty(name)}, no partner: " + "; ".join(
                    f"{f['frequency']:.5g} Hz" + (f" (mode {f['mode']}, best MAC {f['best_mac']:.2f})"
                                                  if f.get("mode") else "") + f": {f['reason']}" for f in rest))
        for name, found in self.unmatched.items():
            lines.append(f"{pretty(name)}: " + ", ".join(f"{f:.5g} Hz" for f in found)
                         + f" match{'es' if len(found) == 1 else ''} no model mode within a factor "
                         f"{MATCH_RATIO:g} in frequency")
        return lines

    def to_dict(self) -> dict:
        """The ``unpaired`` modes of each method and how modes were matched, JSON-ready."""
        return {"unpaired": {k: [dict(f) for f in v] for k, v in self.unpaired.items()},
                "matching": list(self.notes), "mac_threshold": MAC_THRESHOLD, "match_ratio": MATCH_RATIO}

    def plot(self, ax=None):
        """Frequencies of every source per row: one marker per source, its value beside it; returns the Axes.

        Markers on a log axis, not bars (a bar's length on a log axis means nothing); the legend sits outside.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
        names = self.columns
        step = 0.6 / max(len(names), 1)
        for j, (name, marker) in enumerate(zip(names, "os^vDP*Xh", strict=False)):
            x = np.arange(self.count) + 1 + (j - (len(names) - 1) / 2) * step
            f = np.array([self.frequency(name, row) for row in range(self.count)])
            ax.plot(x, f, marker, linestyle="none", label=name.replace("_", " "))
            for xi, value in zip(x, f, strict=True):
                if np.isfinite(value):
                    ax.annotate(f"{value:.4g}", (xi, value), xytext=(4, 0), textcoords="offset points",
                                va="center", fontsize=6)
        ax.set_xticks(np.arange(1, self.count + 1))
        first = "PRB" if self.base == "prb" else self.base.replace("_", " ")
        ax.set_xlabel(f"row ({first} mode, or a mode of another model without a {first} partner) (1)")
        ax.set_ylabel("natural frequency (Hz)")
        ax.set_yscale("log")
        ax.set_xlim(0.5, self.count + 0.9)  # room for the values written right of the last markers
        ax.figure.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="outside right upper", frameon=False)
        ax.set_title(f"Natural frequencies (reference: {self.reference.replace('_', ' ')})", fontsize=9)
        return ax


def compare_modes(sources: dict[str, ModalResult], reference: str | None = None, modes: int | None = None,
                  shapes: dict[str, BodyShapes | None] | None = None,
                  threshold: float = MAC_THRESHOLD) -> ModeComparison:
    """Line up the modes of several sources: by shape where the results have it, else by order.

    Parameters
    ----------
    sources : dict of str to ModalResult
        Keys as in ``flexdyn compare --json``: "prb", "prb_compliance", "fem", "fem_plane_strain", "fem_3d",
        "measured" (any other name is allowed too; a name starting with "measured" is a measurement).
    reference : str, optional
        Source the differences are taken against; default the first of :data:`REFERENCE_ORDER` on some row.
    modes : int, optional
        Modes of each model taken into the comparison (default: all).
    shapes : dict of str to BodyShapes, optional
        Rigid-body shapes of the model sources; by default from the model each result carries
        (:func:`flexdyn.compare.mac.body_shapes`).
    threshold : float
        Smallest MAC of a pair (1).

    Returns
    -------
    ModeComparison
        The rows (``rows()``: each source's mode, frequency in Hz, damping ratio, relative difference from the
        reference and MAC), the modes without a partner (``unpaired``) and how each source was matched
        (``notes``).

    Raises
    ------
    InputError
        When no source has a result, or ``reference`` is not among them.

    Examples
    --------
    The bridge amplifier's PRB model with pin hinges against the one with compliance elements:

    >>> import flexdyn as fd
    >>> mech = fd.load_example("bridge-amplifier")
    >>> modal = {"prb": fd.prb.modal(fd.prb.build(mech)),
    ...          "prb_compliance": fd.prb.modal(fd.prb.build(mech, hinge_model="compliance"))}
    >>> table = compare_modes(modal, modes=6)
    >>> table.reference, table.count
    ('prb_compliance', 6)
    >>> pin, compliant = table.rows()[3]["prb"], table.rows()[3]["prb_compliance"]   # row 4
    >>> round(pin["frequency"]), round(compliant["frequency"]), round(compliant["mac"], 3)   # compliance: -32 %
    (1771, 1205, 0.992)
    >>> table.unpaired_lines()[0][:51]       # a compliance mode the pinned hinges do not allow: a row of its own
    'prb_compliance: mode 6 has no prb partner (best MAC'
    """
    sources = {name: result for name, result in sources.items() if result is not None}
    if not sources:
        raise InputError("compare: no modal result to compare")
    if reference is not None and reference not in sources:
        raise InputError(f"compare: reference {reference!r} is not among the sources {sorted(sources)}")
    models = [name for name in sources if not name.startswith("measured")]
    limit = {name: len(sources[name].frequencies) if modes is None else min(modes, len(sources[name].frequencies))
             for name in sources}
    if shapes is None:
        shapes = {name: body_shapes(sources[name]) for name in models}
    shapes = {name: _first(s, limit[name]) for name, s in shapes.items() if s is not None and name in models}
    anchors = [name for name in ANCHORS if name in shapes]
    if anchors and all(shapes[name].bodies == shapes[anchors[0]].bodies for name in shapes):
        table = _by_shape(sources, models, shapes, anchors, limit, threshold)
    else:
        table = _by_order(sources, models, limit)
    matches, macs, anchor_of, unpaired, notes = table
    row_f = _row_frequencies(sources, matches, len(anchor_of))
    for name in sources:
        if name.startswith("measured"):
            matches[name] = _nearest(row_f, np.asarray(sources[name].frequencies, dtype=float))
            notes.append(f"{name}: matched to the row's model frequency, one to one, within a factor "
                         f"{MATCH_RATIO:g} (nearest in log-frequency)")
    if reference is None:
        present = [name for name in sources if (matches[name] >= 0).any()]
        reference = next((name for name in REFERENCE_ORDER if name in present), (present or list(sources))[0])
    base = anchors[0] if anchors else max(models or list(sources), key=lambda n: len(sources[n].frequencies))
    return ModeComparison(sources, reference, base, matches, macs, tuple(anchor_of), unpaired, tuple(notes))


def _first(shapes: BodyShapes, count: int) -> BodyShapes:
    share = None if shapes.rigid_share is None else np.asarray(shapes.rigid_share)[:count]
    return BodyShapes(shapes.bodies, np.asarray(shapes.shapes)[:, :count], shapes.weight, share)


def _by_shape(sources, models, shapes, anchors, limit, threshold):
    """Rows from the anchors' modes, every other model paired against the rows' shapes by MAC."""
    first = anchors[0]
    weight = shapes[first].weight
    n0 = limit[first]
    matches = {first: np.arange(n0)}
    macs = {first: np.full(n0, np.nan)}
    anchor_of = [first] * n0
    row_shapes = [np.asarray(shapes[first].shapes)[:, i] for i in range(n0)]
    unpaired: dict[str, list[dict]] = {}
    notes = [f"model modes matched by shape: the mass-weighted MAC of their rigid-body motions (u_x, u_y and "
             f"theta times the radius of gyration of every moving body), paired by the Hungarian assignment; a "
             f"pair needs MAC >= {threshold:g}"]
    for name in models:
        if name == first:
            continue
        if name not in shapes:
            matches[name] = np.array([i if i < limit[name] else -1 for i in range(len(anchor_of))])
            macs[name] = np.full(len(anchor_of), np.nan)
            notes.append(f"{name}: matched to the rows by order (no mode shapes in body coordinates)")
            continue
        these = np.asarray(shapes[name].shapes)
        mac = mac_matrix(np.column_stack(row_shapes), these, weight)
        pair = pair_modes(mac, threshold)
        matches[name] = pair
        macs[name] = np.array([mac[r, c] if c >= 0 else np.nan for r, c in enumerate(pair)])
        lost = [j for j in range(these.shape[1]) if j not in set(pair.tolist())]
        if name in anchors:  # the compliance modes the PRB has not: rows of their own
            for j in lost:
                for other in matches:
                    matches[other] = np.append(matches[other], j if other == name else -1)
                    macs[other] = np.append(macs[other], np.nan)
                anchor_of.append(name)
                row_shapes.append(these[:, j])
        found = [_unpaired_entry(sources[name], shapes[name], mac, j, first, name in anchors) for j in lost]
        if found:
            unpaired[name] = found
    for name, result in sources.items():  # 3D: the out-of-plane modes set aside before the comparison
        extra = result.details.get("out_of_plane_frequencies") if name in models else None
        if extra:
            unpaired.setdefault(name, []).extend(
                {"mode": None, "frequency": float(f), "best_mac": None, "best_row": None, "rigid_share": None,
                 "reason": "out of plane (no planar model has it)"} for f in extra)
    return matches, macs, anchor_of, unpaired, notes


def _unpaired_entry(result, shapes, mac, j, first, anchor: bool) -> dict:
    """Why mode ``j`` has no partner: its best MAC, and for an FE mode how rigid its bodies stay."""
    column = mac[:, j]
    best = int(np.argmax(column)) if column.size else None
    share = None if shapes.rigid_share is None else float(shapes.rigid_share[j])
    if anchor:
        reason = f"no {first.upper()} mode of this shape: a motion the pinned hinges do not allow (a row of its own)"
    elif share is not None and share < 0.9:
        reason = f"the bodies deform: a rigid motion explains {100 * share:.0f} % of their motion"
    else:
        reason = "no compared mode of this shape (its partner may lie beyond the modes compared)"
    return {"mode": j + 1, "frequency": float(result.frequencies[j]),
            "best_mac": None if best is None else float(column[best]),
            "best_row": None if best is None else best + 1, "rigid_share": share, "reason": reason}


def _by_order(sources, models, limit):
    """The old way, for results without shapes: rows in the order of the model with the most modes."""
    base = max(models or list(sources), key=lambda name: limit[name])
    count = limit[base]
    matches = {name: np.array([i if i < limit[name] else -1 for i in range(count)]) for name in models}
    macs = {name: np.full(count, np.nan) for name in models}
    notes = [f"model modes matched by order: no mode shapes in body coordinates ({', '.join(models)})"]
    return matches, macs, [base] * count, {}, notes


def _row_frequencies(sources, matches, count) -> np.ndarray:
    """Per row, the frequency of its most trustworthy model mode (what a measured mode is matched to)."""
    order = [n for n in REFERENCE_ORDER if n in matches and not n.startswith("measured")]
    order += [n for n in matches if n not in order and not n.startswith("measured")]
    found = np.full(count, np.nan)
    for row in range(count):
        for name in order:
            index = matches[name][row]
            if index >= 0:
                found[row] = float(sources[name].frequencies[index])
                break
    return found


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

    Each result's modes are matched to the first one's (one to one, nearest in log-frequency, within a factor
    :data:`MATCH_RATIO`); a mode a repeat does not have counts as missing there, not as zero.

    Parameters
    ----------
    results : list of ModalResult
        The measured modes of each repeat (``model="measured"``, e.g. from
        :func:`flexdyn.compare.study.measured_modal_result`); their ``details`` may carry ``frequency_std``,
        ``damping_ratio_std`` and ``source``.

    Returns
    -------
    ModalResult
        ``model="measured"``: the mean frequency (Hz) and damping ratio of each mode of the first result; its
        ``details`` hold ``frequency_std`` (Hz) and ``damping_ratio_std`` (sample standard deviation between
        repeats when there are several, else the uncertainty the identification reported), ``repeats`` (the
        per-file values) and ``files``.

    Raises
    ------
    InputError
        For an empty list.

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
