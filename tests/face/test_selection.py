"""Unit selection of the upper face: search optimality, costs, weights, ties, bad input."""

from __future__ import annotations

import inspect
import itertools

import numpy as np
import pytest
from segment_db import FRIC, SIL, A, E, make_db

from laughsynth.bundle import UnitSelectionOptions
from laughsynth.errors import InputError
from laughsynth.face import selection
from laughsynth.face.concatenation import synthesize_upper_face
from laughsynth.face.selection import (
    DEFAULT_CONTINUITY_WEIGHT,
    DEFAULT_DURATION_WEIGHT,
    DEFAULT_MAX_CANDIDATES,
    continuity_cost,
    random_same_class_units,
    select_units,
    selection_cost,
)
from laughsynth.phonemes import PHONEME_INDEX


def independent_cost(frames_list, durations, classes_unused, chosen, targets, w_dur, w_cont):
    """Total cost recomputed from the raw segments (std scales computed here)."""
    all_frames = np.vstack(frames_list)
    std = all_frames.std(axis=0)
    scale = np.where(std > 1e-9, std, 1.0)
    total = w_dur * sum(abs(durations[c] - d) for c, d in zip(chosen, targets))
    for p, c in zip(chosen[:-1], chosen[1:]):
        total += w_cont * np.sqrt(np.sum(((frames_list[p][-1] - frames_list[c][0]) / scale) ** 2))
    return total


def random_problem(rng, n_segments=24, n_classes=3, d=3, n_targets=7):
    frames_list = [rng.normal(size=(int(rng.integers(2, 9)), d)) * rng.uniform(0.5, 3, d)
                   for _ in range(n_segments)]
    classes = np.array([1 + i % n_classes for i in range(n_segments)])
    durations = rng.uniform(0.05, 0.4, n_segments)
    db = make_db(frames_list, classes, durations=durations)
    targets_c = rng.integers(1, n_classes + 1, n_targets)
    targets_d = rng.uniform(0.05, 0.4, n_targets)
    return db, frames_list, classes, durations, targets_c, targets_d


# -- search ---------------------------------------------------------------------------------------
def test_dp_finds_the_known_optimum_where_greedy_does_not():
    # step 0 (fricative): seg 0 matches the duration but ends at 0; seg 1 is 0.04 s off but ends
    # at 10, exactly where the only vowel (seg 2) starts. Cheapest path: 1 -> 2 (cost 10 * 0.04
    # with the default weights), against 0 -> 2 (a jump of 10 / std 5 = 2).
    segments = [[[0.0], [0.0]], [[0.0], [10.0]], [[10.0], [10.0]]]
    db = make_db(segments, [FRIC, FRIC, A], durations=[0.20, 0.24, 0.30])
    targets = (["fricative", "a"], [0.20, 0.30])
    assert list(select_units(db, *targets, method="dp", max_candidates=None)) == [1, 2]
    assert list(select_units(db, *targets, method="greedy", max_candidates=None)) == [0, 2]


def test_dp_never_worse_than_greedy_on_random_problems():
    rng = np.random.default_rng(1)
    strictly_better = 0
    for _ in range(200):
        db, frames_list, classes, durations, tc, td = random_problem(rng)
        w_dur, w_cont = rng.uniform(0, 5), rng.uniform(0, 2)
        costs = {}
        for method in ("dp", "greedy"):
            chosen = select_units(db, tc, td, method=method, duration_weight=w_dur,
                                  continuity_weight=w_cont, max_candidates=None, seed=3)
            assert all(classes[c] == t for c, t in zip(chosen, tc))  # same class as the target
            costs[method] = independent_cost(frames_list, durations, classes, chosen, td,
                                             w_dur, w_cont)
        assert costs["dp"] <= costs["greedy"] + 1e-9
        strictly_better += costs["dp"] < costs["greedy"] - 1e-9
    assert strictly_better > 20  # the comparison is not vacuous


