"""Choosing one captured segment per target phoneme: the costs and the search (paper §4.1, SPEC §4).

Costs of choosing candidate segment ``c`` for target phoneme ``t`` after segment ``p``:

* duration cost ``|d_c - d_t|`` in seconds;
* continuity cost ``|| (end_p - start_c) / scales ||`` (Euclidean), where ``end_p`` is the last
  frame of ``p``, ``start_c`` the first frame of ``c`` (file units) and ``scales`` the standard
  deviation of every parameter over all frames of the database. Dividing by it makes the cost
  dimensionless, so head angles (1e-5 rad, thousands) do not drown brows and eyelids (FAPU counts,
  tens to hundreds). A parameter that never moves gets scale 1 (it adds nothing anyway).

The scaled frames are computed on a fine grid (:class:`_ExactFrames`: the nearest multiple of a
power of two, 2**-20 or about 1e-6 of a standard deviation for the shipped model) on which every
join's squared distance is an exact sum of integers in float64: however a matrix product orders or
splits its sums (its blocking, its threads, the position of the pair in the product), it gets
the same bits. So a search chooses the same segments in a fresh process, in a batch worker with
one BLAS thread and on a machine with sixteen cores.

The total cost of a sequence is ``duration_weight * sum(duration costs) + continuity_weight *
sum(continuity costs)``; the first unit has no continuity cost (nothing precedes it). The default
weights are :data:`DEFAULT_DURATION_WEIGHT` = 10 and :data:`DEFAULT_CONTINUITY_WEIGHT` = 1, the
values trained bundles store (see :data:`DEFAULT_DURATION_WEIGHT` for why).

Search: ``method="dp"`` (default) runs a Viterbi search over the whole sequence (state = candidate,
node cost = duration cost, transition cost = continuity cost) and returns the global minimum of the
total cost; ``method="greedy"`` is the paper's left-to-right choice of the cheapest next unit. The
DP costs O(T K^2) for T phonemes and K candidates per phoneme, so each phoneme keeps only the
``max_candidates`` candidates (default :data:`DEFAULT_MAX_CANDIDATES` = 100) with the smallest
duration cost; both methods search the same candidate lists, so the DP total is never above the
greedy one. Equal costs are broken by a seeded random order of the candidates (``seed``), so a
database with many equally long segments does not replay the same one every time.
"""

from __future__ import annotations

import numpy as np

from ..arrays import sorted_unique
from ..validation import check_choice, check_integer, check_nonnegative
from .segments import SegmentDatabase, class_indices, target_durations

__all__ = [
    "DEFAULT_MAX_CANDIDATES",
    "DEFAULT_DURATION_WEIGHT",
    "DEFAULT_CONTINUITY_WEIGHT",
    "duration_cost",
    "continuity_cost",
    "selection_cost",
    "select_units",
    "random_same_class_units",
]

#: Candidates kept per phoneme (the K best by duration cost) before the O(T K^2) search.
DEFAULT_MAX_CANDIDATES = 100
#: Weight of the duration cost (per second of mismatch). The continuity cost is dimensionless and
#: runs to a few units between unrelated frames, while a duration mismatch is of the order of
#: 0.1 s: with equal weights the duration term would barely count. A weight of 10 brings both
#: terms to the same order so that both matter. Trained bundles store the same value
#: (``laughsynth.bundle.UnitSelectionOptions``), so the API and the shipped model agree.
DEFAULT_DURATION_WEIGHT = 10.0
#: Weight of the (dimensionless, scaled) continuity cost.
DEFAULT_CONTINUITY_WEIGHT = 1.0


# -- costs ----------------------------------------------------------------------------------------
def duration_cost(db: SegmentDatabase, candidates, target_duration_s: float) -> np.ndarray:
    """``|d_cand - d_target|`` in seconds for every candidate index."""
    return np.abs(db.durations_s[np.asarray(candidates, dtype=np.int64)] - float(target_duration_s))


