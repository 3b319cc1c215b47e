"""Analysis jobs: rows in SQLite, each run in its own process, never in the request process.

The runner (a thread of the server) claims queued rows and starts one spawned process per
analysis, up to ``analysis_workers`` at a time. The process reports progress and learns of a
cancel through its own database connection; it writes its results into a folder renamed
into place at the end. A process that dies (a crash in a codec, say) fails its job and
nothing else. After a restart, jobs left running are requeued (or failed after two tries).
"""

from __future__ import annotations

import logging
import os
import shutil
import sqlite3
import statistics
import time
from dataclasses import dataclass
from multiprocessing.process import BaseProcess
from pathlib import Path

from backend import store, tiers
from backend.background import BackgroundLoop
from backend.db import connect
from backend.previews import PREVIEW_WIDTH, PreviewWriter, preview_dir
from backend.results import PairStore, write_results
from backend.settings import Settings
from pipeline.detector import STAGES, StageTimes, analyze, final_states
from pipeline.io.eaf import METHOD_TIER
from pipeline.io.video import iter_grey
from pipeline.params import Params
from pipeline.timeline import states_to_segments

log = logging.getLogger("spinphase.jobs")
CANCEL_GRACE_S = 10.0
ANALYSIS_NICENESS = 10


class CancelledError(Exception):
    """Raised inside an analysis process when its job was cancelled."""


@dataclass(frozen=True, slots=True)
class JobSpec:
    """Everything an analysis process needs (picklable, no connections)."""

    analysis_id: int
    db_path: Path
    video_path: Path
    results_dir: Path
    params: dict[str, object]
    fps: float
    start_frame: int
    end_frame: int
    progress_every: int
    previews_dir: Path | None = None


def results_dir(settings: Settings, analysis_id: int) -> Path:
    """Where an analysis's results live once complete."""
    return settings.analyses_dir / str(analysis_id)


def run_job(job: JobSpec) -> None:
    """Body of an analysis process: analyse, write results, mark the row."""
    # A background job: reviewers' requests come first when the cores are busy.
    os.nice(ANALYSIS_NICENESS)
    conn = connect(job.db_path)
    previews = None if job.previews_dir is None else PreviewWriter(job.previews_dir, f"a{job.analysis_id}")
    try:
        params = Params.from_dict(dict(job.params))
        times, pairs, done = StageTimes(), PairStore.empty(), 0
        started = time.perf_counter()

        def on_frame(_index: int) -> None:
            nonlocal done
            done += 1
            if done % job.progress_every == 0:
                rate = done / max(time.perf_counter() - started, 1e-6)
                if store.set_progress(conn, job.analysis_id, done, rate):
                    raise CancelledError

        frames = iter_grey(
            job.video_path, params.process_width, params.process_height, job.start_frame, job.end_frame,
            on_preview=previews, preview_width=PREVIEW_WIDTH,
        )  # fmt: skip
        records = list(
            analyze(frames, params, job.fps, times, on_frame, first_frame=job.start_frame, on_measure=pairs)
        )
        wall = time.perf_counter() - started
        states = [s.value for s in final_states(records, params)]
        segments = states_to_segments(states, job.start_frame)
        timings = {s: statistics.median(times.ns[s]) / 1e6 for s in STAGES if times.ns[s]}
        timings["wall_s"] = wall
        durations: dict[str, float] = {}
        for seg in segments:
            durations[seg.label] = durations.get(seg.label, 0.0) + seg.length / job.fps
        rates = [
            abs(r.rotation_deg_s)
            for r, s in zip(records, states, strict=True)
            if s == "rotation" and r.rotation_deg_s
        ]
        summary = {
            "frames": len(records),
            "phase_durations_s": durations,
            "rotation_rate_deg_s": statistics.median(rates) if rates else None,
            "turns": sum(rates) / job.fps / 360 if rates else None,
        }
        shutil.rmtree(job.results_dir, ignore_errors=True)
        write_results(job.results_dir, records, pairs, segments, summary)
        if previews is not None:
            previews.finish()
            previews = None
        store.set_progress(conn, job.analysis_id, len(records), len(records) / max(wall, 1e-6))
        row = store.get_analysis(conn, job.analysis_id)
        if row is not None:  # None: the video was deleted meanwhile
            tiers.create_tier(
                conn,
                row.video_id,
                f"{METHOD_TIER} #{job.analysis_id}",
                "method",
                segments,
                "spinphase",
                analysis_id=job.analysis_id,
            )
        store.finish(conn, job.analysis_id, "done", timings=timings, frames_done=len(records))
    except CancelledError:
        store.finish(conn, job.analysis_id, "cancelled")
    except Exception as exc:  # the job fails with a message; the server is not affected
        store.finish(conn, job.analysis_id, "failed", error=f"{exc.__class__.__name__}: {exc}")
    finally:
        if previews is not None:
            previews.abandon()
        conn.close()