@pytest.mark.parametrize("weights", [(1.0, 1.0), (0.0, 1.0), (3.0, 0.5)])
def test_dp_equals_brute_force_minimum(weights):
    rng = np.random.default_rng(7)
    w_dur, w_cont = weights
    for _ in range(25):
        db, frames_list, classes, durations, tc, td = random_problem(
            rng, n_segments=9, n_classes=3, n_targets=4)
        chosen = select_units(db, tc, td, duration_weight=w_dur, continuity_weight=w_cont,
                              max_candidates=None)
        pools = [np.flatnonzero(classes == t) for t in tc]
        brute = min(independent_cost(frames_list, durations, classes, path, td, w_dur, w_cont)
                    for path in itertools.product(*pools))
        got = independent_cost(frames_list, durations, classes, chosen, td, w_dur, w_cont)
        assert got == pytest.approx(brute, abs=1e-9)


def reference_dp_cost(frames_list, durations, classes, targets_c, targets_d, k, w_dur, w_cont):
    """The minimum total cost over each target's k closest-duration candidates, by a plain
    float64 Viterbi on the raw frames (no ties: the durations are continuous)."""
    all_frames = np.vstack(frames_list)
    std = all_frames.std(axis=0)
    scale = np.where(std > 1e-9, std, 1.0)
    lists = []
    for key, duration in zip(targets_c, targets_d):
        pool = np.flatnonzero(classes == key)
        lists.append(pool[np.argsort(np.abs(durations[pool] - duration))[:k]])
    best = w_dur * np.abs(durations[lists[0]] - targets_d[0])
    for t in range(1, len(lists)):
        ends = np.array([frames_list[p][-1] for p in lists[t - 1]]) / scale
        starts = np.array([frames_list[c][0] for c in lists[t]]) / scale
        jumps = np.sqrt(((ends[:, None, :] - starts[None, :, :]) ** 2).sum(axis=2))
        best = (best[:, None] + w_cont * jumps).min(axis=0) \
            + w_dur * np.abs(durations[lists[t]] - targets_d[t])
    return best.min()


@pytest.mark.parametrize("table", [True, False])
def test_dp_over_many_blocks_reaches_the_reference_minimum(table, monkeypatch):
    # 300 targets cross the DP's blocks of joins; pools of unequal size (one smaller than
    # max_candidates) pad the candidate lists. ``table`` False forces the batched products.
    if not table:
        monkeypatch.setattr(selection._StepCosts, "MAX_TABLE", 0)
    rng = np.random.default_rng(21)
    sizes = {1: 3, 2: 12, 3: 30}
    frames_list, classes = [], []
    for key, size in sizes.items():
        for _ in range(size):
            frames_list.append(rng.normal(size=(int(rng.integers(1, 5)), 4)) * [1, 5, 20, 100])
            classes.append(key)
    classes = np.array(classes)
    durations = rng.uniform(0.05, 0.4, classes.size)
    db = make_db(frames_list, classes, durations=durations)
    targets_c = rng.integers(1, 4, 300)
    targets_d = rng.uniform(0.05, 0.4, 300)
    weights = {"duration_weight": 1.0, "continuity_weight": 1.0}  # both terms matter
    chosen = select_units(db, targets_c, targets_d, max_candidates=8, **weights)
    got = independent_cost(frames_list, durations, classes, chosen, targets_d, 1.0, 1.0)
    minimum = reference_dp_cost(frames_list, durations, classes, targets_c, targets_d, 8,
                                1.0, 1.0)
    # float32 distances: the minimum up to their rounding over 300 joins
    assert got == pytest.approx(minimum, rel=1e-6)
    greedy = select_units(db, targets_c, targets_d, max_candidates=8, method="greedy",
                          **weights)
    assert independent_cost(frames_list, durations, classes, greedy, targets_d, 1.0, 1.0) \
        > minimum * 1.01  # not a problem the duration or the next join alone decides


def test_tie_breaking_does_not_depend_on_how_many_phonemes_are_sorted_at_once(monkeypatch):
    # durations on a frame grid tie often, so the seeded shuffles decide; each phoneme must get
    # its own shuffle in phoneme order whatever the chunking of the sort
    rng = np.random.default_rng(8)
    db, *_ = random_problem(rng, n_segments=30, n_targets=1)
    db.durations_s[:] = np.round(db.durations_s * 10) / 10
    targets_c, targets_d = rng.integers(1, 4, 40), np.round(rng.uniform(0.1, 0.4, 40), 1)
    whole = select_units(db, targets_c, targets_d, max_candidates=4, seed=5)
    monkeypatch.setattr(selection, "_SORT_CHUNK", 3)
    assert np.array_equal(select_units(db, targets_c, targets_d, max_candidates=4, seed=5), whole)


