"""Playback proxies: a browser-playable copy of each video, made in the background after upload.

One spawned process at a time, at low priority, never in the request process; a video
whose proxy is missing (new, or the server stopped mid-way) is picked up again at start.
"""

from __future__ import annotations

import logging
import os
from multiprocessing.process import BaseProcess
from pathlib import Path

from backend import store
from backend.db import connect
from backend.services.background import BackgroundLoop
from backend.settings import Settings
from pipeline import write_proxy

log = logging.getLogger("spinphase.proxies")
PROXY_NICENESS = 15


def proxy_path(settings: Settings, video_id: int) -> Path:
    """Where a video's proxy lives."""
    return settings.data_dir / "proxies" / f"{video_id}.mp4"


def _make(source: Path, target: Path) -> None:
    os.nice(PROXY_NICENESS)
    write_proxy(source, target)


class ProxyRunner(BackgroundLoop):
    """Makes missing proxies, one process at a time."""

    def __init__(self, settings: Settings) -> None:
        super().__init__("spinphase-proxies")
        self.settings = settings
        self._process: BaseProcess | None = None

    def start(self) -> None:
        """Start making what is missing."""
        (self.settings.data_dir / "proxies").mkdir(parents=True, exist_ok=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop; a proxy in the making is abandoned (and made again at the next start)."""
        self._halt()
        if self._process is not None and self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5)

    def _missing(self) -> list[store.VideoRow]:
        conn = connect(self.settings.db_path)
        try:
            videos, _ = store.list_videos(conn, None, "created_at", False, 100_000, 0)
        finally:
            conn.close()
        return [v for v in videos if not proxy_path(self.settings, v.id).is_file()]

    def _loop(self) -> None:
        failed: set[int] = set()
        while not self._stop.is_set():
            todo = [v for v in self._missing() if v.id not in failed]
            if not todo:
                self._sleep(2.0)
                continue
            video = todo[0]
            source = self.settings.media_dir / video.stored_name
            self._process = self._context.Process(
                target=_make, args=(source, proxy_path(self.settings, video.id)), daemon=True
            )
            self._process.start()
            while self._process.is_alive() and not self._stop.is_set():
                self._process.join(timeout=0.5)
            if self._process.exitcode not in (0, None):
                log.warning(
                    "the playback proxy of video %d failed (exit %s)", video.id, self._process.exitcode
                )
                failed.add(video.id)
