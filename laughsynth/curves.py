"""Smooth curves through given points: monotone cubic Hermite interpolation (Fritsch-Carlson).

Used where a quantity known at a few instants must pass exactly through them without
overshooting between them, e.g. the phase of the body's pulses, which must reach 2 pi k at the
k-th burst and never run backwards. numpy only (the render path does not import scipy); the
result matches ``scipy.interpolate.PchipInterpolator`` inside the data range.
"""

from __future__ import annotations

import numpy as np


def _slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes at the knots: weighted harmonic means, 0 at local extrema."""
    h = np.diff(x)
    delta = np.diff(y) / h
    n = x.size
    slopes = np.zeros(n)
    if n == 2:
        slopes[:] = delta[0]
        return slopes
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    same_sign = (delta[:-1] * delta[1:]) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    slopes[1:-1] = np.where(same_sign, harmonic, 0.0)
    for end, (h0, h1, d0, d1) in ((0, (h[0], h[1], delta[0], delta[1])),
                                  (-1, (h[-1], h[-2], delta[-1], delta[-2]))):
        # the three-point end condition of scipy's PCHIP, kept monotone
        slope = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
        if np.sign(slope) != np.sign(d0):
            slope = 0.0
        elif np.sign(d0) != np.sign(d1) and abs(slope) > abs(3 * d0):
            slope = 3 * d0
        slopes[end] = slope
    return slopes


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
    knots, knot_values, knot_slopes, intervals, flats, firsts, lasts = ([] for _ in range(7))
    base = 0
    for (x, y), xq in zip(curves, queries):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.size < 2 or x.shape != y.shape or np.any(np.diff(x) <= 0):
            raise ValueError("monotone_cubic needs >= 2 strictly increasing knots with one value "
                             "each")
        flat = np.asarray(xq, dtype=float).reshape(-1)
        knots.append(x)
        knot_values.append(y)
        knot_slopes.append(_slopes(x, y))
        local = np.clip(np.searchsorted(x, flat, side="right") - 1, 0, x.size - 2)
        intervals.append(local + base)
        flats.append(flat)
        # the first and last knot of each query's curve, for the extrapolation
        firsts.append(np.full(flat.size, base))
        lasts.append(np.full(flat.size, base + x.size - 1))
        base += x.size
    if not knots:
        return np.zeros(0), np.zeros(0)
    x, y, slopes = (np.concatenate(parts) for parts in (knots, knot_values, knot_slopes))
    i, flat = np.concatenate(intervals), np.concatenate(flats)
    first, last = np.concatenate(firsts), np.concatenate(lasts)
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
