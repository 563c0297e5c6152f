"""The ``laughsynth`` command: a thin shell over the Python API.

Bad input prints one line on stderr (``laughsynth: <file>: <problem>``) and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from .cli_args import (  # noqa: F401 (output_base and the types are the commands' API too)
    EXIT_BAD_INPUT,
    GRETA_FPS,
    _bounded,
    _fps,
    _fraction,
    _Help,
    _path,
    _seed,
    _sheet_step,
    _unit_float,
    add_transcript_options,
    output_base,
)
from .errors import InputError
from .io.atomic import terminate_as_exception

_RENDER_EXAMPLES = """examples:
  laughsynth render laugh.wav -t laugh.TextGrid             writes laugh.fap, laugh.bap, laugh.wav
  laughsynth render laugh.wav --save-transcript laugh.TextGrid   transcribed automatically
  laughsynth render laugh.wav -t laugh.lab -o out/          writes out/laugh.fap, .bap, .wav
  laughsynth render laugh.wav -t laugh.lab --intensity 0.9  a stronger shake than the audio's
  laughsynth render laugh.wav -t laugh.lab --model mymodel  face models trained by 'train'
  laughsynth render laugh.wav -t laugh.lab --format fap,bap,wav,bvh,arkit
                                      also laugh.bvh (Blender) and laugh.arkit.csv (Unreal)
"""
_EXPORT_EXAMPLES = """examples:
  laughsynth export out/laugh --format bvh            out/laugh.bvh from out/laugh.bap (.fap)
  laughsynth export out/laugh --format arkit,json     out/laugh.arkit.csv, out/laugh.arkit.json
  laughsynth export out/laugh --format bvh,arkit,mp4  and the preview video
"""
_TRAIN_EXAMPLES = """examples:
  laughsynth train corpus/ -o mymodel       NAME.wav + NAME.lab|.TextGrid|.json + NAME.fap
  laughsynth render laugh.wav -t laugh.lab --model mymodel
"""
_ANALYZE_EXAMPLES = """examples:
  laughsynth analyze manifest.csv -o results/                    harmonics, Table 1, figures
  laughsynth analyze manifest.csv -o results/ --into mymodel     and refit mymodel's rhythm
"""
_PREVIEW_EXAMPLES = """examples:
  laughsynth preview out/laugh                        writes out/laugh.mp4 (video and sound)
  laughsynth preview out/laugh -o look.mp4 --sheet sheet.png   the video and a contact sheet
  laughsynth preview out/laugh --sheet sheet.png      only the contact sheet
  laughsynth render laugh.wav -t laugh.lab -o out/ --preview   render, then out/laugh.mp4
"""
_RETARGET_EXAMPLES = """examples:
  laughsynth retarget take1.c3d -o take1.fap        markers named FP2.1.../HEAD1... or the default
                                                    layout laughsynth-face-32
  laughsynth retarget take1.trc --markerset lab.json -o out/     writes out/take1.fap
  laughsynth retarget take1.markers.csv --neutral-frame 0 --fps 25 -o take1
  laughsynth preview take1                          look at it on the preview's face
"""
_PLOT_EXAMPLES = """examples:
  laughsynth plot out/laugh -o tracks.png          phonemes from out/laugh.TextGrid|.json|.lab
  laughsynth plot out/laugh -o tracks.png -t corpora/example/laugh.TextGrid
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors are bad input too: one line, status 2
        where = self.prog.split(" ", 1)[1] + ": " if " " in self.prog else ""
        self.exit(EXIT_BAD_INPUT, f"laughsynth: {where}{message} (see '{self.prog} --help')\n")