def continuity_cost(db: SegmentDatabase, previous, candidates) -> np.ndarray:
    """Scaled Euclidean distance from the end of each ``previous`` segment to the start of each
    candidate, shape (len(previous), len(candidates)); dimensionless (see
    :attr:`SegmentDatabase.scales`), on the exact grid of the module docstring (within about
    1e-6 of the distance of the unrounded frames)."""
    frames = _ExactFrames.of(db)
    previous = np.atleast_1d(np.asarray(previous, dtype=np.int64))
    candidates = np.atleast_1d(np.asarray(candidates, dtype=np.int64))
    return frames.distances(previous, candidates)


class _ExactFrames:
    """The database's scaled end and start frames as integers times a power of two.

    Each scaled value is rounded to the nearest multiple of ``2**-shift``, the finest step at
    which every integer stays within ``sqrt(2**53 / (4 d))`` in magnitude (d parameters): then
    ``|e|^2``, ``|s|^2``, ``e . s`` and ``|e|^2 + |s|^2 - 2 e . s`` are integers below ``2**53``,
    which float64 holds exactly, so every partial sum of any matrix product is exact and the
    squared distance of a pair does not depend on how the product was computed. The distance is
    its square root (correctly rounded, as IEEE 754 requires) times ``2**-shift`` (exact).
    """

    def __init__(self, db: SegmentDatabase):
        ends, starts = db.end_frames, db.start_frames
        largest = max(float(np.max(np.abs(ends), initial=0.0)),
                      float(np.max(np.abs(starts), initial=0.0)))
        # less one: rounding may carry a value half a step past the largest
        bound = np.sqrt(2.0**53 / (4 * max(db.n_params, 1))) - 1.0
        # the finest power-of-two step that keeps every value's integer within the bound
        self.shift = int(np.floor(np.log2(bound / largest))) if largest > 0 else 0
        # times a power of two: exact (a multiplication, faster than np.ldexp)
        self.step = 2.0 ** -self.shift
        self.ends = np.rint(ends * 2.0**self.shift)
        self.starts = np.rint(starts * 2.0**self.shift)
        self.end_sq = np.einsum("ij,ij->i", self.ends, self.ends)
        self.start_sq = np.einsum("ij,ij->i", self.starts, self.starts)
        for array in (self.ends, self.starts, self.end_sq, self.start_sq):
            array.flags.writeable = False

    @classmethod
    def of(cls, db: SegmentDatabase) -> _ExactFrames:
        """The database's exact frames, made once and kept in its selection cache."""
        cache = getattr(db, "selection_cache", None)
        frames = None if cache is None else cache.get("exact frames")
        if frames is None:
            frames = cls(db)
            if cache is not None:
                cache["exact frames"] = frames
        return frames

    def distances(self, previous, following, *, following_first: bool = False,
                  dtype=np.float64) -> np.ndarray:
        """Distances from the ends of segments ``previous`` (..., P) to the starts of segments
        ``following`` (..., F), shape (..., P, F), or (..., F, P) with ``following_first``
        (made in that orientation: the same exact sums, no transposed copy), as ``dtype``."""
        if following_first:
            rows, rows_sq, columns, columns_sq = self.starts, self.start_sq, self.ends, self.end_sq
            row_index, column_index = following, previous
        else:
            rows, rows_sq, columns, columns_sq = self.ends, self.end_sq, self.starts, self.start_sq
            row_index, column_index = previous, following
        squared = rows_sq[row_index][..., :, None] + columns_sq[column_index][..., None, :]
        products = np.matmul(rows[row_index], np.swapaxes(columns[column_index], -1, -2))
        products *= 2.0  # in place: a fresh array of a block's size costs its page faults
        squared -= products  # exact: |e - s|^2 as an integer, never below 0
        np.sqrt(squared, out=squared)
        squared *= self.step  # a power of two: exact
        return squared.astype(dtype, copy=False)