class JobRunner(BackgroundLoop):
    """Starts analysis processes for queued rows; watches, cancels and reaps them."""

    def __init__(self, settings: Settings) -> None:
        super().__init__("spinphase-jobs")
        self.settings = settings
        self._running: dict[int, tuple[BaseProcess, float | None]] = {}

    def start(self) -> None:
        """Recover jobs a previous process left running, then start the loop."""
        conn = connect(self.settings.db_path)
        requeued, failed = store.recover_interrupted(conn)
        conn.close()
        if requeued or failed:
            log.warning("after restart: %d analyses requeued, %d failed", requeued, failed)
        self._thread.start()

    def stop(self) -> None:
        """Stop the loop and terminate running analyses (they are requeued at the next start)."""
        self._halt()
        for process, _ in self._running.values():
            process.terminate()
            process.join(timeout=5)

    def _loop(self) -> None:
        conn = connect(self.settings.db_path)
        try:
            while not self._stop.is_set():
                self._reap(conn)
                while len(self._running) < self.settings.analysis_workers and not self._stop.is_set():
                    row = store.claim_next(conn)
                    if row is None:
                        break
                    self._launch(conn, row)
                self._sleep(0.25)
        finally:
            conn.close()

    def _launch(self, conn: sqlite3.Connection, row: store.AnalysisRow) -> None:
        video = store.get_video(conn, row.video_id)
        if video is None:
            store.finish(conn, row.id, "failed", error="the video was deleted")
            return
        start = video.start_frame or 0
        end = video.end_frame if video.end_frame is not None else video.frame_count
        job = JobSpec(
            analysis_id=row.id, db_path=self.settings.db_path,
            video_path=self.settings.media_dir / video.stored_name,
            results_dir=results_dir(self.settings, row.id),
            params=row.params, fps=float(video.fps), start_frame=start, end_frame=end,
            progress_every=self.settings.progress_every_frames,
            previews_dir=preview_dir(self.settings.previews_dir, video.id),
        )  # fmt: skip
        process = self._context.Process(
            target=run_job, args=(job,), name=f"spinphase-analysis-{row.id}", daemon=True
        )
        process.start()
        self._running[row.id] = (process, None)

    def _reap(self, conn: sqlite3.Connection) -> None:
        for analysis_id, (process, cancel_seen) in list(self._running.items()):
            if not process.is_alive():
                process.join()
                del self._running[analysis_id]
                row = store.get_analysis(conn, analysis_id)  # read after the exit: its last word counts
                if row is not None and row.status == "running":  # died without saying why
                    store.finish(
                        conn,
                        analysis_id,
                        "failed",
                        error=f"the analysis process died (exit code {process.exitcode})",
                    )
                continue
            row = store.get_analysis(conn, analysis_id)
            if row is None:  # its video was deleted: stop it and drop what it wrote
                process.terminate()
                process.join(timeout=5)
                del self._running[analysis_id]
                folder = results_dir(self.settings, analysis_id)
                for leftover in (folder, folder.with_name(folder.name + ".partial")):
                    shutil.rmtree(leftover, ignore_errors=True)
                continue
            if row.cancel_requested:
                if cancel_seen is None:
                    self._running[analysis_id] = (process, time.monotonic())
                elif time.monotonic() - cancel_seen > CANCEL_GRACE_S:
                    process.terminate()
                    process.join(timeout=5)
                    del self._running[analysis_id]
                    store.finish(conn, analysis_id, "cancelled")