def _build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="laughsynth", description=__doc__.splitlines()[0],
                     formatter_class=_Help)
    parser.add_argument("--version", action="version", version=f"laughsynth {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="{render,render-batch,transcribe,export,laugh,bml,live,"
                                "train,train-transcriber,analyze,preview,plot,retarget}")
    from .cli_batch import add_render_batch
    from .cli_transcribe import add_train_transcriber, add_transcribe

    _add_render(sub)
    add_render_batch(sub)
    add_transcribe(sub)
    _add_export(sub)
    _add_laugh(sub)
    _add_bml(sub)
    from .cli_live import add_live

    add_live(sub)
    _add_train(sub)
    add_train_transcriber(sub)
    _add_analyze(sub)
    _add_preview(sub)
    _add_plot(sub)
    _add_retarget(sub)
    return parser


def _add_render(sub) -> None:
    render = sub.add_parser(
        "render", help="audio + transcript -> BASE.fap, BASE.bap, BASE.wav (Greta)",
        description="Render a laugh: writes BASE.fap (face) and BASE.bap (body) as the Greta "
        "agent plays them, and BASE.wav, a 16 kHz mono 16-bit copy of the audio.",
        epilog=_RENDER_EXAMPLES, formatter_class=_Help,
    )
    render.add_argument("audio", type=_path, help="laugh audio (WAV, FLAC, OGG, MP3)")
    render.add_argument("--transcript", "-t", type=_path, default=None,
                        help="pseudo-phoneme transcript (.lab, .TextGrid, Audacity .txt, .json); "
                        "default: transcribed from the audio automatically")
    render.add_argument("--save-transcript", type=_path, default=None, metavar="FILE",
                        help="keep the automatic transcript as FILE (.TextGrid, .lab, .json)")
    render.add_argument("-o", "--output", default=None,  # a str: Path() drops a trailing "/"
                        help="output base name, or a directory (existing, or ending in '/') "
                        "for DIR/<audio name>; default: the audio's path without its suffix")
    render.add_argument("--fps", type=_fps, default=GRETA_FPS,
                        help="frames per second, 10 to 120. Greta plays every file at 25 fps "
                        "whatever its header says: other rates are for other players")
    render.add_argument("--seed", type=_seed, default=0,
                        help="seed of every random choice (same inputs and seed: same files)")
    render.add_argument("--intensity", type=_unit_float, default=None,
                        help="rhythmic-movement intensity INT in [0, 1] (default: estimated "
                        "from the audio)")
    render.add_argument("--velocity", type=_unit_float, default=None,
                        help="rhythmic-movement velocity VEL in [0, 1] (default: from the "
                        "transcript's burst rate)")
    render.add_argument("--body", choices=("bursts", "paper"), default="bursts",
                        help="bursts: the body pulses with each burst of the laugh, breathes and "
                        "rocks; paper: the paper's rhythmic model (F1 = the mean burst rate)")
    render.add_argument("--model", type=_path, default=None,
                        help="model bundle directory (default: the shipped default model)")
    add_transcript_options(render)
    render.add_argument("--format", type=_render_formats, default=None, metavar="LIST",
                        help="comma-separated files to write: fap, bap, wav (Greta), bvh "
                        "(BASE.bvh, Blender and game engines), arkit (BASE.arkit.csv, Live Link "
                        "Face), json (BASE.arkit.json), mp4 (BASE.mp4, the preview video); "
                        "default: fap,bap,wav")
    render.add_argument("--preview", action="store_true",
                        help="also write BASE.mp4, a preview video with the sound (see "
                        "'laughsynth preview --help'; needs the preview extra)")
    render.add_argument("--preview-sheet", type=_path, default=None, metavar="FILE.png",
                        help="also write a contact sheet of the frames around the loudest burst")
    render.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    render.set_defaults(func=_cmd_render)


def _add_laugh(sub) -> None:
    laugh = sub.add_parser(
        "laugh", help="a laugh on demand (SYNTHETIC voice) -> BASE.fap, BASE.bap, BASE.wav",
        description="Plan a laugh like a real one (pulses at 4-6 Hz, several per exhalation, "
        "inhalations between bouts; more and louder pulses for a stronger laugh), voice it with "
        "the package's SYNTHETIC source-filter laugher and render face, body and audio.",
        epilog="examples:\n  laughsynth laugh --intensity 0.7 --duration 3 -o out/laugh\n"
        "  laughsynth laugh --intensity 0.2 --duration 1.5 --voice 3 -o giggle",
        formatter_class=_Help,
    )
    laugh.add_argument("--intensity", type=_unit_float, default=0.7, help="INT in [0, 1]")
    laugh.add_argument("--duration", type=_bounded(float, 0.8, 120.0, "a number of seconds"),
                       default=3.0, help="seconds, 0.8 to 120")
    laugh.add_argument("--voice", type=_bounded(int, 0, 7, "a whole number"), default=0,
                       help="which synthetic laugher, 0-7")
    laugh.add_argument("-o", "--output", required=True, help="output base name or directory")
    laugh.add_argument("--seed", type=_seed, default=0, help="seed of every random choice")
    laugh.add_argument("--fps", type=_fps, default=GRETA_FPS, help="frames per second")
    laugh.add_argument("--body", choices=("bursts", "paper"), default="bursts",
                       help="the body model (see 'render --help')")
    laugh.add_argument("--model", type=_path, default=None, help="model bundle directory")
    laugh.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    laugh.set_defaults(func=_cmd_laugh)


def _add_bml(sub) -> None:
    bml = sub.add_parser(
        "bml", help="BML (shoulder, pose LEANING, laugh) -> BASE.fap, BASE.bap (+ BASE.wav)",
        description="Realize a BML document: <shoulder> UP/FRONT/BACK/SHAKE, <pose> LEANING "
        "and <laugh> (Greta's spellings too), with sync references such as start=\"s1:end\".",
        epilog="example:\n  laughsynth bml shrug.xml -o out/shrug", formatter_class=_Help,
    )
    bml.add_argument("bml", type=_path, help="the BML file")
    bml.add_argument("-o", "--output", required=True, help="output base name or directory")
    bml.add_argument("--seed", type=_seed, default=0, help="seed of every random choice")
    bml.add_argument("--fps", type=_fps, default=GRETA_FPS, help="frames per second")
    bml.add_argument("--model", type=_path, default=None, help="model bundle directory")
    bml.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    bml.set_defaults(func=_cmd_bml)


def _cmd_laugh(args) -> int:
    from .ondemand import laugh

    base = output_base(args.output, Path("laugh"))
    animation = laugh(args.intensity, args.duration, seed=args.seed, voice=args.voice,
                      model=args.model, fps=args.fps, body=args.body)
    written = animation.save(base)
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in written)}")
        print("  a laugh on demand with a SYNTHETIC voice (laughsynth.synthetic): "
              + _render_summary(animation))
    return 0


