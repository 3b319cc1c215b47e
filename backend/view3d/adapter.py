"""The 3D view through viser: one server per app process, a scene per review panel.

viser has no authentication, so it is started lazily on a loopback port with its share
button and logo off, and nobody talks to it directly: the app serves viser's client under its
own origin and bridges each websocket to the loopback port (:meth:`View3D.bridge`), binding
that viser client to the scene session it was opened for. Every client gets its own scene
(viser's per-client scene API), so tabs on different videos each see their own.

A session's nodes are added once and then updated in place as the playhead moves: the
primitives come from the pure functions of :mod:`backend.view3d.scene`.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import logging
import secrets
import statistics
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlsplit

import cv2
import numpy as np
import numpy.typing as npt
from starlette.websockets import WebSocket, WebSocketDisconnect

from backend.files.previews import read_preview
from backend.files.results import PairIndex, read_columns, read_json
from backend.view3d import scene
from pipeline import Grid, Params, eps_for, grid_for, vote_rotation

log = logging.getLogger(__name__)
MAX_SESSIONS = 64
CONNECT_TIMEOUT_S = 10.0
CLAIM_PARAM = "spinphase_claim"


def viser_client_html() -> bytes:
    """viser's prebuilt web client (one self-contained page shipped in its wheel)."""
    import viser

    return (Path(viser.__file__).parent / "client" / "build" / "index.html").read_bytes()


@dataclass(frozen=True, slots=True)
class SceneData:
    """What a session draws, read once from an analysis's results."""

    analysis_id: int
    video_id: int
    layout: scene.Layout
    fps: float
    states: list[str]
    attitudes: npt.NDArray[np.float64]
    track: scene.Segments
    trail: scene.Segments
    box: scene.Segments
    onsets: dict[str, int]
    grid: Grid
    eps: float
    eps_mode: str
    hfov_deg: float
    previews: Path
    pairs: PairIndex


def load_scene_data(
    analysis_id: int,
    video_id: int,
    params: dict[str, Any],
    fps: float,
    frame_count: int,
    results: Path,
    previews: Path,
) -> SceneData:
    """Everything static about an analysis's scene (the per-frame parts are read on each step)."""
    p = Params.from_dict(params)
    names = (
        "ar_peak_x",
        "ar_peak_y",
        "state",
        "camera_rate_deg_s",
        "camera_axis_x",
        "camera_axis_y",
        "camera_axis_z",
    )
    cols = read_columns(results, 0, frame_count, names)
    # Colours and phase buttons follow the method's timeline (what its tier shows), not the
    # raw per-frame states it was cleaned from.
    states = scene.frame_labels(read_json(results, "segments.json"), len(cols["state"]))
    cols["state"] = states
    layout = scene.Layout(p.process_width, p.process_height, len(states))
    axes = list(zip(cols["camera_axis_x"], cols["camera_axis_y"], cols["camera_axis_z"], strict=True))
    attitudes = scene.camera_attitudes(cols["camera_rate_deg_s"], axes, fps)
    return SceneData(
        analysis_id=analysis_id, video_id=video_id, layout=layout, fps=fps, states=cols["state"],
        attitudes=attitudes,
        track=scene.axis_track(layout, cols["ar_peak_x"], cols["ar_peak_y"], cols["state"]),
        trail=scene.attitude_trail(layout, attitudes, cols["state"]), box=scene.time_box(layout),
        onsets=scene.phase_onsets(cols["state"]),
        grid=grid_for(p), eps=eps_for(p), eps_mode=p.ar_eps_mode,
        hfov_deg=p.camera_hfov_deg, previews=previews, pairs=PairIndex(results),
    )  # fmt: skip


def frame_primitives(data: SceneData, frame: int) -> list[scene.Primitive]:
    """The current-frame nodes: picture, displacements, A_R height field and peak, playhead, camera."""
    layout, state = data.layout, data.states[frame]
    found = data.pairs.get(frame)
    pairs, kept = found if found is not None else (np.empty((0, 4), np.float32), np.empty(0, np.bool_))
    a_r = vote_rotation(pairs[kept, :2], pairs[kept, 2:], data.grid, data.eps, data.eps_mode)  # type: ignore[arg-type]
    out: list[scene.Primitive] = [
        scene.height_field(layout, frame, a_r.votes, data.grid),
        scene.peak_marker(layout, frame, a_r.peak()),
        scene.displacement_arrows(layout, frame, pairs, kept),
        scene.playhead_marker(layout, frame, state),
        scene.camera_frustum(layout, data.attitudes[frame], state, data.hfov_deg),
    ]
    jpeg = read_preview(data.previews, frame)
    if jpeg is not None:  # half size is plenty for a texture, and decodes in a fraction of the time
        image = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_REDUCED_COLOR_2)
        if image is not None:
            out.append(scene.frame_plane(layout, frame, np.ascontiguousarray(image[:, :, ::-1])))
    return out


