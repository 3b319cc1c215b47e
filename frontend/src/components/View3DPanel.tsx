// The 3D view (viser) in a panel: its own scene per panel, on the review page's playhead both
// ways. The page sends each playhead move to the scene (the latest one only while one is on
// its way); moves made in the scene's own controls come back as server-sent events.
import { useEffect, useRef, useState } from "react";
import { api, must, type Schemas } from "../api/client";

type Scene = Schemas["SceneOut"];

export function View3DPanel(props: { analysisId: number; frame: number; onSeek: (frame: number) => void; onClose: () => void }): React.JSX.Element {
  const { analysisId } = props;
  const [scene, setScene] = useState<Scene | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [large, setLarge] = useState(false);
  const sent = useRef<{ frame: number; busy: boolean; pending: number | null }>({ frame: -1, busy: false, pending: null });
  const seek = useRef(props.onSeek);
  seek.current = props.onSeek;
  const startFrame = useRef(props.frame);
  const box = useRef<HTMLElement>(null);
  // Opened where the side panels may be scrolled away: brought into view, never opened unseen.
  useEffect(() => {
    box.current?.scrollIntoView({ block: "nearest" }); // (a promise in newer browsers: not a cleanup)
  }, []);

  useEffect(() => {
    let live = true;
    let opened: Scene | null = null;
    must(api.POST("/api/analyses/{analysis_id}/scene", { params: { path: { analysis_id: analysisId } }, body: { frame: startFrame.current } })).then(
      (s) => {
        if (!live) {
          void api.DELETE("/api/scenes/{scene_id}", { params: { path: { scene_id: s.id } } });
          return;
        }
        opened = s;
        sent.current = { frame: s.frame, busy: false, pending: null };
        setScene(s);
      },
      (e: Error) => live && setError(e.message),
    );
    return () => {
      live = false;
      if (opened) void api.DELETE("/api/scenes/{scene_id}", { params: { path: { scene_id: opened.id } } });
    };
  }, [analysisId]);

  // Moves made in the scene (its slider and phase buttons) move the page.
  useEffect(() => {
    if (!scene) return;
    const events = new EventSource(`/api/scenes/${scene.id}/events`);
    events.addEventListener("frame", (e) => {
      const frame = (JSON.parse((e as MessageEvent<string>).data) as { frame: number }).frame;
      sent.current.frame = frame; // the scene is there already: do not send it back
      seek.current(frame);
    });
    return () => events.close();
  }, [scene]);

  // The page's playhead moves the scene.
  useEffect(() => {
    if (!scene) return;
    const state = sent.current;
    const send = (frame: number): void => {
      state.busy = true;
      state.frame = frame;
      void api.PUT("/api/scenes/{scene_id}/frame", { params: { path: { scene_id: scene.id } }, body: { frame } }).finally(() => {
        state.busy = false;
        const next = state.pending;
        state.pending = null;
        if (next !== null && next !== state.frame) send(next);
      });
    };
    if (props.frame === state.frame) return;
    if (state.busy) state.pending = props.frame;
    else send(props.frame);
  }, [scene, props.frame]);

  return (
    <section ref={box} className={`panel view3d${large ? " large" : ""}`} aria-label="3D view">
      <div className="view3d-bar">
        <strong>3D</strong>
        <span className="muted small">A_R over space-time, the rotation-axis track, the camera's attitude</span>
        <button type="button" onClick={() => setLarge((l) => !l)} aria-pressed={large} title="enlarge / shrink">
          {large ? "Shrink" : "Enlarge"}
        </button>
        <button type="button" onClick={props.onClose} title="close (v)">
          Close
        </button>
      </div>
      {error ? (
        <p className="error" role="alert">
          {error}
        </p>
      ) : scene ? (
        <iframe title="3D view" src={scene.url} data-testid="view3d-frame" data-scene={scene.id} />
      ) : (
        <p className="muted">Starting the 3D view…</p>
      )}
    </section>
  );
}