@pytest.mark.parametrize("max_candidates, n_segments, frame_grid", [
    # pools of 30 segments with 4 durations: many ties, and rows long enough that an unstable
    # sort would reorder them (numpy sorts rows under 16 by insertion, which is stable)
    (1, 90, True), (4, 90, True), (11, 90, True), (None, 90, True),
    # over 256 distinct durations in a pool: ranks of 16 bits, not 8
    (40, 900, False), (None, 900, False)])
def test_candidate_lists_are_each_pools_seeded_permutation_stably_sorted(
        max_candidates, n_segments, frame_grid):
    # the definition, one phoneme at a time: its pool permuted by the seeded stream's next
    # permutation (drawn in phoneme order), stably sorted by duration cost, the first K kept
    rng = np.random.default_rng(11)
    db, *_ = random_problem(rng, n_segments=n_segments, n_targets=1)
    if frame_grid:
        db.durations_s[:] = np.round(db.durations_s * 10) / 10  # many ties
    targets_c, targets_d = rng.integers(1, 4, 25), np.round(rng.uniform(0.1, 0.4, 25), 1)
    candidates, costs, counts = selection._candidate_lists(
        db, targets_c, targets_d, max_candidates, np.random.default_rng(7))
    stream = np.random.default_rng(7)
    for t, (key, duration) in enumerate(zip(targets_c, targets_d)):
        pool = db.candidates(int(key))
        shuffled = pool[stream.permutation(pool.size)]
        pool_costs = np.abs(db.durations_s[shuffled] - duration)
        order = np.argsort(pool_costs, kind="stable")[:max_candidates]
        assert counts[t] == order.size
        assert np.array_equal(candidates[t, :counts[t]], shuffled[order])
        assert np.array_equal(costs[t, :counts[t]], pool_costs[order])
        assert np.all(np.isinf(costs[t, counts[t]:]))


def test_join_distances_are_the_euclidean_distances_of_the_scaled_frames():
    rng = np.random.default_rng(4)
    db, *_ = random_problem(rng, n_segments=40, d=5)
    previous, following = rng.integers(0, 40, 7), rng.integers(0, 40, 6)
    direct = np.sqrt(((db.end_frames[previous][:, None, :]
                       - db.start_frames[following][None, :, :]) ** 2).sum(axis=2))
    # each scaled value moves by at most half a step of the grid, so a distance by at most
    # sqrt(d) steps; the grid is fine (here about 2e-7)
    step = 2.0 ** -selection._ExactFrames(db).shift
    assert step < 1e-6
    np.testing.assert_allclose(continuity_cost(db, previous, following), direct, rtol=0,
                               atol=np.sqrt(db.n_params) * step)


def _shipped_upper_face():
    import dataclasses

    from laughsynth.bundle import load_model

    # a copy with its own (empty) selection cache: the tests below make their own tables
    return dataclasses.replace(load_model(None).upper_face)


def test_a_joins_distance_has_the_same_bits_however_its_product_is_made():
    # A BLAS product's rounding depends on its blocking, its threads and where a pair sits in
    # it; the join distances must not, or a batch worker (one BLAS thread) and a fresh render
    # could choose differently on a near tie.
    from threadpoolctl import threadpool_limits

    db = _shipped_upper_face()
    frames = selection._ExactFrames(db)
    everything = np.arange(db.n_segments)
    table = frames.distances(everything, everything, dtype=np.float32)
    rng = np.random.default_rng(5)
    shuffled = rng.permutation(db.n_segments)[:900]
    with threadpool_limits(1):
        one_thread = frames.distances(everything, everything, dtype=np.float32)
        other_places = frames.distances(shuffled, shuffled, dtype=np.float32)
    np.testing.assert_array_equal(one_thread, table)
    np.testing.assert_array_equal(other_places, table[np.ix_(shuffled, shuffled)])
    previous, following = rng.integers(0, db.n_segments, (2, 40, 100))
    blocks = frames.distances(previous, following, following_first=True, dtype=np.float32)
    np.testing.assert_array_equal(blocks, table[previous[:, None, :], following[:, :, None]])
    np.testing.assert_array_equal(continuity_cost(db, previous[0], following[0]).astype(
        np.float32), table[np.ix_(previous[0], following[0])])