class ClientScene:
    """One viser client's nodes and controls for a session; updated in place."""

    def __init__(self, client: Any, session: SceneSession) -> None:
        self.client = client
        self.session = session
        self.handles: dict[str, Any] = {}
        self._last: dict[tuple[int, str], Any] = {}
        self._applying = False
        data = session.data
        sc = client.scene
        sc.set_up_direction("+y")
        for static in (data.box, data.track, data.trail):
            self.handles[static.name] = sc.add_line_segments(
                static.name, static.points, static.colors, thickness=static.thickness
            )
        gui = client.gui
        self.slider = gui.add_slider("frame", min=0, max=max(data.layout.frame_count - 1, 1), step=1,
                                     initial_value=session.frame)  # fmt: skip
        self.status = gui.add_markdown("")
        step = gui.add_button_group("step", ("◀ frame", "frame ▶"))
        step.on_click(
            lambda event: self._from_scene(
                self.session.frame + (1 if event.target.value == "frame ▶" else -1)
            )
        )
        for phase, onset in data.onsets.items():
            button = gui.add_button(f"{phase} onset · f {onset}")
            button.on_click(lambda _event, f=onset: self._from_scene(f))
        self.slider.on_update(
            lambda _event: None if self._applying else self._from_scene(int(self.slider.value))
        )
        # Start close to the current slice, a little to the side: the frame and its A_R face
        # the viewer, and the track and the camera's trail run off into the box behind them.
        z_now = data.layout.z(session.frame)
        client.camera.position = (1.3, 0.9, z_now + 2.4)
        client.camera.look_at = (-0.2, 0.0, z_now)
        self.apply(session.frame, frame_primitives(data, session.frame))

    def _from_scene(self, frame: int) -> None:
        self.session.set_frame(frame, from_scene=True)

    def _set(self, handle: Any, name: str, value: Any) -> None:
        """Assign a handle's property only when it changed (each assignment is a message)."""
        key = (id(handle), name)
        if self._last.get(key) != value:
            setattr(handle, name, value)
            self._last[key] = value

    def apply(self, frame: int, primitives: list[scene.Primitive]) -> None:
        """Put the frame's primitives on the client: new nodes once, then their values only."""
        sc = self.client.scene
        put = self._set
        with self.client.atomic():
            for p in primitives:
                handle = self.handles.get(p.name)
                if isinstance(p, scene.Points):
                    if handle is None:
                        handle = sc.add_point_cloud(
                            p.name, p.positions, p.colors, point_size=p.size, point_shape="square"
                        )
                    else:
                        handle.points, handle.colors = p.positions, p.colors
                        put(handle, "point_size", p.size)
                elif isinstance(p, scene.Segments):
                    if handle is None:
                        handle = sc.add_line_segments(p.name, p.points, p.colors, thickness=p.thickness)
                    else:
                        handle.points, handle.colors = p.points, p.colors
                elif isinstance(p, scene.Marker):
                    if handle is None:
                        handle = sc.add_icosphere(
                            p.name, radius=max(p.radius, 1e-3), color=p.color, position=p.position
                        )
                    else:
                        put(handle, "position", p.position)
                        put(handle, "color", p.color)
                    put(handle, "visible", p.radius > 0)
                elif isinstance(p, scene.Plane):
                    if handle is None:
                        handle = sc.add_image(
                            p.name, p.image, p.width, p.height, position=p.position, jpeg_quality=80
                        )
                    else:
                        handle.image = p.image
                        put(handle, "position", p.position)
                elif isinstance(p, scene.Frustum):
                    if handle is None:
                        handle = sc.add_camera_frustum(p.name, p.fov_rad, p.aspect, scale=0.3, color=p.color,
                                                       wxyz=p.wxyz, position=p.position)  # fmt: skip
                    else:
                        put(handle, "wxyz", p.wxyz)
                        put(handle, "color", p.color)
                self.handles[p.name] = handle
            self._applying = True
            try:
                self.slider.value = frame
            finally:
                self._applying = False
            state = self.session.data.states[frame]
            seconds = frame / self.session.data.fps
            self.status.content = f"**f {frame}** · {int(seconds // 60):02d}:{seconds % 60:05.2f} · {state}"


