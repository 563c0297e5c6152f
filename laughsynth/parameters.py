"""MPEG-4 facial and body animation parameter ids, names and the groups laughsynth drives.

Names come from ``data/mpeg4_parameters.tsv`` (every FAP 1..68 and BAP 1..186).
Units: FAPs in FAPU counts (a face distance / 1024), head FAPs 48-50 and every BAP in 1e-5 rad.
"""

from __future__ import annotations

from pathlib import Path

#: Tokens on a .fap mask line: FAP ids 1..68, then one trailing token that is always 0.
FAP_MASK_TOKENS = 69
N_FAP = 68
#: Tokens on a .bap mask line: BAP ids 1..295 (187..295 unused and always 0).
BAP_MASK_TOKENS = 295
N_BAP_DEFINED = 186


def _load_names() -> tuple[dict[int, str], dict[int, str]]:
    faps: dict[int, str] = {}
    baps: dict[int, str] = {}
    # the package's own file (a wheel installs it beside this module); importlib.resources would
    # add ~10 ms to every process's start for the same bytes
    text = (Path(__file__).parent / "data" / "mpeg4_parameters.tsv").read_text("utf-8")
    for line in text.splitlines()[1:]:
        kind, ident, name = line.split("\t")
        (faps if kind == "FAP" else baps)[int(ident)] = name
    return faps, baps


FAP_NAMES, BAP_NAMES = _load_names()

#: The 23 lip and jaw FAPs of the contextual Gaussian model: open_jaw, inner lip 4-13,
#: push_b_lip, push_t_lip, outer lip 51-60.
LIP_JAW_FAPS: tuple[int, ...] = (3, *range(4, 14), 16, 17, *range(51, 61))
#: Head pitch, yaw, roll (1e-5 rad).
HEAD_FAPS: tuple[int, ...] = (48, 49, 50)
BROW_FAPS: tuple[int, ...] = tuple(range(31, 39))
EYELID_FAPS: tuple[int, ...] = (19, 20, 21, 22)
CHEEK_FAPS: tuple[int, ...] = (39, 40, 41, 42)
#: Everything the unit selection concatenates: head, brows, eyelids, cheeks.
UPPER_FACE_FAPS: tuple[int, ...] = HEAD_FAPS + BROW_FAPS + EYELID_FAPS + CHEEK_FAPS

#: Head rotation as BAPs (Greta's players ignore FAPs 48-50): FAP 48 pitch -> BAP 50 tilt,
#: FAP 49 yaw -> BAP 49 torsion, FAP 50 roll -> BAP 48 roll.
HEAD_FAP_TO_BAP: dict[int, int] = {48: 50, 49: 49, 50: 48}

#: Vertebra joints: base + 0 roll, + 1 torsion, + 2 tilt.
VERTEBRA_BASE: dict[str, int] = {"vc7": 69, "vt6": 87, "vt12": 105, "vl5": 120}
SHOULDER_BAPS: dict[str, int] = {
    "l_sternoclavicular_abduct": 24, "r_sternoclavicular_abduct": 25,
    "l_acromioclavicular_abduct": 28, "r_acromioclavicular_abduct": 29,
}
