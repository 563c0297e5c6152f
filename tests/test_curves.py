"""Monotone cubic interpolation against scipy's PCHIP (an independent implementation)."""

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from laughsynth.curves import monotone_cubic, monotone_cubics


@pytest.mark.parametrize("seed", range(6))
def test_matches_scipy_pchip_inside_the_knots(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    x = np.cumsum(rng.uniform(0.05, 1.0, n))
    y = rng.normal(size=n) if seed % 2 else np.cumsum(rng.uniform(0, 2, n))
    q = np.linspace(x[0], x[-1], 400)
    values, slopes = monotone_cubic(x, y, q)
    reference = PchipInterpolator(x, y)
    np.testing.assert_allclose(values, reference(q), atol=1e-12)
    np.testing.assert_allclose(slopes, reference.derivative()(q), atol=1e-10)


def test_increasing_data_never_decrease_and_extrapolate_along_the_end_tangents():
    x = np.array([0.0, 0.1, 0.5, 0.6, 2.0])
    y = np.array([0.0, 1.0, 1.1, 3.0, 3.2])
    q = np.linspace(-1.0, 3.0, 2001)
    values, slopes = monotone_cubic(x, y, q)
    assert np.all(np.diff(values) >= -1e-12) and np.all(slopes >= 0)
    inside = (q >= 0) & (q <= 2)
    assert values[inside].min() >= 0 and values[inside].max() <= 3.2
    np.testing.assert_allclose(np.diff(values[q > 2.0]), np.diff(values[q > 2.0])[0])


def test_bad_knots_are_refused():
    with pytest.raises(ValueError):
        monotone_cubic([0.0, 0.0], [1.0, 2.0], [0.5])
    with pytest.raises(ValueError):
        monotone_cubic([0.0], [1.0], [0.5])


def test_many_curves_at_once_each_match_scipy_pchip_and_extrapolate_from_their_own_ends():
    rng = np.random.default_rng(9)
    curves, queries, expected = [], [], []
    for k in range(12):
        n = int(rng.integers(2, 8))
        x = np.cumsum(rng.uniform(0.05, 1.0, n)) + 10 * k  # the curves' knots overlap
        y = rng.normal(size=n)
        q = np.linspace(x[0], x[-1], int(rng.integers(0, 40)))  # some curves have no query
        reference = PchipInterpolator(x, y)
        curves.append((x, y))
        queries.append(np.concatenate([q, [x[0] - 1.0, x[-1] + 2.0]]))
        expected.append(np.concatenate([reference(q), [y[0] - reference(x[0], 1),
                                                        y[-1] + 2.0 * reference(x[-1], 1)]]))
    values, _ = monotone_cubics(curves, queries)
    np.testing.assert_allclose(values, np.concatenate(expected), atol=1e-10)