@dataclass
class SceneSession:
    """A scene for one review panel: its data, its playhead, its viser clients and listeners."""

    id: str
    data: SceneData
    frame: int = 0
    clients: dict[int, ClientScene] = field(default_factory=dict)
    listeners: list[tuple[asyncio.AbstractEventLoop, asyncio.Queue[int]]] = field(default_factory=list)
    update_ms: list[float] = field(default_factory=list)
    viewers: list[str] = field(default_factory=list)  # the app URLs its websockets came in on
    sent: int = 0  # messages carried from viser to its viewers
    touched: float = field(default_factory=time.monotonic)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def set_frame(self, frame: int, from_scene: bool = False) -> float:
        """Move the scene's playhead; a move made in the scene is told to the review page. Returns ms."""
        began = time.perf_counter()
        frame = min(max(int(frame), 0), self.data.layout.frame_count - 1)
        with self.lock:
            self.touched = time.monotonic()
            self.frame = frame
            if self.clients:
                primitives = frame_primitives(self.data, frame)
                for client in list(self.clients.values()):
                    client.apply(frame, primitives)
        if from_scene:
            for loop, queue in list(self.listeners):
                with contextlib.suppress(RuntimeError):  # that page's loop is gone
                    loop.call_soon_threadsafe(_offer, queue, frame)
        spent = (time.perf_counter() - began) * 1000
        if self.clients:
            self.update_ms.append(spent)
            del self.update_ms[:-500]
        return spent

    def describe(self) -> dict[str, Any]:
        """What the scene holds, for the API and its tests."""
        with self.lock:
            nodes = sorted({name for c in self.clients.values() for name in c.handles})
            ms = list(self.update_ms)
        return {
            "id": self.id, "analysis_id": self.data.analysis_id, "video_id": self.data.video_id,
            "frame": self.frame, "clients": len(self.clients), "nodes": nodes, "updates": len(ms),
            "update_ms_median": statistics.median(ms) if ms else None, "viewers": list(self.viewers),
            "sent": self.sent,
        }  # fmt: skip


@dataclass
class _Claim:
    session: SceneSession
    done: threading.Event = field(default_factory=threading.Event)
    client: Any = None