def _cmd_bml(args) -> int:
    from .bml import realize_bml

    if not args.bml.is_file():
        raise InputError("BML file not found", args.bml)
    base = output_base(args.output, args.bml)
    animation = realize_bml(args.bml, model=args.model, fps=args.fps, seed=args.seed)
    written = animation.save(base)
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in written)}")
        print(f"  {animation.n_frames} frames at {animation.fps:g} fps; "
              f"{animation.meta.episodes} behaviours")
    return 0


def _formats_type(allowed_name: str):
    """An argparse type for --format: the names checked by laughsynth.export (imported only when
    the option is given, so the command line starts fast)."""

    def parse(text: str):
        from . import export

        try:
            return export.parse_formats(text, getattr(export, allowed_name), "")
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix(": ")) from None

    return parse


_render_formats = _formats_type("RENDER_FORMATS")
_export_formats = _formats_type("EXPORT_FORMATS")


def _add_export(sub) -> None:
    export = sub.add_parser(
        "export", help="BASE.fap/.bap -> BASE.bvh (Blender), BASE.arkit.csv (Unreal, Unity)",
        description="Convert a rendered (or captured) laugh for other tools: BASE.bvh, an "
        "upper-body BVH skeleton from BASE.bap (and the head FAPs of BASE.fap); "
        "BASE.arkit.csv, the 52 ARKit blendshapes and the head rotation from BASE.fap in Live "
        "Link Face's CSV layout; BASE.arkit.json, the same values as JSON; BASE.mp4, the "
        "preview video. The files are read leniently (captured motion may have CRLF, runs of "
        "spaces, a last frame away from 0); all outputs are written or none.",
        epilog=_EXPORT_EXAMPLES, formatter_class=_Help,
    )
    export.add_argument("base", type=_path, metavar="BASE",
                        help="base name of BASE.fap and/or BASE.bap (a trailing .fap, .bap, "
                        ".wav, .bvh or .mp4 is dropped)")
    export.add_argument("--format", type=_export_formats, required=True, metavar="LIST",
                        help="comma-separated: bvh, arkit, json, mp4")
    export.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    export.set_defaults(func=_cmd_export)


