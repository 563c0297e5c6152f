"""Roots of smooth scalar functions: a bracketed refinement and a first-crossing search.

The rhythmic model needs two kinds of root (paper §3.3.1): the shoulders' lowest pose (a root of
v', bracketed by a sign change on a fine grid) and the torso's first zero crossing after it.
Both functions take ``func`` in vectorized form: it maps a 1-D float array of abscissae to an
array of the same length (the curves are numpy expressions, and the grid search evaluates many
points at once).
"""

from __future__ import annotations

import math

import numpy as np

#: Width below which a bracket counts as converged (in the abscissa's unit; seconds here).
BRACKET_TOLERANCE = 1e-13
#: A function value this small counts as a root.
VALUE_TOLERANCE = 1e-15
#: Iterations after which :func:`false_position` returns its best end (never reached on the
#: smooth curves it is used on: they take about 10).
MAX_ITERATIONS = 100


def false_position(func, low: float, high: float, f_low: float) -> float:
    """A root of ``func`` in [low, high], given that ``func`` changes sign there.

    Illinois false position: each step takes the secant through the bracket's ends, so it
    converges superlinearly on smooth functions (about 10 evaluations instead of bisection's
    40), while the bracket always holds the root, as in bisection. When the same end is kept
    twice in a row, its stored value is halved so that end moves too (the Illinois rule, which
    keeps plain false position from stalling on a convex function). A secant point outside the
    open bracket (rounding) is replaced by the midpoint.

    Parameters
    ----------
    func : callable
        Vectorized: ``func(np.array([x]))[0]`` is the value at ``x``.
    low, high : float
        The bracket, ``low < high``.
    f_low : float
        ``func`` at ``low`` (the caller has it from its grid); of the opposite sign to the value
        at ``high``, or 0.

    Returns
    -------
    float
        A point of [low, high] where ``func`` is 0, or the bracket end with the smaller
        ``|func|`` once the bracket is narrower than :data:`BRACKET_TOLERANCE` (or two float
        spacings at the bracket, when wider) or a value is below :data:`VALUE_TOLERANCE`.
    """
    f_high = float(func(np.array([high]))[0])
    if f_high == 0.0:
        return high
    # Far from 0 (an episode an hour into a render) neighbouring floats lie further apart than
    # BRACKET_TOLERANCE: two of their spacings is the narrowest bracket there can be.
    tolerance = max(BRACKET_TOLERANCE, 2.0 * math.ulp(max(abs(low), abs(high))))
    side = 0
    for _ in range(MAX_ITERATIONS):
        mid = (low * f_high - high * f_low) / (f_high - f_low)
        if not low < mid < high:
            mid = 0.5 * (low + high)
        f_mid = float(func(np.array([mid]))[0])
        if f_mid == 0.0:
            return mid
        if (f_mid < 0) == (f_low < 0):
            low, f_low = mid, f_mid
            if side == -1:
                f_high *= 0.5
            side = -1
        else:
            high, f_high = mid, f_mid
            if side == 1:
                f_low *= 0.5
            side = 1
        if high - low < tolerance or abs(f_mid) < VALUE_TOLERANCE:
            break
    return low if abs(f_low) <= abs(f_high) else high


def first_root(func, start: float, stop: float, step: float) -> float:
    """The first zero crossing of ``func`` on [start, stop], or inf when there is none.

    ``func`` is sampled on an even grid no coarser than ``step`` (at least 2 points); the first
    grid interval whose ends differ in sign (or the first grid point where ``func`` is exactly 0)
    brackets the root, which :func:`false_position` then refines. A pair of roots closer together
    than the grid step can be missed: choose ``step`` well below the function's shortest period.

    Parameters
    ----------
    func : callable
        Vectorized: maps a 1-D array of abscissae to the values there.
    start, stop : float
        The interval searched; an empty one (``stop <= start``) has no root.
    step : float
        Largest grid spacing, > 0.

    Returns
    -------
    float
        The root, or ``math.inf``.
    """
    if not stop > start:
        return math.inf
    n = max(2, int(math.ceil((stop - start) / step)) + 1)
    grid = np.linspace(start, stop, n)
    values = func(grid)
    if values[0] == 0.0:
        return float(grid[0])
    signs = np.signbit(values)
    changes = np.nonzero((signs[1:] != signs[:-1]) | (values[1:] == 0.0))[0]
    if changes.size == 0:
        return math.inf
    i = int(changes[0])
    if values[i + 1] == 0.0:
        return float(grid[i + 1])
    return false_position(func, float(grid[i]), float(grid[i + 1]), float(values[i]))
