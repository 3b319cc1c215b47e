"""Analysis jobs: rows in SQLite, each run by the executor, never in the request process.

The runner (a thread of the server) claims queued rows and submits each to the executor
(:mod:`pipeline.app.executor`): a spawned process per analysis on this machine, or a task on a
Dask cluster when ``SPINPHASE_DASK_SCHEDULER`` names one, up to the executor's worker count
at a time. Either way the task reports progress and learns of a cancel through its own
database connection, and writes its results into a folder renamed into place at the end, so
both engines behave the same. A task that dies (a crash in a codec, a killed worker) fails its
job and nothing else. After a restart, jobs left running are requeued (or failed after two
tries).
"""

from __future__ import annotations

import errno
import logging
import os
import re
import shutil
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from backend import store
from backend.db import Connection, connect, transaction
from backend.files.previews import PREVIEW_WIDTH, PreviewWriter, preview_dir
from backend.files.results import CHECKPOINT, ResultsWriter
from backend.services.background import BackgroundLoop
from backend.services.motion import write_motion
from backend.settings import Settings
from backend.store import tiers
from pipeline import (
    GYRO_TIER,
    METHOD_TIER,
    STAGES,
    Executor,
    FrameIndex,
    LocalExecutor,
    PairKeeper,
    Params,
    ScanProgress,
    StageTimes,
    Task,
    analyse_flight,
    analyse_stream,
    index_video,
    iter_grey,
    make_executor,
    phase_segments,
    read_views,
    spin_summary,
    summary_of,
    with_aircraft_masked,
    worth_scanning,
)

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


#: The folders of an absolute path (``/srv/data/media/``): the server's layout is nobody's business.
_FOLDERS = re.compile(r"(?<![\w.])(?:/[\w.+@~-]+)+/")


def without_paths(text: str) -> str:
    """``text`` with the folders of every absolute path left out (file names stay)."""
    return _FOLDERS.sub("", text)


def failure_message(exc: Exception) -> str:
    """Why an analysis failed, in words its user can act on (no server paths)."""
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return (
            "the disk is full: no space was left to write the analysis's previews or results; "
            "free space in the server's data folder and start the analysis again"
        )
    return without_paths(f"{exc.__class__.__name__}: {exc}")


def run_local_job(job: JobSpec) -> None:
    """An analysis in its own process on the server's machine, at a lower CPU priority."""
    # A background job: reviewers' requests come first when the cores are busy.
    os.nice(ANALYSIS_NICENESS)
    run_job(job)