class View3D:
    """The app's viser server (started on first use) and its scene sessions."""

    def __init__(self, host: str = "127.0.0.1") -> None:
        self.host = host
        self._server: Any = None
        self._start_lock = threading.Lock()
        self._sessions: dict[str, SceneSession] = {}
        # Connections to viser on their way to a scene, by the secret in their URL: a client
        # that reaches the loopback port by itself names none and is given no scene.
        self._claims: dict[str, _Claim] = {}

    @property
    def running(self) -> bool:
        """Whether the viser server has been started."""
        return self._server is not None

    def server(self) -> Any:
        """The viser server, started on first call, on a free loopback port."""
        with self._start_lock:
            if self._server is None:
                import viser

                with contextlib.redirect_stdout(io.StringIO()):  # its banner names the bare port
                    server = viser.ViserServer(host=self.host, port=0, verbose=False)
                server.gui.configure_theme(show_logo=False, show_share_button=False, dark_mode=True)
                # A client can still ask for a share link (a tunnel through viser's public relay)
                # without the button: refuse, so the scene never leaves this machine.
                setattr(server, "request_share_url", _refuse_share)  # noqa: B010 (an instance override)
                server.on_client_connect(self._on_connect)
                server.on_client_disconnect(self._on_disconnect)
                self._server = server
            return self._server

    def port(self) -> int:
        """The loopback port viser listens on (starting it when needed)."""
        return int(self.server().get_port())

    def create(self, data: SceneData, frame: int = 0) -> SceneSession:
        """A new session (the least recently used one without clients goes past the cap)."""
        session = SceneSession(
            secrets.token_urlsafe(18), data, min(max(frame, 0), data.layout.frame_count - 1)
        )
        idle = sorted((s for s in self._sessions.values() if not s.clients), key=lambda s: s.touched)
        for old in idle[: max(0, len(self._sessions) + 1 - MAX_SESSIONS)]:
            self._sessions.pop(old.id, None)
        self._sessions[session.id] = session
        return session

    def get(self, session_id: str) -> SceneSession | None:
        """A live session, or None."""
        return self._sessions.get(session_id)

    def close_session(self, session_id: str) -> bool:
        """Forget a session (its clients keep what they show until they disconnect)."""
        return self._sessions.pop(session_id, None) is not None

    def _claim_secret(self, client: Any) -> str | None:
        """The claim secret in the URL the client connected to viser with."""
        # viser keeps each client's websocket connection (and its request) by client id.
        live = getattr(getattr(self._server, "_websock_server", None), "_live_connections", {})
        connection = live.get(client.client_id)
        request = getattr(connection, "request", None)
        if request is None:
            return None
        found = parse_qs(urlsplit(request.path).query).get(CLAIM_PARAM)
        return found[0] if found else None

    def _on_connect(self, client: Any) -> None:
        secret = self._claim_secret(client)
        claim = self._claims.pop(secret, None) if secret else None
        if claim is None:  # someone reached the loopback port without going through the app
            client.gui.add_markdown("Open the 3D view from a SpinPhase review page.")
            return
        claim.client = client
        claim.done.set()

    def _on_disconnect(self, client: Any) -> None:
        for session in list(self._sessions.values()):
            with session.lock:
                session.clients.pop(client.client_id, None)

    async def bridge(
        self, websocket: WebSocket, session: SceneSession, still_allowed: Callable[[], bool] = lambda: True
    ) -> None:
        """Carry one browser websocket to viser and back, binding its client to ``session``,
        until either side closes or ``still_allowed()`` (asked every second) turns false."""
        offered = list(websocket.scope.get("subprotocols") or [])
        protocol = next((p for p in offered if p.startswith("viser-v")), None)
        if protocol is None:
            await websocket.close(code=1002, reason="not a viser client")
            return
        try:
            await self._bridge(websocket, session, protocol, still_allowed)
        except Exception:
            log.exception("the 3D view's websocket for scene %s failed", session.id)
            with contextlib.suppress(RuntimeError):
                await websocket.close(code=1011, reason="the 3D view failed: see the server log")

    async def _bridge(
        self, websocket: WebSocket, session: SceneSession, protocol: str, still_allowed: Callable[[], bool]
    ) -> None:
        from websockets.asyncio.client import connect
        from websockets.typing import Subprotocol

        port = await asyncio.to_thread(self.port)
        await websocket.accept(subprotocol=protocol)
        secret = secrets.token_urlsafe(24)
        claim = _Claim(session)
        self._claims[secret] = claim
        try:
            upstream = await connect(
                f"ws://127.0.0.1:{port}/?{CLAIM_PARAM}={secret}", subprotocols=[Subprotocol(protocol)],
                max_size=None, compression=None, open_timeout=CONNECT_TIMEOUT_S,
            )  # fmt: skip
        except BaseException:
            self._claims.pop(secret, None)
            raise

        async def browser_to_viser() -> None:
            while True:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    return
                data = message.get("bytes")
                await upstream.send(data if data is not None else message.get("text") or "")

        async def viser_to_browser() -> None:
            async for data in upstream:
                session.sent += 1
                if isinstance(data, bytes):
                    await websocket.send_bytes(data)
                else:
                    await websocket.send_text(data)

        # Carry messages from the start: viser counts a client as connected (and calls back)
        # only after the client's first camera message has come through.
        async def while_allowed() -> None:
            while still_allowed():
                await asyncio.sleep(1.0)

        tasks = [
            asyncio.create_task(browser_to_viser()),
            asyncio.create_task(viser_to_browser()),
            asyncio.create_task(while_allowed()),
        ]
        try:
            try:  # a silent browser times out here, holding up no one else's scene
                bound = await asyncio.to_thread(claim.done.wait, CONNECT_TIMEOUT_S)
            finally:
                self._claims.pop(secret, None)
            client = claim.client if bound else None
            if client is None:
                log.error("scene %s: the 3D client sent nothing in %s s", session.id, CONNECT_TIMEOUT_S)
                return

            def attach() -> None:
                built = ClientScene(client, session)
                with session.lock:
                    session.clients[client.client_id] = built
                    session.viewers.append(str(websocket.url))

            await asyncio.to_thread(attach)
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        except WebSocketDisconnect:
            pass
        finally:
            for task in tasks:
                task.cancel()
            await upstream.close()
            with contextlib.suppress(RuntimeError):
                await websocket.close()

    def stop(self) -> None:
        """Stop viser (at app shutdown)."""
        with self._start_lock:
            if self._server is not None:
                self._server.stop()
                self._server = None


def _refuse_share(*_args: object, **_kwargs: object) -> None:
    log.warning("a 3D client asked for a public share link: refused (the view is served by the app only)")


def _offer(queue: asyncio.Queue[int], frame: int) -> None:
    """Queue a frame for a listener; a listener that stopped reading loses the oldest."""
    if queue.full():
        queue.get_nowait()
    queue.put_nowait(frame)


def subscribe(session: SceneSession) -> tuple[asyncio.Queue[int], Callable[[], None]]:
    """A queue of frames chosen in the scene, and the call that ends the subscription."""
    loop = asyncio.get_running_loop()
    queue: asyncio.Queue[int] = asyncio.Queue(maxsize=256)
    entry = (loop, queue)
    session.listeners.append(entry)
    return queue, lambda: session.listeners.remove(entry) if entry in session.listeners else None