def _cmd_export(args) -> int:
    from .export import export_files

    base = args.base
    if base.suffix.lower() in (".fap", ".bap", ".wav", ".bvh", ".mp4"):
        base = base.with_suffix("")
    written = export_files(base, args.format)
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def _add_train(sub) -> None:
    train = sub.add_parser(
        "train", help="fit the face models on a motion-capture corpus -> model bundle",
        description="Fit the lips/jaw models and the upper-face segment database on CORPUS "
        "(per laugh: NAME.wav + NAME.lab|.TextGrid|.json + NAME.fap) and write a model bundle.",
        epilog=_TRAIN_EXAMPLES, formatter_class=_Help,
    )
    train.add_argument("corpus", type=_path, help="corpus directory")
    train.add_argument("-o", "--output", type=_path, default=Path("model"),
                       help="model bundle directory to write")
    train.add_argument("--seed", type=_seed, default=0,
                       help="seed of the held-out split and the random baseline")
    train.add_argument("--held-out", type=_fraction, default=0.2,
                       help="share of laughs held out for the report, 0 to 0.5")
    train.add_argument("--fps", type=_fps, default=GRETA_FPS, help="model frame rate")
    train.add_argument("--base-model", type=_path, default=None,
                       help="bundle whose rhythmic statistics and body dimensions are kept "
                       "(default: the output bundle's own when it is one, else the shipped "
                       "defaults)")
    add_transcript_options(train)
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.add_argument("--workers", type=_bounded(int, 1, 1024, "a whole number"), default=None,
                       help="processes analysing the laughs (default: the core count)")
    train.add_argument("--cache", type=_path, default=None, metavar="DIR",
                       help="prosody cache, by audio content (default: "
                       "$XDG_CACHE_HOME/laughsynth/prosody)")
    train.add_argument("--no-cache", action="store_true", help="no prosody cache")
    train.add_argument("--quiet", "-q", action="store_true",
                       help="print nothing on success (no progress bar, no report)")
    train.set_defaults(func=_cmd_train)


def _add_analyze(sub) -> None:
    analyze = sub.add_parser(
        "analyze", help="shoulder-marker recordings -> harmonics, Table 1, figures, RBM model",
        description="Track shoulder markers (videos, image folders, marker CSV, C3D or BVH "
        "listed in MANIFEST), find the harmonics of paper §3.1-3.2 and write L.csv, V.csv, "
        "discarded.csv, table1.csv, figure2.png, figure3.png and lost_frames.csv into OUTDIR.",
        epilog=_ANALYZE_EXAMPLES, formatter_class=_Help,
    )
    analyze.add_argument("manifest", type=_path,
                         help="CSV with the columns episode,path,start_s,end_s,head_height_px")
    analyze.add_argument("-o", "--output", type=_path, required=True, help="output directory")
    analyze.add_argument("--into", type=_path, default=None,
                         help="model bundle whose rhythmic-movement part is replaced by the fit")
    analyze.add_argument("--no-progress", action="store_true", help="no progress bar")
    analyze.set_defaults(func=_cmd_analyze)


