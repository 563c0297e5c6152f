"""An agent that laughs with a person: silhouettes in, a live laugh out, paced in real time.

The person is the package's SYNTHETIC laughing figure
(:func:`laughsynth.synthetic.silhouette.laughing_person`: calm at first, its laugh growing to
the end), or a folder of silhouette images (``--silhouettes DIR``, PNG/JPEG, nonzero = the
person). Every frame the agent reads one silhouette, turns its quantity of motion, contraction
and smoothness into INT, VEL and the shoulder phase distance
(:class:`laughsynth.interaction.SilhouetteControls`) and passes them to the laugh playing
(``LiveLaugh.set_controls``); :func:`laughsynth.stream.play` sends each frame when it is due
(to Unreal's Live Link with ``--udp``), and what was played is saved as BASE.fap + BASE.bap.

Prints the controls and the shoulder amplitude over the first and last quarter, the frames that
were late, and the worst per-frame cost.

    python scripts/agent_loop.py -o /tmp/agent --seconds 10
    python scripts/agent_loop.py -o /tmp/agent --udp 127.0.0.1:11111
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from laughsynth import LiveLaugh
from laughsynth.interaction import SilhouetteControls
from laughsynth.stream import FrameRecorder, LiveLinkSink, play

FPS = 25.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", required=True, help="BASE of the recorded .fap/.bap")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--silhouettes", default=None, help="a folder of silhouette images")
    parser.add_argument("--udp", default=None, metavar="HOST:PORT")
    parser.add_argument("--no-realtime", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    n_frames = int(round(args.seconds * FPS))
    if args.silhouettes:
        from laughsynth.interaction import read_silhouettes

        people = iter(read_silhouettes(args.silhouettes))
    else:
        from laughsynth.synthetic.silhouette import laughing_person

        people = (mask for mask, _ in laughing_person(n_frames, FPS, seed=args.seed))

    live = LiveLaugh(fps=FPS, seed=args.seed)
    controls = SilhouetteControls(fps=FPS)
    live.start(0.3, 0.3)  # the agent begins softly; the person's silhouette takes over
    recorder = FrameRecorder()
    sinks = [recorder]
    if args.udp:
        host, port = args.udp.rsplit(":", 1)
        sinks.append(LiveLinkSink(host, int(port)))
    log, costs, late = [], [], []
    begin = time.monotonic()

    def on_frame(live, k):
        started = time.perf_counter()
        mask = next(people, None)
        if mask is not None:
            values = controls.update(mask)
            live.set_controls(**values)
            log.append(values)
        costs.append(time.perf_counter() - started)
        late.append(max(0.0, time.monotonic() - (begin + k / FPS)))

    played = play(live, sinks, duration_s=args.seconds, realtime=not args.no_realtime,
                  on_frame=on_frame)
    written = recorder.save(args.output)
    shoulder = np.array([f.bap.get(24, 0) for f in recorder.frames], dtype=float)
    quarter = len(log) // 4
    for name, part in (("first quarter", slice(0, quarter)),
                       ("last quarter", slice(len(log) - quarter, len(log)))):
        mean = {key: np.mean([v[key] for v in log[part]]) for key in log[0]}
        swing = np.ptp(shoulder[part])
        print(f"{name}: INT {mean['intensity']:.2f}, VEL {mean['velocity']:.2f}, "
              f"C {mean['phase_distance']:.2f} rad; shoulder swing {swing:.0f} (1e-5 rad)")
    print(f"played {played} frames; frames later than 1/{FPS:g} s: "
          f"{sum(d > 1 / FPS for d in late)}; worst silhouette+controls cost "
          f"{1e3 * max(costs):.2f} ms")
    print("wrote " + ", ".join(str(p) for p in written))


if __name__ == "__main__":
    main()
