"""Server settings: every value defaulted, overridable by ``SPINPHASE_*`` environment variables."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Where data lives and the limits the server enforces."""

    model_config = SettingsConfigDict(env_prefix="SPINPHASE_", frozen=True)

    data_dir: Path = Path("data")
    host: str = "127.0.0.1"
    port: int = 8000
    max_upload_bytes: int = 4 * 1024**3
    #: Any other request body (JSON): a tier of a 20-minute video is about 2 MB.
    max_body_bytes: int = 16 * 1024**2
    #: Uploads one user may have in flight at once.
    max_uploads_per_user: int = 2
    analysis_workers: int = 1
    #: A Dask scheduler (``tcp://host:8786``) to run analyses on; None: processes on this machine.
    dask_scheduler: str | None = None
    #: How long to try reaching it before analysing on this machine instead (logged).
    dask_connect_timeout_s: float = 20.0
    progress_every_frames: int = 10
    #: Build the routes, load first-use imports and freeze the loaded modules out of the
    #: collector at startup (0.3-0.4 s of CPU), so no first request pays for them on the
    #: event loop. A test suite that starts hundreds of apps in-process turns it off.
    warm_start: bool = True
    #: Reading an ``.eaf`` is linear and capped (size, tiers, annotations, slots): the largest
    #: legal file reads in 5-7 s here; past this limit (s) the server is overloaded and says so.
    eaf_limit_s: float = Field(default=30.0, gt=0)
    #: Proxy addresses whose ``X-Forwarded-For`` and ``X-Forwarded-Proto`` are believed (comma
    #: separated; ``*`` any: compose sets it, since only the host's loopback reaches the port).
    forwarded_allow_ips: str = "127.0.0.1"
    #: Mark the session cookie ``Secure`` whatever scheme a request arrived with (a TLS proxy
    #: that sends no ``X-Forwarded-Proto``); otherwise only requests seen as HTTPS get it.
    secure_cookies: bool = False
    #: The built browser app; None: ``frontend/dist`` of this source tree.
    frontend_dir: Path | None = None

    @property
    def db_path(self) -> Path:
        """The SQLite database file."""
        return self.data_dir / "spinphase.db"

    @property
    def media_dir(self) -> Path:
        """Uploaded videos, stored under generated names."""
        return self.data_dir / "media"

    @property
    def analyses_dir(self) -> Path:
        """One folder of results per analysis."""
        return self.data_dir / "analyses"

    @property
    def previews_dir(self) -> Path:
        """Frame previews written by analyses, one folder per video."""
        return self.data_dir / "previews"

    def prepare(self) -> None:
        """Create the data folders (first start)."""
        for folder in (self.data_dir, self.media_dir, self.analyses_dir, self.previews_dir):
            folder.mkdir(parents=True, exist_ok=True)
