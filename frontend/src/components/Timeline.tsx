// The timeline panel: lanes for every tier, the disagreement lane, a legend, zoom buttons.
import { type ReactNode, useEffect, useLayoutEffect, useRef } from "react";
import { PHASE_COLOURS } from "../lib/colormap";
import type { Rate } from "../lib/format";
import type { Motion } from "../lib/motion";
import type { Source } from "../lib/playheadStore";
import type { View } from "../lib/timeline-math";
import { metrics, record } from "./metrics";
import { type Lane, type Mark, TimelineCanvas, timelineHeight } from "./TimelineCanvas";

export function Timeline(props: {
  lanes: readonly Lane[];
  /** The flight's spins, marked on the overview. */
  episodes?: readonly { start_frame: number; end_frame: number }[];
  /** Named moments (an instructor's marks), flagged on the ruler and the overview. */
  marks?: readonly Mark[];
  /** The motion lane's rates (none before the analysis's records are loaded). */
  motion?: Motion | null;
  total: number;
  rate: Rate;
  /** The window in frames: drawn as it moves, without a render of the page (a zoom's steps). */
  view: Source<View>;
  playhead: number;
  selected?: number | null;
  onBoundary?: (from: number, to: number, done: boolean) => void;
  onSeek: (frame: number) => void;
  onView: (view: View) => void;
  onZoom: (factor: number) => void;
  /** Shown at the start of the timeline's own bar (the annotation editor's), to save a row. */
  toolbar?: ReactNode;
}): React.JSX.Element {
  const canvasRef = useRef<HTMLCanvasElement>(null);
  const timeline = useRef<TimelineCanvas | null>(null);
  const handlers = useRef({ seek: props.onSeek, view: props.onView, boundary: props.onBoundary });
  handlers.current = { seek: props.onSeek, view: props.onView, boundary: props.onBoundary };

  useEffect(() => {
    const canvas = canvasRef.current;
    if (!canvas) return;
    const t = new TimelineCanvas(canvas, {
      seek: (f) => handlers.current.seek(f),
      view: (v) => handlers.current.view(v),
      boundary: (from, to, done) => handlers.current.boundary?.(from, to, done),
    });
    timeline.current = t;
    return () => t.dispose();
  }, []);

  useLayoutEffect(() => {
    const t = timeline.current;
    if (!t) return;
    t.set({ lanes: props.lanes, episodes: props.episodes ?? [], marks: props.marks ?? [], motion: props.motion ?? null, total: props.total, rate: props.rate, view: props.view.get(), playhead: props.playhead, selected: props.selected ?? null });
    record(metrics.timelineMs, t.lastDrawMs);
  }, [props.lanes, props.episodes, props.marks, props.motion, props.total, props.rate, props.view, props.playhead, props.selected]);

  // The view's own changes: the canvas redraws and says which window it shows (for tests).
  useLayoutEffect(() => {
    const canvas = canvasRef.current;
    const source = props.view;
    if (!canvas) return;
    const shown = (): void => {
      const view = source.get();
      canvas.dataset.view = `${Math.round(view.start)}-${Math.round(view.end)}`;
    };
    shown();
    return source.subscribe(() => {
      shown();
      const t = timeline.current;
      if (!t) return;
      t.setView(source.get());
      record(metrics.timelineMs, t.lastDrawMs);
    });
  }, [props.view]);

  return (
    <div className="timeline">
      <div className="timeline-bar">
        {props.toolbar}
        <span className="legend">
          {Object.entries(PHASE_COLOURS).map(([phase, colour]) => (
            <span key={phase}>
              <i style={{ background: colour }} /> {phase}
            </span>
          ))}
          <span>
            <i style={{ background: "#f43f5e" }} /> tiers disagree
          </span>
        </span>
        <span className="zoom">
          <button type="button" onClick={() => props.onZoom(1 / 1.5)} title="zoom out (−)">
            −
          </button>
          <button type="button" onClick={() => props.onZoom(1.5)} title="zoom in (+)">
            +
          </button>
          <button type="button" onClick={() => props.onView({ start: 0, end: props.total })} title="whole video">
            all
          </button>
        </span>
      </div>
      <canvas
        ref={canvasRef}
        className="timeline-canvas"
        data-testid="timeline"
        data-lanes={props.lanes.length}
        data-motion={props.motion ? "1" : "0"}
        style={{ height: timelineHeight(props.lanes.length, Boolean(props.motion)) }} />
    </div>
  );
}
