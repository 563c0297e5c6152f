"""MPEG-4 feature points and the FAPs the capture measures on them (SPEC §9's directions).

Head frame (the neutral face's): +X the character's left, +Y up, +Z forward (the face looks
along +Z). Each FAP below is the displacement of one feature point along one axis of that
frame, in one FAPU, with the sign of SPEC §9 (open_jaw opens = the chin goes down, lower_t_*
down, raise_b_* and raise_*_cornerlip up, stretch_* outward, close_t_* down and close_b_* up,
raise_*_eyebrow up, squeeze_* toward the midline, lift_*_cheek up, puff_*_cheek outward). The
feature points are MPEG-4's (ISO/IEC 14496-2 Annex C), numbered group.index.
"""

from __future__ import annotations

from dataclasses import dataclass

#: MPEG-4 feature-point groups and how many points each has (2 chin/lips inner, 3 eyes,
#: 4 brows, 5 cheeks, 6 tongue, 7 head base, 8 outer lips, 9 nose and teeth, 10 ears, 11 hair
#: line and skull).
GROUP_SIZES: dict[int, int] = {2: 14, 3: 14, 4: 6, 5: 4, 6: 4, 7: 1, 8: 10, 9: 15, 10: 10,
                               11: 6}
FEATURE_POINTS: tuple[str, ...] = tuple(f"{g}.{i}" for g, n in GROUP_SIZES.items()
                                        for i in range(1, n + 1))

#: What the feature points the retargeting uses are (the character's left and right).
POINT_NAMES: dict[str, str] = {
    "2.1": "chin, bottom", "2.2": "inner upper lip, middle", "2.3": "inner lower lip, middle",
    "2.4": "inner lip corner, left", "2.5": "inner lip corner, right",
    "2.6": "inner upper lip, left midpoint", "2.7": "inner upper lip, right midpoint",
    "2.8": "inner lower lip, left midpoint", "2.9": "inner lower lip, right midpoint",
    "3.1": "upper eyelid centre, left", "3.2": "upper eyelid centre, right",
    "3.3": "lower eyelid centre, left", "3.4": "lower eyelid centre, right",
    "3.5": "pupil, left", "3.6": "pupil, right",
    "3.7": "left eye, outer corner", "3.8": "right eye, inner corner",
    "3.11": "left eye, inner corner", "3.12": "right eye, outer corner",
    "4.1": "left brow, inner end", "4.2": "right brow, inner end",
    "4.3": "left brow, top", "4.4": "right brow, top",
    "4.5": "left brow, outer end", "4.6": "right brow, outer end",
    "5.1": "cheek, left", "5.2": "cheek, right",
    "5.3": "cheekbone, left", "5.4": "cheekbone, right",
    "8.1": "outer upper lip, middle", "8.2": "outer lower lip, middle",
    "8.3": "outer lip corner, left", "8.4": "outer lip corner, right",
    "8.5": "outer upper lip, left midpoint", "8.6": "outer upper lip, right midpoint",
    "8.7": "outer lower lip, left midpoint", "8.8": "outer lower lip, right midpoint",
    "9.3": "nose tip", "9.15": "nose, bottom middle",
}

X, Y, Z = 0, 1, 2
AXIS_NAMES = ("x (left)", "y (up)", "z (forward)")


@dataclass(frozen=True)
class FapDefinition:
    """One FAP as a feature point's move: ``value = sign * displacement[axis] / FAPU``."""

    fap: int
    point: str
    axis: int
    sign: float
    unit: str


def _d(fap: int, point: str, axis: int, sign: float, unit: str) -> FapDefinition:
    return FapDefinition(fap, point, axis, sign, unit)


