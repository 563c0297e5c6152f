"""``laughsynth live``: a laugh played in real time to Unreal's Live Link, JSON lines, a file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .cli_args import GRETA_FPS, _bounded, _fps, _Help, _path, _seed, _unit_float, output_base
from .errors import InputError

_LIVE_EXAMPLES = """examples:
  laughsynth live --udp 127.0.0.1:11111                      a laugh to Unreal's Live Link
                                                             (Live Link Face source) until Ctrl-C
  laughsynth live --intensity 0.3 --duration 4 -o out/live   record 4 s (and the release)
  laughsynth live laugh.wav -t laugh.lab --json > frames.jsonl   a known laugh, frame by frame
"""


def add_live(sub) -> None:
    live = sub.add_parser(
        "live", help="play a laugh in real time to Unreal Live Link (UDP), JSON lines, a file",
        description="Play a laugh frame by frame on the clock: a laugh begun now (--intensity, "
        "--velocity; until --duration or Ctrl-C, then the body releases), or a known laugh "
        "(AUDIO -t TRANSCRIPT, rendered first). Each frame goes to every output asked for: "
        "--udp sends Live Link Face packets (61 ARKit values; Unreal: Live Link > Source > "
        "Live Link Face, port 11111), --json writes one JSON object per frame to standard "
        "output, -o records what was played as BASE.fap + BASE.bap.",
        epilog=_LIVE_EXAMPLES, formatter_class=_Help,
    )
    live.add_argument("audio", type=_path, nargs="?", default=None,
                      help="a known laugh's audio (then -t is required)")
    live.add_argument("--transcript", "-t", type=_path, default=None,
                      help="the known laugh's transcript")
    live.add_argument("--intensity", type=_unit_float, default=0.6, help="INT in [0, 1]")
    live.add_argument("--velocity", type=_unit_float, default=0.5, help="VEL in [0, 1]")
    live.add_argument("--duration", type=_bounded(float, 0.0, 86400.0, "a number of seconds"),
                      default=None, help="seconds before the laugh stops (default: a known "
                      "laugh's length; a laugh begun now: until Ctrl-C)")
    live.add_argument("--udp", type=_address, default=None, metavar="HOST:PORT",
                      help="send Live Link Face packets to HOST:PORT")
    live.add_argument("--subject", default="laughsynth", help="the Live Link subject name")
    live.add_argument("--json", action="store_true", help="JSON lines on standard output")
    live.add_argument("-o", "--output", default=None,
                      help="record the frames played as BASE.fap + BASE.bap")
    live.add_argument("--no-realtime", action="store_true",
                      help="send the frames as fast as they are computed")
    live.add_argument("--no-face", action="store_true", help="the body alone")
    live.add_argument("--seed", type=_seed, default=0, help="seed of every random choice")
    live.add_argument("--fps", type=_fps, default=GRETA_FPS, help="frames per second")
    live.add_argument("--model", type=_path, default=None, help="model bundle directory")
    live.add_argument("--quiet", "-q", action="store_true",
                      help="print nothing on success (the summary goes to standard error)")
    live.set_defaults(func=_cmd_live)


def _cmd_live(args) -> int:
    from .live import LiveLaugh
    from .stream import FrameRecorder, JsonLinesSink, LiveLinkSink, play

    if (args.audio is None) != (args.transcript is None):
        raise InputError("a known laugh needs both AUDIO and --transcript")
    if args.udp is None and not args.json and args.output is None:
        raise InputError("nothing to play to: give --udp HOST:PORT, --json or -o BASE")
    if args.no_realtime and args.duration is None and args.audio is None:
        raise InputError("--no-realtime needs --duration (a laugh begun now plays until "
                         "Ctrl-C)")
    base = None if args.output is None else output_base(args.output, args.audio or
                                                         Path("live"))
    sinks = []
    if args.udp is not None:
        sinks.append(LiveLinkSink(*args.udp, subject=args.subject))
    if args.json:
        sinks.append(JsonLinesSink(sys.stdout))
    recorder = FrameRecorder() if base is not None else None
    if recorder is not None:
        sinks.append(recorder)
    if args.audio is not None:
        for path, what in ((args.audio, "audio"), (args.transcript, "transcript")):
            if not path.is_file():
                raise InputError(f"{what} file not found", path)
        live = LiveLaugh.from_recording(args.audio, args.transcript, model=args.model,
                                        fps=args.fps, seed=args.seed)
    else:
        live = LiveLaugh(model=args.model, fps=args.fps, seed=args.seed,
                         face=False if args.no_face else None)
        live.start(args.intensity, args.velocity)
    interrupted = False
    try:
        played = play(live, sinks, duration_s=args.duration, realtime=not args.no_realtime)
    except KeyboardInterrupt:  # how an open-ended live laugh ends: keep what was played
        interrupted, played = True, live.frame_index
    finally:
        for sink in sinks:
            sink.close()
    written = recorder.save(base) if recorder is not None and recorder.frames else []
    if not args.quiet:
        where = ", ".join(filter(None, [
            f"udp {args.udp[0]}:{args.udp[1]} (subject {args.subject!r})" if args.udp else "",
            "json lines" if args.json else "",
            " + ".join(str(p) for p in written)]))
        print(f"played {played} frames at {args.fps:g} fps"
              f"{' (interrupted)' if interrupted else ''} to {where}", file=sys.stderr)
    return 0


def _address(text: str) -> tuple[str, int]:
    """An argparse type for HOST:PORT (the port defaults to Live Link Face's 11111)."""
    host, _, port = text.rpartition(":") if ":" in text else (text, "", "11111")
    try:
        number = int(port)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {port!r}") from None
    if not host or not 1 <= number <= 65535:
        raise argparse.ArgumentTypeError(f"not HOST:PORT (port 1-65535): {text!r}")
    return host.strip("[]"), number