def _add_preview(sub) -> None:
    preview = sub.add_parser(
        "preview", help="BASE.fap/.bap/.wav -> preview video (MP4 with sound), contact sheet",
        description="Draw a laugh frame by frame: the face from BASE.fap, an upper-body stick "
        "figure (front and side) from BASE.bap, one picture per frame at the .fap's frame rate, "
        "with BASE.wav as the sound (BASE.bap and BASE.wav are optional). Writes an H.264 MP4 "
        "and/or a PNG contact sheet of 2 x 6 frames around the loudest burst.",
        epilog=_PREVIEW_EXAMPLES, formatter_class=_Help,
    )
    preview.add_argument("base", type=_path, metavar="BASE",
                         help="base name of BASE.fap, BASE.bap, BASE.wav (a trailing .fap, "
                         ".bap, .wav or .mp4 is dropped)")
    preview.add_argument("-o", "--output", type=_path, default=None, metavar="FILE.mp4",
                         help="video to write (default: BASE.mp4, unless only --sheet is given)")
    preview.add_argument("--sheet", type=_path, default=None, metavar="FILE.png",
                         help="contact sheet to write")
    preview.add_argument("--sheet-step", type=_sheet_step, default=1,
                         help="frames from one cell of the sheet to the next")
    preview.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    preview.set_defaults(func=_cmd_preview)


def _add_plot(sub) -> None:
    plot = sub.add_parser(
        "plot", help="BASE.* -> PNG of the envelope, pitch, phonemes and main tracks",
        description="Plot a laugh over time: the audio's intensity and pitch (BASE.wav), the "
        "phonemes, the jaw (FAP 3), lip corners (12/13), cheeks (41/42), head pitch (48), left "
        "shoulder (BAP 24) and the spine's summed tilt, with the bursts marked (from the "
        "transcript, else the audio's intensity peaks).",
        epilog=_PLOT_EXAMPLES, formatter_class=_Help,
    )
    plot.add_argument("base", type=_path, metavar="BASE",
                      help="base name of BASE.fap (required), BASE.bap, BASE.wav")
    plot.add_argument("-o", "--output", type=_path, default=None, metavar="FILE.png",
                      help="PNG to write (default: BASE.tracks.png)")
    plot.add_argument("--transcript", "-t", type=_path, default=None,
                      help="pseudo-phoneme transcript (default: BASE.TextGrid, BASE.json or "
                      "BASE.lab when one is there)")
    add_transcript_options(plot)
    plot.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    plot.set_defaults(func=_cmd_plot)


def _cmd_preview(args) -> int:
    from .preview import (
        check_output,
        load_motion,
        require_preview_extra,
        resolve_base,
        sibling,
        write_previews,
    )

    require_preview_extra()
    base = resolve_base(args.base)
    sheet = check_output(args.sheet, ".png", "--sheet") if args.sheet is not None else None
    if args.output is not None:
        video = check_output(args.output, ".mp4", "-o")
    else:
        video = None if sheet is not None else sibling(base, ".mp4")
    written = write_previews(load_motion(base), video, sheet, sheet_step=args.sheet_step)
    if not args.quiet:
        print("\n".join(info.summary() for info in written))
    return 0


def _cmd_plot(args) -> int:
    from .io.transcripts import read_transcript
    from .preview import (
        check_output,
        find_transcript,
        load_motion,
        plot_tracks,
        require_preview_extra,
        resolve_base,
        sibling,
    )

    require_preview_extra()
    base = resolve_base(args.base)
    output = check_output(args.output if args.output is not None
                          else sibling(base, ".tracks.png"), ".png", "-o")
    motion = load_motion(base)
    path = args.transcript if args.transcript is not None else find_transcript(base)
    transcript = None
    if path is not None:
        transcript = read_transcript(path, tier=args.tier, unknown=args.unknown_labels)
        if motion.audio is not None:
            transcript = transcript.fit_to_duration(len(motion.audio) / motion.sample_rate)
    info = plot_tracks(motion, output, transcript, path)
    if not args.quiet:
        print(info.summary())
    return 0