def selection_cost(
    db: SegmentDatabase,
    chosen,
    target_durations_s,
    duration_weight: float = DEFAULT_DURATION_WEIGHT,
    continuity_weight: float = DEFAULT_CONTINUITY_WEIGHT,
) -> float:
    """Total cost of a chosen sequence of segment indices (the quantity the DP minimizes).

    Parameters
    ----------
    db : SegmentDatabase
    chosen : array of int, shape (T,)
        Segment indices.
    target_durations_s : array, shape (T,)
        Target durations in seconds (> 0).
    duration_weight, continuity_weight : float
        Weights (>= 0) of the duration cost (per second) and of the scaled continuity cost.

    Returns
    -------
    float
        ``duration_weight * sum |d_chosen - d_target| + continuity_weight * sum of the scaled
        distances across the joins``.
    """
    chosen = np.asarray(chosen, dtype=np.int64).reshape(-1)
    durations = target_durations(target_durations_s, chosen.shape[0])
    duration_weight = check_nonnegative(duration_weight, "duration_weight")
    continuity_weight = check_nonnegative(continuity_weight, "continuity_weight")
    total = duration_weight * float(np.sum(np.abs(db.durations_s[chosen] - durations)))
    if chosen.shape[0] > 1:
        steps = db.end_frames[chosen[:-1]] - db.start_frames[chosen[1:]]
        total += continuity_weight * float(np.sum(np.linalg.norm(steps, axis=1)))
    return total


# -- selection ------------------------------------------------------------------------------------
#: Targets whose K x K distance matrices the DP computes in one batched matrix product: large
#: enough that the per-call overhead of numpy no longer dominates (K = 100, d = 19: one product
#: per target cost more in overhead than in arithmetic).
_DP_BLOCK = 128
#: Targets whose join costs the DP gathers at a time from a table: 16 x 100 x 100 float32
#: (640 kB) stay in this machine's L2 cache (1 MB a core) until the DP's steps read them; blocks
#: of 32 made the whole search 1.03-1.06x slower, blocks of 128, which leave the cache, 1.8x.
_DP_GATHER_BLOCK = 16
#: Rows of the join table made at a time (their float64 distances: 256 x 4096 x 8 bytes = 8 MiB
#: at most, where the whole table in float64 would double the peak memory of a short render).
_TABLE_ROWS = 256
#: Phonemes whose candidate pools are shuffled and sorted at a time (bounds the memory: 1024 x
#: 438 candidates x 8 bytes = 3.6 MB per array with the shipped model).
_SORT_CHUNK = 1024


def _candidate_lists(db, classes, durations, max_candidates, rng):
    """Per phoneme, the K cheapest candidates by duration cost, as padded arrays.

    Returns ``(candidates, costs, counts)``: ``candidates[t, :counts[t]]`` are phoneme t's
    candidate indices, cheapest first, ``costs`` their duration costs (s); the padding after
    ``counts[t]`` repeats a valid index with cost ``inf``. Each phoneme's pool is shuffled by its
    own seeded permutation, drawn in phoneme order, and a stable sort keeps that order among equal
    costs. The phonemes of one class in a chunk of :data:`_SORT_CHUNK` phonemes are sorted
    together (one row-wise stable sort is the same as one sort per row; the chunks bound the
    memory of the shuffled pools on long inputs).
    """
    pools = {int(key): db.candidates(int(key)) for key in sorted_unique(classes)}
    durations_of = {key: _DistinctDurations(db.durations_s[pool]) for key, pool in pools.items()}
    width = max(pool.shape[0] for pool in pools.values())
    if max_candidates is not None:
        width = min(width, max_candidates)
    n_targets = len(classes)
    candidates = np.zeros((n_targets, width), dtype=np.int64)
    costs = np.full((n_targets, width), np.inf)
    counts = np.empty(n_targets, dtype=np.int64)
    for chunk in range(0, n_targets, _SORT_CHUNK):
        keys = classes[chunk:chunk + _SORT_CHUNK]
        rows_of = {int(key): np.flatnonzero(keys == key) for key in sorted_unique(keys)}
        # row r of orders[key] becomes the permutation of the key's pool for the r-th phoneme of
        # that class: Generator.permutation(n) is arange(n) shuffled, so shuffling the rows in
        # place, in phoneme order, draws the same permutations without a copy of each
        orders = {key: np.tile(np.arange(pools[key].shape[0]), (local.size, 1))
                  for key, local in rows_of.items()}
        slot = np.empty(keys.shape[0], dtype=np.int64)
        for local in rows_of.values():
            slot[local] = np.arange(local.size)
        for key, row in zip(keys.tolist(), slot.tolist()):
            rng.shuffle(orders[key][row])
        for key, local in rows_of.items():
            rows = chunk + local
            order_in_pool = orders[key]
            order, chosen_costs = durations_of[key].stable_cheapest(order_in_pool,
                                                                    durations[rows], width)
            kept = order.shape[1]
            candidates[rows, :kept] = pools[key][np.take_along_axis(order_in_pool, order, axis=1)]
            candidates[rows, kept:] = pools[key][0]
            costs[rows, :kept] = chosen_costs
            counts[rows] = kept
    return candidates, costs, counts