@pytest.mark.parametrize("n_targets", [20, 70])
def test_a_search_chooses_the_same_with_or_without_a_kept_table(n_targets, monkeypatch):
    # In a fresh process a short search computes its joins in blocks (20 phonemes) or in a
    # table of its own segments (70, a guffaw's size); once a longer laugh has left the table
    # of every segment in the cache, both gather from that one.
    rng = np.random.default_rng(6)
    db = _shipped_upper_face()
    keys = np.array(sorted(set(db.class_keys.tolist())))
    classes = rng.choice(keys, n_targets)
    durations = rng.choice(db.durations_s, n_targets)
    fresh = [select_units(db, classes, durations, seed=seed) for seed in range(4)]
    assert "join table" not in db.selection_cache
    select_units(db, rng.choice(keys, 600), rng.choice(db.durations_s, 600))  # keeps a table
    assert "join table" in db.selection_cache
    computed = []
    original = selection._ExactFrames.distances
    monkeypatch.setattr(selection._ExactFrames, "distances",
                        lambda self, *a, **k: computed.append(1) or original(self, *a, **k))
    for seed in range(4):
        np.testing.assert_array_equal(select_units(db, classes, durations, seed=seed),
                                      fresh[seed])
    assert not computed  # the kept table served every search: no distance computed again


def test_continuity_weight_zero_picks_closest_duration():
    rng = np.random.default_rng(2)
    db, _, classes, durations, tc, td = random_problem(rng, n_targets=12)
    chosen = select_units(db, tc, td, continuity_weight=0.0, max_candidates=None)
    for c, t, d in zip(chosen, tc, td):
        pool = np.flatnonzero(classes == t)
        assert c == pool[np.argmin(np.abs(durations[pool] - d))]


def test_duration_weight_zero_ignores_durations():
    # two vowels equal at the join, one with a wildly wrong duration: continuity alone decides
    segments = [[[0.0], [5.0]], [[5.0], [1.0]], [[-7.0], [0.0]]]
    db = make_db(segments, [FRIC, A, A], durations=[0.2, 3.0, 0.2])
    targets = (["fricative", "a"], [0.2, 0.2])
    assert list(select_units(db, *targets, duration_weight=0.0))[1] == 1
    assert list(select_units(db, *targets, duration_weight=1.0, continuity_weight=0.0))[1] == 2


def test_continuity_cost_is_scale_aware():
    # column 0 is a head angle (1e-5 rad, std ~ 10000), column 1 a brow (FAPU, std ~ 10).
    rng = np.random.default_rng(0)
    filler = [np.column_stack([rng.normal(0, 1e4, 6), rng.normal(0, 10, 6)]) for _ in range(6)]
    prev = [[0.0, 0.0], [0.0, 0.0]]
    head_off = [[1000.0, 0.0], [1000.0, 0.0]]  # 0.1 head std away
    brow_off = [[0.0, 50.0], [0.0, 50.0]]  # 5 brow std away (but 20x fewer raw units)
    db = make_db([prev, head_off, brow_off, *filler], [FRIC, A, A] + [SIL] * 6,
                 param_ids=(48, 31))
    chosen = select_units(db, ["fricative", "a"], [0.08, 0.08], max_candidates=None)
    assert chosen[1] == 1


def test_max_candidates_keeps_best_by_duration():
    segments = [[[float(i)], [float(i)]] for i in range(10)]
    durations = np.linspace(0.1, 1.0, 10)
    db = make_db(segments, [A] * 10, durations=durations)
    # only the 3 durations closest to 1.0 s (segments 7, 8, 9) stay candidates
    chosen = select_units(db, ["a", "a"], [1.0, 1.0], duration_weight=0.0, max_candidates=3)
    assert set(chosen) <= {7, 8, 9}
    assert DEFAULT_MAX_CANDIDATES == 100


def test_ties_broken_by_seed():
    segments = [[[0.0], [0.0]] for _ in range(8)]
    db = make_db(segments, [A] * 8)
    picks = {tuple(select_units(db, ["a"] * 3, [0.08] * 3, seed=s)) for s in range(10)}
    assert len(picks) > 1
    again = select_units(db, ["a"] * 3, [0.08] * 3, seed=4)
    assert tuple(again) == tuple(select_units(db, ["a"] * 3, [0.08] * 3, seed=4))


