"""Take a laugh elsewhere: a BVH skeleton (Blender, game engines) and ARKit blendshapes (Unreal's
Live Link Face importer, Unity rigs) from the MPEG-4 animation.

* :mod:`.skeleton`: the BVH upper body, its joint names, offsets (cm) and rotation order.
* :mod:`.bvh`: BAPs (and head FAPs) -> BVH channels.
* :mod:`.arkit`: FAPs -> the 61 Live Link Face values (one mapping for files and live streams).
* :mod:`.source`: the FAPs and BAPs of an Animation, or of ``BASE.fap`` / ``BASE.bap``.
* :mod:`.outputs`: ``--format``, and writing every asked file all or nothing.

The file formats themselves are in :mod:`laughsynth.io.bvh_writer` and :mod:`laughsynth.io.arkit`.
Names load lazily, so a render that writes only the Greta trio does not import the converters.
"""

from __future__ import annotations

from ..lazy import attach

_LAZY = {
    "ARKIT_NAMES": "arkit", "DRIVEN": "arkit", "arkit_frames": "arkit",
    "arkit_matrix": "arkit", "arkit_values": "arkit",
    "bvh_motion": "bvh", "format_source_bvh": "bvh", "write_source_bvh": "bvh",
    "DEFAULT_RENDER_FORMATS": "outputs", "EXPORT_FORMATS": "outputs",
    "RENDER_FORMATS": "outputs", "SUFFIXES": "outputs", "export_files": "outputs",
    "output_paths": "outputs", "parse_formats": "outputs", "preview_motion": "outputs",
    "save_one": "outputs", "save_outputs": "outputs",
    "Skeleton": "skeleton", "build_skeleton": "skeleton",
    "FrameSource": "source", "read_source": "source", "source_from_animation": "source",
}

__all__ = sorted(_LAZY)


__getattr__, __dir__ = attach(__name__, _LAZY)