def run_job(job: JobSpec) -> None:
    """Body of an analysis task: analyse, write results, mark the row."""
    conn = connect(job.db_path)
    previews = None if job.previews_dir is None else PreviewWriter(job.previews_dir, f"a{job.analysis_id}")
    writer: ResultsWriter | None = None
    try:
        params = Params.from_dict(dict(job.params))
        # The aircraft in view, found once and kept with the analysis: what it ran with is what
        # the review app shows, and a resumed job reads the same mask.
        masked = with_aircraft_masked(job.video_path, params)
        if masked != params:
            store.set_params(conn, job.analysis_id, masked.to_dict())
            params = masked
        times, done, resumed_at = StageTimes(), 0, None
        started = time.perf_counter()

        def on_frame(_index: int) -> None:
            nonlocal done
            done += 1
            if done % job.progress_every == 0:
                rate = done / max(time.perf_counter() - started, 1e-6)
                if store.set_progress(conn, job.analysis_id, done, rate):
                    raise CancelledError

        def skip_to(frames: int) -> None:  # a resumed job counts from where it was cut off
            nonlocal done
            done = frames

        index = index_video(job.video_path) if job.start_frame == 0 else None
        if (
            index is not None
            and job.end_frame >= index.frame_count
            and worth_scanning(index.frame_count, job.fps, params)
        ):
            # A whole flight: coarse to fine, written as it goes. Frames come from stretches,
            # so no previews are written (the review app decodes the frames it shows instead).
            if previews is not None:
                previews.abandon()
                previews = None
            writer, summary, resumed_at = _run_flight(
                job, conn, index, params, times, on_frame, skip_to, started
            )
        else:
            frames = iter_grey(
                job.video_path, params.process_width, params.process_height, job.start_frame, job.end_frame,
                on_preview=previews, preview_width=PREVIEW_WIDTH, skip_loop_filter=params.skip_loop_filter,
            )  # fmt: skip
            writer = ResultsWriter(job.results_dir)
            keeper = PairKeeper(then=writer.pairs)  # the turning frames' pairs, for the lenses
            timeline = analyse_stream(
                frames, params, job.fps, job.start_frame, times, on_frame, on_measure=keeper
            )
            writer.records(timeline.records)
            views = read_views(
                job.video_path, timeline.records, timeline.episodes, params, job.fps, job.start_frame,
                keeper.pairs,
            )  # fmt: skip
            summary = spin_summary(
                timeline.records, timeline.states, timeline.episodes, job.fps, job.start_frame, views
            )
        wall = time.perf_counter() - started
        states = writer.outcomes()
        segments = phase_segments(states, job.start_frame)
        timings = {s: statistics.median(times.ns[s]) / 1e6 for s in STAGES if times.ns[s]}
        timings["wall_s"] = wall
        if resumed_at is not None:  # this run's wall time covers only what came after it
            timings["resumed_at_frame"] = resumed_at
        shutil.rmtree(job.results_dir, ignore_errors=True)
        writer.finish(segments, summary)
        writer = None
        # The camera's own gyroscope, where the file has one: beside the results, before the
        # row says done (nothing reads a folder whose analysis is not done).
        motion = write_motion(
            job.results_dir, job.video_path, states, job.start_frame, params,
            None if index is None else index.times_s,
        )  # fmt: skip
        by_gyro = None if motion is None else motion[1]
        if previews is not None:
            previews.finish()
            previews = None
        store.set_progress(conn, job.analysis_id, len(states), len(states) / max(wall, 1e-6))
        # The tiers and "done" as one change: a server dying between them leaves the job to
        # run again, not a method tier whose name the rerun would then collide with.
        with transaction(conn):
            row = store.get_analysis(conn, job.analysis_id)
            if row is not None:  # None: the video was deleted meanwhile
                tiers.create_tier(
                    conn,
                    row.video_id,
                    f"{METHOD_TIER} #{row.number}",  # numbered per video, as the app shows it
                    "method",
                    segments,
                    "spinphase",
                    analysis_id=job.analysis_id,
                )
                if by_gyro is not None:  # the phases by the camera's gyroscope alone, to compare
                    tiers.create_tier(
                        conn, row.video_id, f"{GYRO_TIER} #{row.number}", "method",
                        by_gyro.segments, "spinphase", analysis_id=job.analysis_id,
                    )  # fmt: skip
            store.finish(conn, job.analysis_id, "done", timings=timings, frames_done=len(states))
    except CancelledError:
        _abandon(writer, previews)
        writer = previews = None
        store.finish(conn, job.analysis_id, "cancelled")
    except Exception as exc:  # the job fails with a message; the server is not affected
        _abandon(writer, previews)
        writer = previews = None
        store.finish(conn, job.analysis_id, "failed", error=failure_message(exc))
    finally:
        _abandon(writer, previews)
        conn.close()


def _abandon(writer: ResultsWriter | None, previews: PreviewWriter | None) -> None:
    """Remove what an analysis that did not finish had written: never shown, and it may be
    what filled the disk. Before its row says so, so a cancelled or failed row never has a
    half-written folder beside it."""
    if writer is not None:
        writer.abandon()
    if previews is not None:
        previews.abandon()


