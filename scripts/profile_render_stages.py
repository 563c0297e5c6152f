"""What each stage of a render costs: the fastest of ``--repeat`` renders, stage by stage.

    python scripts/profile_render_stages.py [AUDIO TRANSCRIPT] [--repeat 15]

Without arguments the input is the benchmark's 60 s laugh (``scripts/bench_render.py``'s
``60s`` case: the example laugh tiled 15 times, made in a temporary folder). Each stage
function is wrapped with a timer for this process only (nothing is changed on disk), the
render is run ``--repeat`` times after one warm-up, and the script prints the fastest whole
render and the fastest call of each stage (milliseconds; a stage called several times per
render shows the fastest call and the count). ``prosody`` is Praat's analysis: with the
reading of the audio it is the render's floor, the rest is what a render adds to it. The
stages nest (``_face`` holds ``upper_face_tracks``, which holds ``select_units``), so the
figures do not add up to the render.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

#: (module, attribute, class or None): the stages timed, outermost first.
STAGES = [
    ("laughsynth.frontend", "load_audio_resampled", None),
    ("laughsynth.frontend", "transcript_for", None),
    ("laughsynth.frontend", "AnalysisSound", None),
    ("laughsynth.prosody", "prosody", "AnalysisSound"),
    ("laughsynth.frontend", "contextual_features", None),
    ("laughsynth.bursts", "estimate_intensity", None),
    ("laughsynth.pipeline", "_face", None),
    ("laughsynth.face.tracks", "lip_jaw_track", None),
    ("laughsynth.face.display", "hold_smile", None),
    ("laughsynth.face.tracks", "upper_face_tracks", None),
    ("laughsynth.face.concatenation", "select_units", None),
    ("laughsynth.face.selection", "_candidate_lists", None),
    ("laughsynth.face.selection", "_viterbi_path", None),
    ("laughsynth.face.concatenation", "concatenate_units", None),
    ("laughsynth.pipeline", "_burst_body", None),
    ("laughsynth.body.burst_body", "evaluate", "BurstBody"),
    ("laughsynth.pipeline", "torso_from_head", None),
    ("laughsynth.pipeline", "apply_fade", None),
]


def _wrap(times: dict, module: str, name: str, owner_class: str | None) -> None:
    owner = importlib.import_module(module)
    if owner_class is not None:
        owner = getattr(owner, owner_class)
    function = getattr(owner, name)
    label = f"{owner_class}.{name}" if owner_class else name

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            times[label].append(time.perf_counter() - start)

    setattr(owner, name, timed)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("audio", nargs="?")
    parser.add_argument("transcript", nargs="?")
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args(argv)
    if (args.audio is None) != (args.transcript is None):
        parser.error("give both AUDIO and TRANSCRIPT, or neither")
    folder = tempfile.TemporaryDirectory()
    if args.audio is None:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from bench_render import make_input

        audio, transcript, _seconds = make_input(Path(folder.name), "60s", 15)
    else:
        audio, transcript = Path(args.audio), Path(args.transcript)
    times: dict = defaultdict(list)
    for stage in STAGES:
        _wrap(times, *stage)
    from laughsynth import render

    render(audio, transcript)  # warm-up: the model read, the join table made
    times.clear()
    renders = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        render(audio, transcript)
        renders.append(time.perf_counter() - start)
    print(f"{audio.name}: render {min(renders) * 1e3:.1f} ms (fastest of {args.repeat})")
    for label, spent in times.items():
        calls = len(spent) // args.repeat
        per_call = sorted(spent)[0]
        print(f"  {label:24s} {per_call * 1e3:8.2f} ms" + (f"  (x{calls})" if calls > 1 else ""))
    folder.cleanup()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