class _DistinctDurations:
    """A candidate pool's durations as a few distinct values: captured segments last whole
    frames, so a pool of hundreds or thousands holds a few dozen durations at most."""

    def __init__(self, durations_s: np.ndarray):
        self.values = sorted_unique(durations_s)
        index = np.searchsorted(self.values, durations_s)  # each duration is one of the values
        # the smallest integers that hold the ranks: numpy sorts 8- and 16-bit ones by radix
        self.rank_dtype = np.uint8 if self.values.size <= 2**8 else \
            np.uint16 if self.values.size <= 2**16 else np.int64
        self.index = index.astype(self.rank_dtype)

    def stable_cheapest(self, shuffled: np.ndarray, targets_s: np.ndarray, k: int):
        """For each row (a target duration and a shuffled order of the pool), the positions in
        that order of its ``min(k, size)`` cheapest segments by ``|d - target|``, the first of
        equal costs first (``np.argsort(costs, axis=1, kind="stable")[:, :k]``), and the costs
        (s) of those segments."""
        # each distinct duration's cost, then its rank among the row's distinct costs (equal
        # costs share a rank): sorting the segments' ranks stably sorts their costs stably
        value_costs = np.abs(self.values[None, :] - targets_s[:, None])
        by_cost = np.argsort(value_costs, axis=1, kind="stable")
        sorted_costs = np.take_along_axis(value_costs, by_cost, axis=1)
        ranks = np.zeros(by_cost.shape, dtype=self.rank_dtype)
        np.cumsum(sorted_costs[:, 1:] != sorted_costs[:, :-1], axis=1, out=ranks[:, 1:])
        value_rank = np.empty_like(ranks)
        np.put_along_axis(value_rank, by_cost, ranks, axis=1)
        values = self.index[shuffled]
        order = np.argsort(np.take_along_axis(value_rank, values, axis=1), axis=1,
                           kind="stable")[:, :k]
        return order, np.take_along_axis(value_costs, np.take_along_axis(values, order, axis=1),
                                         axis=1)


def _greedy_path(db, candidates, costs, counts, w_dur: float, w_cont: float) -> np.ndarray:
    """The paper's search: per phoneme, the cheapest candidate given the previous choice."""
    chosen = np.empty(candidates.shape[0], dtype=np.int64)
    for t in range(candidates.shape[0]):
        cands, dur_costs = candidates[t, :counts[t]], costs[t, :counts[t]]
        total = w_dur * dur_costs
        if t > 0 and w_cont > 0:
            total = total + w_cont * continuity_cost(db, chosen[t - 1], cands)[0]
        chosen[t] = cands[int(np.argmin(total))]
    return chosen