def _run_flight(
    job: JobSpec,
    conn: Connection,
    index: FrameIndex,
    params: Params,
    times: StageTimes,
    on_frame: Callable[[int], None],
    skip_to: Callable[[int], None],
    started: float,
) -> tuple[ResultsWriter, dict[str, Any], int | None]:
    """A whole flight analysed into its results folder, stretch by stretch; resumed from the
    last stretch a cut-off run of the same job finished (same video, same parameters). The
    writer, the summary, and the frame it resumed at (None: from the start)."""
    key = {"params": job.params, "frames": index.frame_count, "video": job.video_path.name}
    resumed = ResultsWriter.resume(job.results_dir)
    progress = None
    if resumed is not None and resumed[1].get("identity") == key and "progress" in resumed[1]:
        writer, state = resumed
        progress = ScanProgress.from_dict(state["progress"])
        log.info("analysis %d resumes at frame %d", job.analysis_id, progress.frames_done)
        skip_to(progress.frames_done)
    else:
        if resumed is not None:
            resumed[0].abandon()
        writer = ResultsWriter(job.results_dir)
    sampled = 0

    def on_sample(frame: int) -> None:
        # The coarse pass shows its position through the file (the fine pass then counts
        # frames from 0), and a cancel is heard within ten samples.
        nonlocal sampled
        sampled += 1
        rate = frame / max(time.perf_counter() - started, 1e-6)
        if sampled % 10 == 0 and store.set_progress(conn, job.analysis_id, frame, rate):
            raise CancelledError

    writer.identity = key  # saved with every checkpoint: a resume must be of this job
    final = analyse_flight(
        job.video_path, index, params, job.fps, writer, progress, times, on_frame, on_sample
    )
    counts: dict[str, int] = {}
    for phase in writer.outcomes():
        counts[phase.value] = counts.get(phase.value, 0) + 1
    resumed_at = None if progress is None else progress.frames_done
    return writer, summary_of(index.frame_count, counts, final.spins, job.fps), resumed_at


def remove_leftovers(settings: Settings, conn: Connection) -> list[str]:
    """At startup, before any upload or analysis runs: remove what an ended process half wrote.

    Unfinished results and previews (``*.partial`` folders) and media files no video row names
    (an upload cut off by a restart) are never shown and never complete, so they go; but the
    results of a queued analysis with a checkpoint stay, for it to resume. Returns the names
    removed, relative to the data folder.
    """
    removed: list[str] = []
    queued = {str(i) for i in store.queued_analysis_ids(conn)}
    for root in (settings.analyses_dir, settings.previews_dir):
        for leftover in sorted(root.glob("*.partial")) if root.is_dir() else []:
            resumable = root == settings.analyses_dir and (leftover / CHECKPOINT).is_file()
            if resumable and leftover.name.removesuffix(".partial") in queued:
                continue  # a whole flight cut off after a stretch: its job resumes there
            shutil.rmtree(leftover, ignore_errors=True)
            removed.append(str(leftover.relative_to(settings.data_dir)))
    known = set(store.stored_names(conn).values())
    for path in sorted(settings.media_dir.iterdir()) if settings.media_dir.is_dir() else []:
        if path.is_file() and path.name not in known:
            path.unlink(missing_ok=True)
            removed.append(str(path.relative_to(settings.data_dir)))
    return removed


