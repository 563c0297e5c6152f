"""The numpy.ma-free helpers agree with numpy bit for bit (numpy is the independent oracle)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from laughsynth.arrays import median, percentile, sorted_unique

FINITE = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False)
NON_EMPTY = arrays(np.float64, st.integers(1, 60), elements=FINITE)


@settings(max_examples=300, deadline=None)
@given(arrays(np.int64, st.integers(0, 80), elements=st.integers(-5, 5)))
def test_sorted_unique_is_np_unique(values):
    assert np.array_equal(sorted_unique(values), np.unique(values))


@settings(max_examples=300, deadline=None)
@given(arrays(np.float64, st.integers(0, 80), elements=st.sampled_from([0.04, 0.08, 0.12, 1e-9,
                                                                        2.5, 1e12])))
def test_sorted_unique_of_floats_is_np_unique(values):
    # durations of whole frames: many equal values
    assert np.array_equal(sorted_unique(values), np.unique(values))


@settings(max_examples=300, deadline=None)
@given(NON_EMPTY)
def test_median_is_np_median_to_the_bit(values):
    assert median(values) == float(np.median(values))


def test_median_of_nothing_is_nan():
    assert math.isnan(median(np.zeros(0)))


@settings(max_examples=500, deadline=None)
@given(NON_EMPTY, st.one_of(st.sampled_from([0, 5, 5.0, 25, 50, 95, 99.5, 100]),
                            st.floats(0.0, 100.0)))
def test_percentile_is_np_percentile_to_the_bit(values, q):
    assert percentile(values, q) == float(np.percentile(values, q))


def test_percentile_of_a_known_ramp():
    # 0, 1, ..., 10: the 95th percentile is 9.5, the 5th 0.5 (linear between ranks)
    ramp = np.arange(11.0)[::-1]
    assert percentile(ramp, 95) == 9.5
    assert percentile(ramp, 5) == 0.5
    assert median(ramp) == 5.0