#: Every FAP the capture measures: the 23 lip/jaw FAPs, eyelids, brows, cheeks (head 48-50
#: come from the rigid head motion).
FAP_DEFINITIONS: tuple[FapDefinition, ...] = (
    _d(3, "2.1", Y, -1, "MNS"),    # open_jaw: the chin down
    _d(4, "2.2", Y, -1, "MNS"),    # lower_t_midlip
    _d(5, "2.3", Y, +1, "MNS"),    # raise_b_midlip
    _d(6, "2.4", X, +1, "MW"),     # stretch_l_cornerlip: outward = +X on the left
    _d(7, "2.5", X, -1, "MW"),     # stretch_r_cornerlip: outward = -X on the right
    _d(8, "2.6", Y, -1, "MNS"),    # lower_t_lip_lm
    _d(9, "2.7", Y, -1, "MNS"),    # lower_t_lip_rm
    _d(10, "2.8", Y, +1, "MNS"),   # raise_b_lip_lm
    _d(11, "2.9", Y, +1, "MNS"),   # raise_b_lip_rm
    _d(12, "2.4", Y, +1, "MNS"),   # raise_l_cornerlip
    _d(13, "2.5", Y, +1, "MNS"),   # raise_r_cornerlip
    _d(16, "2.3", Z, +1, "MNS"),   # push_b_lip: forward
    _d(17, "2.2", Z, +1, "MNS"),   # push_t_lip
    _d(19, "3.1", Y, -1, "IRISD"),  # close_t_l_eyelid: down
    _d(20, "3.2", Y, -1, "IRISD"),
    _d(21, "3.3", Y, +1, "IRISD"),  # close_b_l_eyelid: up
    _d(22, "3.4", Y, +1, "IRISD"),
    _d(31, "4.1", Y, +1, "ENS"),   # raise_l_i_eyebrow
    _d(32, "4.2", Y, +1, "ENS"),
    _d(33, "4.3", Y, +1, "ENS"),   # raise_l_m_eyebrow
    _d(34, "4.4", Y, +1, "ENS"),
    _d(35, "4.5", Y, +1, "ENS"),   # raise_l_o_eyebrow
    _d(36, "4.6", Y, +1, "ENS"),
    _d(37, "4.1", X, -1, "ES"),    # squeeze_l_eyebrow: toward the midline = -X on the left
    _d(38, "4.2", X, +1, "ES"),
    _d(39, "5.1", X, +1, "ES"),    # puff_l_cheek: outward
    _d(40, "5.2", X, -1, "ES"),
    _d(41, "5.3", Y, +1, "ENS"),   # lift_l_cheek
    _d(42, "5.4", Y, +1, "ENS"),
    _d(51, "8.1", Y, -1, "MNS"),   # lower_t_midlip_o
    _d(52, "8.2", Y, +1, "MNS"),   # raise_b_midlip_o
    _d(53, "8.3", X, +1, "MW"),    # stretch_l_cornerlip_o
    _d(54, "8.4", X, -1, "MW"),
    _d(55, "8.5", Y, -1, "MNS"),   # lower_t_lip_lm_o
    _d(56, "8.6", Y, -1, "MNS"),
    _d(57, "8.7", Y, +1, "MNS"),   # raise_b_lip_lm_o
    _d(58, "8.8", Y, +1, "MNS"),
    _d(59, "8.3", Y, +1, "MNS"),   # raise_l_cornerlip_o
    _d(60, "8.4", Y, +1, "MNS"),
)
DEFINITION_BY_FAP: dict[int, FapDefinition] = {d.fap: d for d in FAP_DEFINITIONS}

#: The outer-lip point that stands in for an inner-lip point when a marker set asks for it
#: (``inner_lips_from_outer``): markers cannot sit on the inner lip contour.
INNER_FROM_OUTER: dict[str, str] = {
    "2.2": "8.1", "2.3": "8.2", "2.4": "8.3", "2.5": "8.4",
    "2.6": "8.5", "2.7": "8.6", "2.8": "8.7", "2.9": "8.8",
}

#: Left/right feature-point pairs (the left one first); their directions give the head
#: frame's +X.
BILATERAL_PAIRS: tuple[tuple[str, str], ...] = (
    ("3.5", "3.6"), ("3.7", "3.12"), ("3.11", "3.8"), ("3.1", "3.2"), ("3.3", "3.4"),
    ("4.1", "4.2"), ("4.3", "4.4"), ("4.5", "4.6"), ("5.1", "5.2"), ("5.3", "5.4"),
    ("8.3", "8.4"), ("2.4", "2.5"), ("8.5", "8.6"), ("8.7", "8.8"), ("2.6", "2.7"),
    ("2.8", "2.9"),
)
#: Points above the nose (eyes, brows) and on the mouth and chin: their centroids' difference
#: tells which lab axis is up (when it is not given).
UPPER_POINTS: tuple[str, ...] = ("3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "3.7", "3.8",
                                 "3.11", "3.12", "4.1", "4.2", "4.3", "4.4", "4.5", "4.6")
LOWER_POINTS: tuple[str, ...] = ("2.1", "2.2", "2.3", "2.4", "2.5", "8.1", "8.2", "8.3",
                                 "8.4")

#: The five face distances of MPEG-4 (their FAPU is the distance / 1024).
FACE_DISTANCES: tuple[str, ...] = ("ES0", "ENS0", "MNS0", "MW0", "IRISD0")
FAPU_OF_DISTANCE: dict[str, str] = {"ES0": "ES", "ENS0": "ENS", "MNS0": "MNS", "MW0": "MW",
                                    "IRISD0": "IRISD"}
FAPU_PER_DISTANCE = 1024.0
