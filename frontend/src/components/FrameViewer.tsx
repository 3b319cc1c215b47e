// The frame viewer: the exact frame (or t-1 and t blended) with overlays when paused or
// stepping; the proxy video while playing. The last frame stays up until the next is ready.
import { useEffect, useLayoutEffect, useRef, useState } from "react";
import type { FrameDetail } from "../api/client";
import { urls } from "../api/client";
import { prefetchOrder } from "../lib/cache";
import { type FramePoint, type MaskRect, onFrame, regionFrom } from "../lib/maskEdit";
import { type Drawn, FrameCanvas, OVERLAY_COLOURS, type Overlays } from "./FrameCanvas";
import type { FrameStore } from "./frameStore";
import { metrics, record } from "./metrics";

export interface PlayControl {
  readonly playing: boolean;
  readonly proxyReady: boolean;
  readonly fps: number;
  onFrame(frame: number): void;
  onEnded(): void;
}

export function FrameViewer(props: {
  store: FrameStore;
  frame: number;
  total: number;
  direction: 1 | -1;
  overlays: Overlays;
  /** The analysis's aircraft mask, drawn with the "aircraft mask" overlay. */
  mask: readonly MaskRect[];
  play: PlayControl;
  onDetail: (detail: FrameDetail | null) => void;
  /** An overlay switched on or off from the legend (its items are the switches). */
  onOverlay: (name: keyof Overlays, on: boolean) => void;
  /** While the mask is edited by hand: a drag on the frame adds a region, a click erases one. */
  maskEdit?: { onAdd: (region: MaskRect) => void; onErase: (at: FramePoint) => void } | null;
}): React.JSX.Element {
  const { store, frame, overlays, play, mask } = props;
  const canvasRef = useRef<HTMLCanvasElement>(null);
  const videoRef = useRef<HTMLVideoElement>(null);
  const painter = useRef<FrameCanvas | null>(null);
  const [drawn, setDrawn] = useState<Drawn & { frame: number }>({ frame: -1, kept: 0, rejected: 0, peak: false, masked: 0 });
  const onDetail = useRef(props.onDetail);
  onDetail.current = props.onDetail;
  // The drag in a ref, read by the next pointer event whether or not a render came between
  // (a quick click's up follows its down at once); the state only draws its outline.
  const drag = useRef<{ from: FramePoint; to: FramePoint } | null>(null);
  const [dragged, setDragged] = useState<{ from: FramePoint; to: FramePoint } | null>(null);
  const maskEdit = props.maskEdit ?? null;
  /** The pointer's place on the drawn frame, as fractions (null off it, unless clamped to its edge). */
  const pointAt = (e: React.PointerEvent<HTMLCanvasElement>, clamp = false): FramePoint | null => {
    const fit = painter.current?.lastFit;
    const box = e.currentTarget.getBoundingClientRect();
    return fit ? onFrame(e.clientX - box.left, e.clientY - box.top, fit, clamp) : null;
  };
  const fit = painter.current?.lastFit ?? null;

  useLayoutEffect(() => {
    const canvas = canvasRef.current;
    if (!canvas) return;
    painter.current = new FrameCanvas(canvas);
  }, []);

  // Draw the exact frame whenever the playhead, the overlays or the frame data change.
  useLayoutEffect(() => {
    if (play.playing && play.proxyReady) return;
    let live = true;
    const paint = (image: ImageBitmap, detail: FrameDetail | null): void => {
      if (!live || !painter.current) return;
      const previous = overlays.blend ? store.peekImage(frame - 1) ?? null : null;
      const result = painter.current.draw(image, previous, detail, overlays, mask);
      setDrawn({ ...result, frame });
      onDetail.current(detail);
      if (metrics.requestedFrame === frame && metrics.requestedAt > 0) {
        record(metrics.stepMs, performance.now() - metrics.requestedAt);
        metrics.requestedAt = 0;
      }
    };
    store.focus(overlays.blend && frame > 0 ? [frame, frame - 1] : [frame]);
    const image = store.peekImage(frame);
    const detail = store.peekDetail(frame);
    if (image && detail !== undefined) paint(image, detail);
    else {
      void Promise.all([store.image(frame), store.detail(frame), overlays.blend && frame > 0 ? store.image(frame - 1) : null])
        .then(([img, det]) => paint(img, det))
        .catch(() => undefined);
    }
    store.prefetch(prefetchOrder(frame, props.direction, play.playing ? 12 : 8, 3, props.total));
    return () => {
      live = false;
    };
  }, [store, frame, overlays, mask, play.playing, play.proxyReady, props.direction, props.total]);

  // Playback through the proxy: the playhead follows the presented video frame.
  // biome-ignore lint/correctness/useExhaustiveDependencies: started once per play (see the comment at its end)
  useEffect(() => {
    const video = videoRef.current;
    if (!video || !play.playing || !play.proxyReady) return;
    let handle = 0;
    let live = true;
    video.currentTime = (frame + 0.5) / play.fps; // the middle of the frame: no boundary ambiguity
    const tick = (_now: number, meta: VideoFrameCallbackMetadata): void => {
      if (!live) return;
      play.onFrame(Math.min(Math.floor(meta.mediaTime * play.fps + 1e-3), props.total - 1));
      handle = video.requestVideoFrameCallback(tick);
    };
    handle = video.requestVideoFrameCallback(tick);
    void video.play().catch(() => play.onEnded());
    return () => {
      live = false;
      video.cancelVideoFrameCallback(handle);
      video.pause();
    };
    // Started once per play (deliberately not on every frame): the playhead then follows the
    // video, not the other way round.
  }, [play.playing, play.proxyReady]);

  const showVideo = play.playing && play.proxyReady;
  return (
    <div className="viewer">
      <canvas
        ref={canvasRef}
        className="frame-canvas"
        data-testid="frame-canvas"
        data-frame={drawn.frame}
        data-kept={drawn.kept}
        data-rejected={drawn.rejected}
        data-peak={drawn.peak ? "1" : "0"}
        data-masked={drawn.masked}
        data-mask-edit={maskEdit ? "1" : "0"}
        style={{ visibility: showVideo ? "hidden" : "visible", cursor: maskEdit ? "crosshair" : undefined, touchAction: maskEdit ? "none" : undefined }}
        onPointerDown={(e) => {
          const at = maskEdit && pointAt(e);
          if (!at) return;
          e.currentTarget.setPointerCapture(e.pointerId);
          drag.current = { from: at, to: at };
          setDragged(drag.current);
        }}
        onPointerMove={(e) => {
          // Clamped to the frame's edges, so a drag past them still reaches them.
          const to = drag.current && pointAt(e, true);
          if (!drag.current || !to) return;
          drag.current = { from: drag.current.from, to };
          setDragged(drag.current);
        }}
        onPointerUp={() => {
          const done = drag.current;
          drag.current = null;
          setDragged(null);
          if (!done || !maskEdit) return;
          const region = regionFrom(done.from, done.to);
          if (region) maskEdit.onAdd(region);
          else maskEdit.onErase(done.from);
        }}
      />
      {dragged && fit && (
        <div
          className="mask-drag"
          style={{
            left: fit.dx + Math.min(dragged.from.x, dragged.to.x) * fit.width,
            top: fit.dy + Math.min(dragged.from.y, dragged.to.y) * fit.height,
            width: Math.abs(dragged.to.x - dragged.from.x) * fit.width,
            height: Math.abs(dragged.to.y - dragged.from.y) * fit.height,
          }}
        />
      )}
      {play.proxyReady && (
        <video
          ref={videoRef}
          className="frame-video"
          src={urls.proxy(store.videoId)}
          preload="auto"
          muted
          playsInline
          onEnded={play.onEnded}
          style={{ visibility: showVideo ? "visible" : "hidden" }}
        />
      )}
      {/* The legend is also the overlays' switches: one line under the frame, not a row of its own. */}
      <div className="legend small" data-testid="overlays">
        {legendItems(drawn, mask.length > 0).map(([name, text, colour]) => (
          <label key={name} style={{ color: colour }}>
            <input type="checkbox" checked={overlays[name]} onChange={(e) => props.onOverlay(name, e.target.checked)} /> {text}
          </label>
        ))}
      </div>
    </div>
  );
}

/** Each overlay's switch: its name, its legend text (with what the frame shows of it), its colour. */
function legendItems(drawn: Drawn, masked: boolean): readonly (readonly [keyof Overlays, string, string])[] {
  return [
    ["previous", "■ keypoints t−1", OVERLAY_COLOURS.previous],
    ["current", "○ keypoints t", OVERLAY_COLOURS.current],
    ["displacements", `— displacements (${drawn.kept} kept)`, OVERLAY_COLOURS.kept],
    ["rejected", `— rejected matches (${drawn.rejected})`, OVERLAY_COLOURS.rejected],
    ["peak", "✛ A_R peak (rotation axis)", OVERLAY_COLOURS.peak],
    ["blend", "blend t−1 / t", "#cbd5e1"],
    ["aircraft", `▨ aircraft mask${masked ? "" : " (none found)"}`, "#cbd5e1"],
  ];
}
