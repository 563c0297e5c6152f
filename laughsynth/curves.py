"""Smooth curves through given points: monotone cubic Hermite interpolation (Fritsch-Carlson).

Used where a quantity known at a few instants must pass exactly through them without
overshooting between them, e.g. the phase of the body's pulses, which must reach 2 pi k at the
k-th burst and never run backwards. numpy only (the render path does not import scipy); the
result matches ``scipy.interpolate.PchipInterpolator`` inside the data range.
"""

from __future__ import annotations

import numpy as np


def _slopes(x: np.ndarray, y: np.ndarray, first: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes at the knots: weighted harmonic means, 0 at local extrema.

    ``x`` and ``y`` hold the knots of many curves one after the other, curve ``k`` from index
    ``first[k]`` to ``last[k]``. Each slope is the same arithmetic on the same numbers as for its
    curve alone (element by element); the differences that straddle two curves are computed
    along with the others and never used.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.diff(x)
        delta = np.diff(y) / h
        w1 = 2 * h[1:] + h[:-1]
        w2 = h[1:] + 2 * h[:-1]
        same_sign = (delta[:-1] * delta[1:]) > 0
        harmonic = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    slopes = np.zeros(x.size)
    slopes[1:-1] = np.where(same_sign, harmonic, 0.0)  # the inner knots; the ends follow
    wide = last - first >= 2
    starts, stops = first[wide], last[wide]
    slopes[starts] = _end_slope(h[starts], h[starts + 1], delta[starts], delta[starts + 1])
    slopes[stops] = _end_slope(h[stops - 1], h[stops - 2], delta[stops - 1], delta[stops - 2])
    two = first[~wide]  # a curve of two knots: the secant at both
    slopes[two] = slopes[two + 1] = delta[two]
    return slopes


def _end_slope(h0, h1, d0, d1) -> np.ndarray:
    """The three-point end condition of scipy's PCHIP, kept monotone (one value per curve end:
    ``h0``, ``d0`` the end interval's width and secant, ``h1``, ``d1`` its neighbour's)."""
    slope = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    overshoot = (np.sign(d0) != np.sign(d1)) & (np.abs(slope) > np.abs(3 * d0))
    return np.where(np.sign(slope) != np.sign(d0), 0.0, np.where(overshoot, 3 * d0, slope))


def monotone_cubic(x, y, xq, extrapolate: str = "linear") -> tuple[np.ndarray, np.ndarray]:
    """Values and first derivatives of the monotone cubic through (x, y) at ``xq``.

    Parameters
    ----------
    x : array, shape (n,)
        Strictly increasing knots (n >= 2).
    y : array, shape (n,)
        Values at the knots.
    xq : array
        Where to evaluate.
    extrapolate : {"linear"}
        Outside [x[0], x[-1]] the curve continues along its end tangent (value and slope
        continuous at the end knots).

    Returns
    -------
    values, derivatives : ndarray, shape of ``xq``
    """
    q = np.asarray(xq, dtype=float)
    if extrapolate != "linear":
        raise ValueError(f"unknown extrapolation {extrapolate!r}")
    values, derivs = monotone_cubics([(x, y)], [q])
    return values.reshape(q.shape), derivs.reshape(q.shape)


def monotone_cubics(curves, queries) -> tuple[np.ndarray, np.ndarray]:
    """:func:`monotone_cubic` of many curves in one pass: ``curves`` is a sequence of knot
    pairs ``(x, y)`` (as in :func:`monotone_cubic`), ``queries`` one array of query points per
    curve. Returns the values and first derivatives at all the queries, concatenated in order
    (flattened), with the arithmetic of :func:`monotone_cubic` query by query: what many short
    curves (the pulse bouts of a long laugh) cost is one set of array operations, not one per
    curve."""
    knots, knot_values, counts, flats = [], [], [], []
    for (x, y), xq in zip(curves, queries):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.size < 2 or x.shape != y.shape:
            _refuse()
        flat = np.asarray(xq, dtype=float).reshape(-1)
        knots.append(x)
        knot_values.append(y)
        counts.append(x.searchsorted(flat, side="right"))  # knots at or before each query
        flats.append(flat)
    if not knots:
        return np.zeros(0), np.zeros(0)
    # every curve's knots one after the other: the rest is array arithmetic on all of them
    x, y, flat = (np.concatenate(parts) for parts in (knots, knot_values, flats))
    sizes = np.array([knot.size for knot in knots])
    first = np.cumsum(sizes) - sizes
    last = first + sizes - 1
    inner = np.ones(x.size - 1, dtype=bool)
    inner[last[:-1]] = False  # the steps from one curve's last knot to the next one's first
    if np.any(np.diff(x)[inner] <= 0):
        _refuse()
    slopes = _slopes(x, y, first, last)
    per_query = np.array([f.size for f in flats])
    base = np.repeat(first, per_query)
    # the interval of each query, the end ones extended outwards
    i = base + np.clip(np.concatenate(counts) - 1, 0, np.repeat(sizes, per_query) - 2)
    # the first and last knot of each query's curve, for the extrapolation
    first, last = base, np.repeat(last, per_query)
    h = x[i + 1] - x[i]
    s = (flat - x[i]) / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    values = h00 * y[i] + h10 * h * slopes[i] + h01 * y[i + 1] + h11 * h * slopes[i + 1]
    d00 = 6 * s * s - 6 * s
    d10 = 3 * s * s - 4 * s + 1
    d01 = -d00
    d11 = 3 * s * s - 2 * s
    derivs = (d00 * y[i] + d01 * y[i + 1]) / h + d10 * slopes[i] + d11 * slopes[i + 1]
    before, after = flat < x[first], flat > x[last]
    values = np.where(before, y[first] + slopes[first] * (flat - x[first]), values)
    values = np.where(after, y[last] + slopes[last] * (flat - x[last]), values)
    derivs = np.where(before, slopes[first], np.where(after, slopes[last], derivs))
    return values, derivs


def _refuse():
    raise ValueError("monotone_cubic needs >= 2 strictly increasing knots with one value each")