def _cmd_analyze(args) -> int:
    from .analysis.fit import fit_rhythm_into
    from .analysis.report import analyze_manifest

    if not args.manifest.is_file():
        raise InputError("manifest not found", args.manifest)
    if args.into is not None:
        from .bundle import check_replaceable, read_bundle

        if not args.into.is_dir():
            raise InputError("model directory not found", args.into)
        check_replaceable(args.into)  # refuse now, not after the whole analysis
        read_bundle(args.into)
    result = analyze_manifest(args.manifest, args.output, progress=not args.no_progress)
    print(result.summary())
    if args.into is not None:
        stats = fit_rhythm_into(args.into, result.V, result.L, source=str(args.manifest))
        print(f"updated the rhythmic movements of {args.into}: shoulder F1 "
              f"{stats.shoulder.mean[1]:.2f} ± {stats.shoulder.sd[1]:.2f} Hz, "
              f"F2 {stats.shoulder.mean[4]:.2f} ± {stats.shoulder.sd[4]:.2f} Hz "
              f"({stats.shoulder.n_episodes} episodes)")
    return 0


def _cmd_train(args) -> int:
    from .train_workers import default_cache_dir
    from .training import train

    report = train(
        args.corpus, args.output, seed=args.seed, held_out_fraction=args.held_out,
        fps=args.fps, base_model=args.base_model, tier=args.tier,
        unknown_labels=args.unknown_labels, progress=not (args.no_progress or args.quiet),
        workers=args.workers,
        cache_dir=None if args.no_cache else args.cache or default_cache_dir(),
    )
    if not args.quiet:
        print(report.text())
    return 0


def _add_retarget(sub) -> None:
    retarget = sub.add_parser(
        "retarget", help="facial marker capture (C3D, TRC, CSV) -> BASE.fap",
        description="Retarget a facial motion capture to MPEG-4 FAPs: the rigid head motion "
        "(FAPs 48-50) from the head markers, the FAPU from the neutral face, each FAP from its "
        "feature point's marker. Short gaps are filled, FAPs whose marker is missing or lost "
        "for long are left out (unmasked). Writes BASE.fap at the capture's frame rate "
        "(docs/capture.md).",
        epilog=_RETARGET_EXAMPLES, formatter_class=_Help,
    )
    retarget.add_argument("markers", type=_path, help="marker file: .c3d, .trc, .csv/.tsv/.txt")
    retarget.add_argument("--markerset", type=_path, default=None, metavar="SET.json",
                          help="marker -> MPEG-4 feature point, head markers; None: the "
                          "names' own (FP2.1, HEAD1...), else the layout laughsynth-face-32")
    retarget.add_argument("-o", "--output", default=None,
                          help="output BASE(.fap) or directory; None: NAME.fap beside the markers")
    retarget.add_argument("--fps", type=_fps, default=None,
                          help="frame rate of the .fap, 10 to 120; None: the capture's (Greta "
                          "plays every file at 25 fps)")
    retarget.add_argument("--neutral-frame", type=_seed, default=None, metavar="N",
                          help="0-based frame of the neutral face; None: the stillest 0.2 s "
                          "before the laugh (in the transcript's leading silence, else in the "
                          "first third of the take)")
    retarget.add_argument("--transcript", "-t", type=_path, default=None,
                          help="the take's transcript (.lab, .TextGrid, .json; starting with "
                          "the capture): the neutral face is searched in its leading silence")
    retarget.add_argument("--up", choices=("auto", "+x", "-x", "+y", "-y", "+z", "-z"),
                          default="auto", help="the lab axis pointing up (auto: the one "
                          "nearest to the face's eyes-over-mouth direction)")
    retarget.add_argument("--units", choices=("mm", "cm", "m"), default=None,
                          help="length unit of a CSV/TSV without a '# units:' line; None: mm "
                          "(C3D and TRC files state theirs)")
    retarget.add_argument("--capture-fps", type=_bounded(float, 1.0, 10000.0, "a number"),
                          default=None, metavar="HZ",
                          help="frame rate of a CSV/TSV that has frame numbers but no time "
                          "stamps and no '# fps:' line")
    retarget.add_argument("--lowpass", type=_bounded(float, 0.5, 1000.0, "a number"),
                          default=None, metavar="HZ",
                          help="zero-phase low-pass of the trajectories at HZ; None: none")
    retarget.add_argument("--max-gap", type=_bounded(float, 0.0, 10.0, "a number"), default=0.1,
                          metavar="S", help="longest gap filled by interpolation, seconds")
    retarget.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    retarget.set_defaults(func=_cmd_retarget)