class _StepCosts:
    """``w_cont`` times the scaled distances of the DP's joins, a block of targets at a time,
    shape (B, K_following, K_previous): transposed, so that the DP's minimum over the previous
    candidate runs along the last, contiguous axis.

    When the candidates in use are few enough, the distances between all of them are computed
    once and each block is gathered from that table (the 3600 targets x 100 x 100 candidates of
    100 laughs share the shipped model's 1462 segments: a table of 2.1 million distances against
    36 million in the blocks); otherwise each block is one batched matrix product. When most of
    the database is in use, the table holds all of its segments and is kept in the database's
    :attr:`~laughsynth.face.segments.SegmentDatabase.selection_cache` for the next search (a
    process that renders many laughs with one model makes it once), and a kept table serves
    every later search, however short.

    Both ways compute the distances on the exact grid of :class:`_ExactFrames`, then round them
    to float32: a table, a table of other segments and a block give a pair the same bits, so
    which way a search takes (it depends on the input and on whether a table was kept) does not
    change its choices.
    """

    #: Largest table of distances (segments in use) kept: 4096^2 float32 = 64 MiB.
    MAX_TABLE = 4096

    def __init__(self, db, candidates, w_cont: float):
        self.w_cont = w_cont
        cache = getattr(db, "selection_cache", None)
        self.frames = _ExactFrames.of(db)
        self.candidates = candidates
        self.table = None
        # a kept table serves any search: every way gives a pair the same bits
        kept = None if cache is None else cache.get("join table")
        if kept is None:
            # the segments in use, without sorting the T x K candidates (np.unique would cost
            # more than the table)
            in_use = np.zeros(db.n_segments, dtype=bool)
            in_use[candidates] = True
            used = np.flatnonzero(in_use)
            if used.size > self.MAX_TABLE or \
                    used.size ** 2 > candidates.size * candidates.shape[1]:
                return  # the blocks' own products cost less than a table
            if cache is not None and db.n_segments <= self.MAX_TABLE \
                    and db.n_segments ** 2 <= 2 * used.size ** 2:
                # most segments are in use: the table of all of them, kept with the database,
                # serves this search and every later one
                kept = self._table(db, np.arange(db.n_segments))
                for array in kept[:2]:
                    array.flags.writeable = False  # shared by every later search
                cache["join table"] = kept
        table, position_of, n_table = kept if kept is not None else self._table(db, used)
        self.table = table if w_cont == 1.0 else table * w_cont
        self.n_used = n_table
        self.positions = position_of[candidates]

    def _table(self, db, segments) -> tuple[np.ndarray, np.ndarray, int]:
        """The unweighted join distances between ``segments``: (flat table, each segment's
        position in it, int32, and the table's side)."""
        # Numbered by class, then duration: a phoneme's candidates (the nearest durations in its
        # class) then sit close together in the table, so a block's gather reads a few cache
        # lines per row instead of one per element (the values are the same in any numbering).
        segments = segments[np.lexsort((db.durations_s[segments], db.class_keys[segments]))]
        # table[f, p] = distance of the join from segment segments[p] to segments[f], made
        # _TABLE_ROWS rows at a time: the exact sums are float64, twice the table's bytes
        table = np.empty((segments.size, segments.size), dtype=np.float32)
        for first in range(0, segments.size, _TABLE_ROWS):
            rows = slice(first, first + _TABLE_ROWS)
            table[rows] = self.frames.distances(segments, segments[rows],
                                                following_first=True)
        # int32: the positions are below MAX_TABLE (half the memory of a long input's lists)
        position_of = np.zeros(db.n_segments, dtype=np.int32)
        position_of[segments] = np.arange(segments.size, dtype=np.int32)
        return table.reshape(-1), position_of, segments.size

    def block(self, first: int, stop: int) -> np.ndarray:
        """Join costs into targets ``first`` .. ``stop - 1`` from their predecessors."""
        if self.table is not None:
            # one flat take with an int64 index (faster than a 2-D fancy index, which checks and
            # converts both index arrays per element)
            positions = self.positions[first - 1:stop].astype(np.int64)
            index = (positions[1:] * self.n_used)[:, :, None] + positions[:-1, None, :]
            # mode="wrap": the positions are in the table by construction, and numpy's
            # wrapping loop is faster than its bounds-checking one (the search 1.04x)
            return np.take(self.table, index, mode="wrap")
        distance = self.frames.distances(self.candidates[first - 1:stop - 1],
                                         self.candidates[first:stop], following_first=True,
                                         dtype=np.float32)
        if self.w_cont != 1.0:
            distance *= self.w_cont
        return distance


