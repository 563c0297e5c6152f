"""Array helpers shared by every layer.

``np.unique``, ``np.median`` and ``np.percentile`` import ``numpy.ma`` on their first call (about
12 ms here, a twentieth of a whole ``laughsynth render`` process: ``python -X importtime -c
"import numpy.ma"`` shows it). The render path uses these instead;
each gives numpy's result bit for bit on the arrays it takes (tests/test_arrays.py checks them
against numpy).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sorted_unique", "median", "percentile"]


def sorted_unique(values) -> np.ndarray:
    """The distinct values of an array of integers or NaN-free floats, sorted
    (``np.unique(values)`` for those).

    Sorts, then keeps the first of each run of equal values.

    Parameters
    ----------
    values : array_like of int, or of float without NaN
        Any shape (flattened).

    Returns
    -------
    ndarray, shape (n_distinct,)
    """
    ordered = np.sort(np.asarray(values).reshape(-1))
    if ordered.size == 0:
        return ordered
    first = np.empty(ordered.size, dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return ordered[first]


def _sorted_floats(values) -> np.ndarray:
    return np.sort(np.asarray(values, dtype=np.float64).reshape(-1))


def median(values) -> float:
    """The median of a float array without NaN (``np.median``): the middle value, or the mean
    ``(a + b) / 2`` of the two middle values; NaN for an empty array (numpy also warns).

    Parameters
    ----------
    values : array_like of float
        Any shape (flattened); no NaN.
    """
    ordered = _sorted_floats(values)
    n = ordered.size
    if n == 0:
        return float("nan")
    if n % 2:
        return float(ordered[n // 2])
    return float((ordered[n // 2 - 1] + ordered[n // 2]) / 2.0)


def percentile(values, q: float) -> float:
    """The ``q``-th percentile of a non-empty float array without NaN, by linear interpolation
    between the closest ranks (``np.percentile``'s default method, Hyndman & Fan's 7th).

    Parameters
    ----------
    values : array_like of float
        Any shape (flattened); no NaN; at least one value.
    q : float
        Percentile in [0, 100].
    """
    ordered = _sorted_floats(values)
    n = ordered.size
    if n == 0:
        raise ValueError("percentile of an empty array")
    if not 0.0 <= q <= 100.0:
        raise ValueError(f"percentile must lie in [0, 100], not {q!r}")
    # numpy's order of operations, so that the result is the same to the last bit
    virtual = (n - 1) * np.true_divide(q, 100)
    if virtual >= n - 1:
        below = above = n - 1
    else:
        below = int(np.floor(virtual))
        above = below + 1
    gamma = float(virtual - (-1 if virtual >= n - 1 else below))
    low, high = ordered[below], ordered[above]
    difference = high - low
    if gamma >= 0.5:
        return float(high - difference * (1 - gamma))
    return float(low + difference * gamma)