def _cmd_retarget(args) -> int:
    from .capture.retargeting import capture_name, retarget_file

    stem = capture_name(args.markers)
    target = output_base(args.output, args.markers.with_name(stem + ".c3d"))
    target = target.with_name(target.name + ".fap")
    result = retarget_file(args.markers, args.markerset, units=args.units,
                           capture_fps=args.capture_fps, transcript=args.transcript,
                           neutral_frame=args.neutral_frame, up=args.up,
                           lowpass_hz=args.lowpass, max_gap_s=args.max_gap, name=stem)
    if args.fps is not None:
        result = result.resampled(args.fps)
    if result.fps != GRETA_FPS:
        warnings.warn(f"{target.name} is at {result.fps:g} fps: Greta plays every file at "
                      f"{GRETA_FPS:g} fps whatever its header says (give --fps 25 for Greta)",
                      UserWarning, stacklevel=2)
    result.write(target)
    if not args.quiet:
        print(f"wrote {target}\n  " + result.summary().replace("\n", "\n  "))
    return 0


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False


def _is_greta_wav(path: Path) -> bool:
    from .io.audio import audio_format

    try:
        info = audio_format(path)
    except InputError:  # any unreadable file is simply "not Greta's format"
        return False
    return (info.format == "WAV" and info.subtype == "PCM_16" and info.channels == 1
            and info.sample_rate == 16000)


