"""Type stub: the names ``laughsynth`` loads lazily, so editors and type checkers see them."""

from .bml import realize_bml as realize_bml
from .bundle import ModelBundle as ModelBundle
from .bundle import load_model as load_model
from .bursts import burst_rate_hz as burst_rate_hz
from .bursts import estimate_intensity as estimate_intensity
from .errors import InputError as InputError
from .frontend import analyze_laugh as analyze_laugh
from .io.audio import load_audio as load_audio
from .io.mpeg4 import AnimationFile as AnimationFile
from .io.mpeg4 import read_bap as read_bap
from .io.mpeg4 import read_fap as read_fap
from .io.transcripts import read_transcript as read_transcript
from .live import LiveFrame as LiveFrame
from .live import LiveLaugh as LiveLaugh
from .ondemand import laugh as laugh
from .pipeline import render as render
from .prosody import Prosody as Prosody
from .prosody import extract_prosody as extract_prosody
from .timeline import Animation as Animation
from .timeline import RenderInfo as RenderInfo
from .timeline import Track as Track
from .training import train as train
from .transcriber.training import train_transcriber as train_transcriber
from .transcriber.transcribe import transcribe as transcribe
from .transcript import Segment as Segment
from .transcript import Transcript as Transcript

__version__: str
__all__: list[str]