def _viterbi_path(db, candidates, costs, counts, w_dur: float, w_cont: float) -> np.ndarray:
    """The global minimum of the total cost over the candidate lists (dynamic programming)."""
    n_targets, width = candidates.shape
    padding = np.arange(width)[None, :] >= counts[:, None]
    # the node costs in place of the duration costs (the lists are this search's own); padded
    # states cost inf whatever the weight (0 * inf would be nan)
    node = costs
    node[padding] = 0.0
    node *= w_dur
    node[padding] = np.inf
    del padding
    # best[j] = cheapest total cost of any path ending in candidate j of phoneme t.
    # Join costs in float32 (distances of order 1-10, summed in float64): gathering the K x K
    # matrices is most of the work, and float32 halves the bytes read.
    best = node[0]
    back = np.zeros((n_targets, width), dtype=np.int64)
    step_costs = _StepCosts(db, candidates, w_cont) if w_cont > 0 and n_targets > 1 else None
    through = np.empty((width, width))
    # through[j, arg[j]] as one flat take: a 2-D fancy index costs twice as much per step
    flat_through, row_starts = through.reshape(-1), np.arange(width) * width
    block = _DP_GATHER_BLOCK if step_costs is not None and step_costs.table is not None \
        else _DP_BLOCK
    for first in range(1, n_targets, block):
        stop = min(first + block, n_targets)
        if step_costs is not None:
            steps = step_costs.block(first, stop)
        for t in range(first, stop):
            arg = back[t]
            if step_costs is not None:
                np.add(best, steps[t - first], out=through)
                through.argmin(axis=1, out=arg)
                best = flat_through.take(arg + row_starts)
            else:  # every candidate follows the cheapest previous one
                arg[:] = best.argmin()
                best = best[arg]
            best += node[t]
    path = np.empty(n_targets, dtype=np.int64)
    path[-1] = int(np.argmin(best))
    for t in range(n_targets - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return candidates[np.arange(n_targets), path]


def select_units(
    db: SegmentDatabase,
    target_classes,
    target_durations_s,
    method: str = "dp",
    duration_weight: float = DEFAULT_DURATION_WEIGHT,
    continuity_weight: float = DEFAULT_CONTINUITY_WEIGHT,
    max_candidates: int | None = DEFAULT_MAX_CANDIDATES,
    seed=0,
) -> np.ndarray:
    """Choose one database segment per target phoneme.

    Parameters
    ----------
    db : SegmentDatabase
    target_classes : sequence of int or str, length T
        1-based class indices or class names of the target phonemes.
    target_durations_s : array, shape (T,)
        Target durations in seconds (> 0).
    method : {"dp", "greedy"}
        ``"dp"``: global minimum of the total cost (Viterbi, O(T K^2)); ``"greedy"``: the paper's
        left-to-right choice of the cheapest next segment given the previous choice.
    duration_weight, continuity_weight : float
        Weights (>= 0) of the duration cost (per second, default 10) and of the scaled
        continuity cost (default 1); see :data:`DEFAULT_DURATION_WEIGHT`.
    max_candidates : int or None
        Keep, per phoneme, the K candidates with the smallest duration cost (default 100);
        None keeps every candidate.
    seed : int or numpy.random.Generator
        Orders candidates before the search, which decides exact ties.

    Returns
    -------
    ndarray of int, shape (T,)
        Indices into ``db`` (use :meth:`SegmentDatabase.segment`).
    """
    classes = class_indices(target_classes)
    durations = target_durations(target_durations_s, classes.shape[0])
    w_dur = check_nonnegative(duration_weight, "duration_weight")
    w_cont = check_nonnegative(continuity_weight, "continuity_weight")
    check_choice(method, "method", ("dp", "greedy"))
    if max_candidates is not None:
        max_candidates = check_integer(max_candidates, "max_candidates", low=1)
    if classes.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    rng = np.random.default_rng(seed)
    lists = _candidate_lists(db, classes, durations, max_candidates, rng)
    if method == "greedy":
        return _greedy_path(db, *lists, w_dur, w_cont)
    return _viterbi_path(db, *lists, w_dur, w_cont)


def random_same_class_units(db: SegmentDatabase, target_classes, rng=None) -> np.ndarray:
    """Baseline: a uniformly random candidate (same class, or its fallback) per target phoneme.

    ``rng`` is a numpy Generator or a seed. Returns segment indices, shape (T,).
    """
    generator = np.random.default_rng(rng)
    classes = class_indices(target_classes)
    return np.array(
        [generator.choice(db.candidates(int(key))) for key in classes], dtype=np.int64
    )