def _cmd_render(args) -> int:
    from .pipeline import render

    for path, what in ((args.audio, "audio"), (args.transcript, "transcript")):
        if path is None:
            continue
        if not path.exists():
            raise InputError(f"{what} file not found", path)
        if path.is_dir():
            raise InputError(f"{what} is a directory, not a file", path)
    base = output_base(args.output, args.audio)
    if args.save_transcript is not None:
        from .cli_transcribe import check_transcript_output

        if args.transcript is not None:
            raise InputError("--save-transcript keeps an automatic transcript; with "
                             "--transcript there is none", args.save_transcript)
        check_transcript_output(args.save_transcript, "--save-transcript",
                                created_folder=base.parent)
    if args.model is not None and not args.model.is_dir():
        raise InputError("model directory not found", args.model)
    from .export.outputs import DEFAULT_RENDER_FORMATS, output_paths

    formats = tuple(args.format or DEFAULT_RENDER_FORMATS)
    if args.preview and "mp4" not in formats:
        formats += ("mp4",)
    targets = output_paths(base, formats)
    for target in targets.values():
        if args.transcript is not None and _same_file(target, args.transcript) or \
                _same_file(target, args.audio) and \
                target.suffix != ".wav":
            raise InputError("output would overwrite an input; choose another -o", target)
    keep_wav = "wav" in targets and _same_file(targets["wav"], args.audio)
    if keep_wav and not _is_greta_wav(args.audio):
        raise InputError(
            "output BASE.wav would overwrite the input audio, which is not 16 kHz mono "
            "16-bit PCM; choose another -o", targets["wav"],
        )
    preview_sheet = None
    if "mp4" in formats or args.preview_sheet is not None:
        from .preview import check_output, require_preview_extra

        require_preview_extra()  # refuse now, not after the render
        if args.preview_sheet is not None:
            preview_sheet = check_output(args.preview_sheet, ".png", "--preview-sheet")
    if args.fps != GRETA_FPS:
        warnings.warn(f"--fps {args.fps:g}: Greta plays every file at {GRETA_FPS:g} fps "
                      "whatever its header says (other players read the header)", UserWarning,
                      stacklevel=2)
    audio, transcript = args.audio, args.transcript
    if transcript is None:  # transcribed here, not in render, to report and keep it
        from .transcriber import read_and_transcribe

        audio, transcript = read_and_transcribe(args.audio)
    animation = render(
        audio, transcript, model=args.model, seed=args.seed,
        intensity=args.intensity, velocity=args.velocity, fps=args.fps, tier=args.tier,
        unknown_labels=args.unknown_labels, body=args.body,
    )
    from .export import save_outputs

    # the input already is Greta's 16 kHz copy: leave it untouched (the video still has sound)
    written = save_outputs(animation, base, [f for f in formats if not (keep_wav and f == "wav")])
    if args.transcript is None:
        _report_automatic(args, transcript)
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in written)}"
              + (f" (kept {targets['wav']} as the audio)" if keep_wav else ""))
        print("  " + _render_summary(animation))
    if preview_sheet is not None:
        from .export.outputs import preview_motion
        from .preview import write_previews

        for info in write_previews(preview_motion(animation, base), None, preview_sheet):
            if not args.quiet:
                print(info.summary())
    return 0


def _report_automatic(args, transcript) -> None:
    """Say on stderr that the transcript was made here (and keep it with --save-transcript)."""
    from .cli_transcribe import transcript_summary, write_transcript

    kept = ""
    if args.save_transcript is not None:
        write_transcript(args.save_transcript, transcript)
        kept = f"; kept in {args.save_transcript}"
    print(f"laughsynth: no --transcript: transcribed {args.audio} automatically "
          f"({transcript_summary(transcript)}{kept})", file=sys.stderr)


def _render_summary(animation) -> str:
    """One line: frames, burst rate, intensity, and where the shoulder F1 came from."""
    meta = animation.meta
    rate = f"{meta.burst_rate_hz:.2f} Hz" if meta.burst_rate_hz else "n/a"
    where = {
        "burst rate": "the burst rate",
        "velocity": "--velocity",
        "model mean": "the model's mean, no burst rate in the transcript",
    }.get(meta.shoulder_f1_source, "")
    shoulder = (f"; shoulder F1 {meta.shoulder_f1_hz:.2f} Hz (from {where})"
                if meta.shoulder_f1_hz else "; no laughter in the transcript: the body rests")
    return (f"{animation.n_frames} frames at {animation.fps:g} fps; burst rate {rate}; "
            f"intensity {meta.intensity:.2f}{shoulder}")


def main(argv=None) -> int:
    parser = _build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            with terminate_as_exception():  # SIGTERM unwinds, so outputs are rolled back
                status = args.func(args)
        except InputError as exc:
            print(f"laughsynth: {exc}", file=sys.stderr)
            status = EXIT_BAD_INPUT
        except KeyboardInterrupt:
            print("laughsynth: interrupted", file=sys.stderr)
            status = 130
    for w in caught if status == 0 else ():  # on bad input the error line stands alone
        if issubclass(w.category, UserWarning):
            print(f"laughsynth: warning: {w.message}", file=sys.stderr)
    return status


if __name__ == "__main__":
    _status = main()
    import gc

    gc.freeze()  # the process ends next: see laughsynth._entry
    sys.exit(_status)