class JobRunner(BackgroundLoop):
    """Submits queued rows to the executor; watches, cancels and reaps their tasks."""

    def __init__(self, settings: Settings) -> None:
        super().__init__("spinphase-jobs")
        self.settings = settings
        self.executor: Executor | None = None
        self._running: dict[int, tuple[Task[None], float | None]] = {}

    def start(self) -> None:
        """Recover what a previous process left behind, then start the loop."""
        conn = connect(self.settings.db_path)
        try:
            requeued, failed = store.recover_interrupted(conn)
            removed = remove_leftovers(self.settings, conn)
        finally:
            conn.close()
        if requeued or failed:
            log.warning("after restart: %d analyses requeued, %d failed", requeued, failed)
        if removed:
            log.warning("after restart: removed %d unfinished file(s): %s", len(removed), ", ".join(removed))
        self._thread.start()

    def _drop_partials(self, conn: Connection, analysis_id: int, video_id: int) -> None:
        """What a task that died had half written: never shown, so removed."""
        folder = results_dir(self.settings, analysis_id)
        previews = preview_dir(self.settings.previews_dir, video_id)
        for leftover in (
            folder.with_name(folder.name + ".partial"),
            previews.with_name(f"{previews.name}.a{analysis_id}.partial"),
        ):
            shutil.rmtree(leftover, ignore_errors=True)

    def _connect(self) -> Executor:
        """The configured executor; without a reachable Dask scheduler, processes here (logged)."""
        scheduler = self.settings.dask_scheduler
        try:
            return make_executor(
                scheduler, self.settings.analysis_workers, self.settings.dask_connect_timeout_s
            )
        except (OSError, TimeoutError, ValueError) as exc:
            log.error("Dask scheduler %s unreachable (%s): analyses run on this machine", scheduler, exc)
            return LocalExecutor(self.settings.analysis_workers)

    def stop(self) -> None:
        """Stop the loop and end running analyses (they are requeued at the next start)."""
        self._halt()
        for task, _ in self._running.values():
            task.kill()
        if self.executor is not None:
            self.executor.close()

    def _loop(self) -> None:
        # Connected here, not in start(): an unreachable cluster must not hold up the server.
        self.executor = self._connect()
        conn = connect(self.settings.db_path)
        try:
            while not self._stop.is_set():
                self._reap(conn)
                assert self.executor is not None
                while len(self._running) < self.executor.workers and not self._stop.is_set():
                    row = store.claim_next(conn)
                    if row is None:
                        break
                    self._launch(conn, row)
                self._sleep(0.25)
        finally:
            conn.close()

    def _spec(self, conn: Connection, row: store.AnalysisRow) -> JobSpec | None:
        """What a claimed analysis needs to run; None (and the row failed) without its video."""
        video = store.get_video(conn, row.video_id)
        if video is None:
            store.finish(conn, row.id, "failed", error="the video was deleted")
            return None
        start = video.start_frame or 0
        end = video.end_frame if video.end_frame is not None else video.frame_count
        return JobSpec(
            analysis_id=row.id, db_path=self.settings.db_path,
            video_path=self.settings.media_dir / video.stored_name,
            results_dir=results_dir(self.settings, row.id),
            params=row.params, fps=float(video.fps), start_frame=start, end_frame=end,
            progress_every=self.settings.progress_every_frames,
            previews_dir=preview_dir(self.settings.previews_dir, video.id),
        )  # fmt: skip

    def run_queued(self) -> int:
        """Run every queued analysis now, one after another, in the calling thread; return how
        many ran. For tests and scripts that do not test the process boundary (an app made with
        ``start_worker=False``): no process, no polling, the same job body."""
        if self.started:
            raise RuntimeError("the job loop is running: it runs the queue itself")
        conn = connect(self.settings.db_path)
        ran = 0
        try:
            while (row := store.claim_next(conn)) is not None:
                job = self._spec(conn, row)
                if job is not None:
                    run_job(job)
                    ran += 1
        finally:
            conn.close()
        return ran

    def _launch(self, conn: Connection, row: store.AnalysisRow) -> None:
        job = self._spec(conn, row)
        if job is None:
            return
        assert self.executor is not None
        # On this machine the job runs niced; a cluster's workers are there for the work.
        body = run_local_job if isinstance(self.executor, LocalExecutor) else run_job
        self._running[row.id] = (self.executor.submit(body, job, f"spinphase-analysis-{row.id}"), None)

    def _reap(self, conn: Connection) -> None:
        for analysis_id, (task, cancel_seen) in list(self._running.items()):
            if task.done():
                del self._running[analysis_id]
                row = store.get_analysis(conn, analysis_id)  # read after the end: its last word counts
                if row is not None and row.status == "running":  # died without saying why
                    why = task.failure() or "it ended without reporting"
                    error = without_paths(f"the analysis task failed: {why}")
                    store.finish(conn, analysis_id, "failed", error=error)
                    self._drop_partials(conn, analysis_id, row.video_id)
                continue
            row = store.get_analysis(conn, analysis_id)
            if row is None:  # its video was deleted: stop it and drop what it wrote
                task.kill()
                del self._running[analysis_id]
                folder = results_dir(self.settings, analysis_id)
                for leftover in (folder, folder.with_name(folder.name + ".partial")):
                    shutil.rmtree(leftover, ignore_errors=True)
                continue
            if row.cancel_requested:
                if cancel_seen is None:
                    self._running[analysis_id] = (task, time.monotonic())
                elif time.monotonic() - cancel_seen > CANCEL_GRACE_S:
                    task.kill()
                    del self._running[analysis_id]
                    self._drop_partials(conn, analysis_id, row.video_id)  # a killed task cleans nothing
                    store.finish(conn, analysis_id, "cancelled")