def test_select_units_rejects_bad_input():
    db = make_db([[[0.0], [0.0]]], [A])
    with pytest.raises(InputError):
        select_units(db, ["a"], [0.1, 0.2])
    with pytest.raises(InputError):
        select_units(db, ["zz"], [0.1])
    with pytest.raises(InputError):
        select_units(db, [15], [0.1])
    with pytest.raises(InputError):
        select_units(db, ["a"], [0.0])
    with pytest.raises(InputError):
        select_units(db, ["a"], [0.1], method="beam")
    with pytest.raises(InputError):
        select_units(db, ["a"], [0.1], duration_weight=-1)


@pytest.mark.parametrize("classes", [[None], [float("nan")], [float("inf")], [2.5], [0]])
def test_select_units_refuses_classes_that_are_not_class_indices(classes):
    db = make_db([[[0.0], [0.0]]], [A])
    with pytest.raises(InputError, match="position 0"):
        select_units(db, classes, [0.1])


@pytest.mark.parametrize("option", [
    {"duration_weight": "1"}, {"continuity_weight": float("nan")}, {"duration_weight": True},
    {"max_candidates": 0}, {"max_candidates": 1.5}, {"max_candidates": True}, {"method": 3},
])
def test_select_units_refuses_bad_options(option):
    db = make_db([[[0.0], [0.0]]], [A])
    name = next(iter(option))
    with pytest.raises(InputError, match=name):
        select_units(db, ["a"], [0.1], **option)


def test_random_same_class_units():
    segments = [[[float(i)], [float(i)]] for i in range(12)]
    classes = [A, E, FRIC] * 4
    db = make_db(segments, classes)
    targets = ["a", "e", "fricative", "a"] * 5
    chosen = random_same_class_units(db, targets, 5)
    assert [classes[c] for c in chosen] == [PHONEME_INDEX[t] for t in targets]
    assert list(chosen) == list(random_same_class_units(db, targets, np.random.default_rng(5)))
    assert len(set(chosen[::4])) > 1  # it does vary


# -- default weights ------------------------------------------------------------------------------
def test_default_weights_are_the_trained_bundles_weights():
    assert (DEFAULT_DURATION_WEIGHT, DEFAULT_CONTINUITY_WEIGHT) == (10.0, 1.0)
    assert UnitSelectionOptions().duration_weight == DEFAULT_DURATION_WEIGHT
    assert UnitSelectionOptions().continuity_weight == DEFAULT_CONTINUITY_WEIGHT
    for function in (select_units, selection_cost, synthesize_upper_face):
        parameters = inspect.signature(function).parameters
        assert parameters["duration_weight"].default == DEFAULT_DURATION_WEIGHT
        assert parameters["continuity_weight"].default == DEFAULT_CONTINUITY_WEIGHT


def test_default_duration_weight_makes_a_tenth_of_a_second_count():
    # After a fricative ending at 0, vowel 1 starts at 0 (no jump) but lasts 0.1 s too long;
    # vowel 2 lasts exactly the target but starts 0.6 away (0.76 scaled units: the silences
    # fix the scale). Equal weights: 0.1 s < 0.76, the jump decides against vowel 2; weight 10:
    # 1.0 > 0.76, the duration does.
    frames = [[[0.0], [0.0]], [[0.0], [0.0]], [[0.6], [0.6]]] + [[[-1.0], [1.0]]] * 4
    durations = [0.2, 0.3, 0.2] + [0.08] * 4
    db = make_db(frames, [FRIC, A, A] + [SIL] * 4, durations=durations)
    targets = (["fricative", "a"], [0.2, 0.2])
    jump = 0.6 / np.std(np.vstack(frames))
    assert 0.1 < jump < 1.0
    assert list(select_units(db, *targets)) == [0, 2]
    assert list(select_units(db, *targets, duration_weight=1.0)) == [0, 1]
    assert selection_cost(db, [0, 2], targets[1]) == pytest.approx(jump)
    assert selection_cost(db, [0, 1], targets[1]) == pytest.approx(10 * 0.1)
