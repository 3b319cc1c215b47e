"""SpinPhase pipeline: the spin-recovery phase method of Kapuscinski et al. (2020).

Pure core (arrays and :class:`~pipeline.method.params.Params` in, arrays and frozen dataclasses
out); only :mod:`pipeline.io` touches files and codecs. What other packages (the server)
use is exported here, in ``__all__``: they import from ``pipeline`` and never from its
modules (checked by ``tests/test_architecture.py``), so the modules can move.
"""

__version__ = "0.1.0"

# The version first: modules below read it while this package is still importing.
from pipeline.analysis.detector import STAGES, PairMeasure, Timeline, analyse_stream
from pipeline.analysis.evaluation import boundary_offsets, episode_agreement, score
from pipeline.app.aircraft import with_aircraft_masked
from pipeline.app.batch import find_videos
from pipeline.app.executor import Executor, LocalExecutor, Task, make_executor
from pipeline.app.gyro import GYRO_TIER, GyroPhases, gyro_phases, phases_from_track
from pipeline.app.scanning import RecordSink, ScanProgress, analyse_flight, analyse_scanned, quiet_record
from pipeline.app.timing import StageTimes
from pipeline.app.turns import PairKeeper, read_views
from pipeline.cues.gyro import RateAgreement
from pipeline.cues.gyro import agreement as gyro_agreement
from pipeline.cues.gyro import rate_per_frame as gyro_rate_per_frame
from pipeline.flight.coarse import worth_scanning
from pipeline.flight.debrief import (
    Check,
    KeyMoment,
    SpinBrief,
    SpinDebrief,
    debrief,
    key_moments,
    rotation_stop_s,
)
from pipeline.flight.episodes import Episode, episodes_of, phase_segments
from pipeline.flight.gyro_rules import gyro_timeline
from pipeline.flight.summary import spin_summary, summary_of
from pipeline.io.chapters import Chapter, join_chapters
from pipeline.io.eaf import (
    MAX_EAF_BYTES,
    METHOD_TIER,
    TRUTH_TIER,
    EafDocument,
    EafError,
    Tier,
    add_tier,
    new_document,
    parse_bytes,
    read_bytes,
    read_document,
    to_bytes,
)
from pipeline.io.motion import MotionTrack, frame_times_s, read_motion
from pipeline.io.stretches import FrameIndex, index_video
from pipeline.io.timeseries import TimeSeriesFiles, link_time_series, time_series_files
from pipeline.io.video import FrameReader, VideoError, VideoInfo, iter_grey, probe, write_proxy
from pipeline.method.detail import RevotedFrame, revote_frame
from pipeline.method.params import PRESETS, Params, ar_cells, current_names, describe, preset
from pipeline.method.record import COLUMN_NAMES, RECORD_COLUMNS, FrameRecord
from pipeline.method.timeline import (
    Segment,
    frame_to_ms,
    segments_to_frames,
    segments_to_ms,
    segments_to_states,
    states_to_segments,
)
from pipeline.method.types import PHASES, Grid, Phase
from pipeline.method.voting import eps_for, grid_for, vote_rotation

__all__ = [
    "COLUMN_NAMES",
    "GYRO_TIER",
    "MAX_EAF_BYTES",
    "METHOD_TIER",
    "PHASES",
    "PRESETS",
    "RECORD_COLUMNS",
    "STAGES",
    "TRUTH_TIER",
    "Chapter",
    "Check",
    "EafDocument",
    "EafError",
    "Episode",
    "Executor",
    "FrameIndex",
    "FrameReader",
    "FrameRecord",
    "Grid",
    "GyroPhases",
    "KeyMoment",
    "LocalExecutor",
    "MotionTrack",
    "PairKeeper",
    "PairMeasure",
    "Params",
    "Phase",
    "RateAgreement",
    "RecordSink",
    "RevotedFrame",
    "ScanProgress",
    "Segment",
    "SpinBrief",
    "SpinDebrief",
    "StageTimes",
    "Task",
    "Tier",
    "TimeSeriesFiles",
    "Timeline",
    "VideoError",
    "VideoInfo",
    "__version__",
    "add_tier",
    "analyse_flight",
    "analyse_scanned",
    "analyse_stream",
    "ar_cells",
    "boundary_offsets",
    "current_names",
    "debrief",
    "describe",
    "episode_agreement",
    "episodes_of",
    "eps_for",
    "find_videos",
    "frame_times_s",
    "frame_to_ms",
    "grid_for",
    "gyro_agreement",
    "gyro_phases",
    "gyro_rate_per_frame",
    "gyro_timeline",
    "index_video",
    "iter_grey",
    "join_chapters",
    "key_moments",
    "link_time_series",
    "make_executor",
    "new_document",
    "parse_bytes",
    "phase_segments",
    "phases_from_track",
    "preset",
    "probe",
    "quiet_record",
    "read_bytes",
    "read_document",
    "read_motion",
    "read_views",
    "revote_frame",
    "rotation_stop_s",
    "score",
    "segments_to_frames",
    "segments_to_ms",
    "segments_to_states",
    "spin_summary",
    "states_to_segments",
    "summary_of",
    "time_series_files",
    "to_bytes",
    "vote_rotation",
    "with_aircraft_masked",
    "worth_scanning",
    "write_proxy",
]
