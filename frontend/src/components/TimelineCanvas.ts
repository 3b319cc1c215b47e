// The timeline: a ruler, one lane per tier (as ELAN shows layers), the disagreement lane, the
// whole-video overview and the playhead. Only the visible range is drawn, so a 20-minute video
// costs what its visible segments cost. Interaction: click or drag to seek, wheel to zoom
// (Shift or a horizontal swipe pans), drag the overview's window to pan; by touch, a tap or a
// one-finger drag seeks and two fingers pinch to zoom and pan.
import { labelColour } from "../lib/colormap";
import { boundariesOf } from "../lib/edit";
import { formatClock, frameToMs, type Rate } from "../lib/format";
import { columnPeaks, type Motion } from "../lib/motion";
import type { Seg } from "../lib/segments";
import { frameToX, hitBoundary, pan, pinch, tickStep, type View, visibleRange, xToFrame, xToFrameIndex, zoom } from "../lib/timeline-math";
import { onResize, prepare } from "./canvas";

export interface Lane {
  readonly id: string;
  readonly name: string;
  readonly kind: "method" | "expert" | "disagreement";
  readonly segments: readonly Seg[];
  /** The tier being edited: outlined, and its boundaries can be dragged. */
  readonly editing?: boolean;
  /** The video's reference tier, locked against edits: a padlock by its name. */
  readonly locked?: boolean;
}

/** A named moment of the flight (an instructor's mark): a flag on the ruler and the overview. */
export interface Mark {
  readonly frame: number;
  readonly name: string;
}

export interface TimelineState {
  readonly lanes: readonly Lane[];
  /** Spin episodes (frames half-open), bracketed and numbered on the overview. */
  readonly episodes?: readonly { readonly start_frame: number; readonly end_frame: number }[];
  readonly marks?: readonly Mark[];
  /** The motion lane's rates (none before the analysis's records arrive). */
  readonly motion?: Motion | null;
  readonly total: number;
  readonly rate: Rate;
  readonly view: View;
  readonly playhead: number;
  /** The selected boundary of the edited lane (a frame), or null. */
  readonly selected?: number | null;
}

export interface TimelineEvents {
  seek(frame: number): void;
  view(view: View): void;
  /** A boundary of the edited lane dragged from `from` to `to`; `done` on release. */
  boundary?(from: number, to: number, done: boolean): void;
}

/** How near (px) the pointer must be to grab a boundary. */
export const GRAB_PX = 6;
/** How far (px) a finger moves before its touch is a drag to seek rather than a tap. */
const TOUCH_SLOP_PX = 6;

export const LABEL_W = 170;
/** The room a locked lane's padlock takes before its name, px. */
const PADLOCK_W = 13;
/** Right of the lanes: the width of the curves' right axis, so a frame has one x in both. */
export const RIGHT_W = 56;
export const RULER_H = 20;
export const LANE_H = 24;
export const MOTION_H = 34;
export const OVERVIEW_H = 18;

/** The canvas height the lanes (and the motion lane, when shown) need. */
export function timelineHeight(lanes: number, motion = false): number {
  return RULER_H + lanes * LANE_H + (motion ? MOTION_H : 0) + OVERVIEW_H + 6;
}

export class TimelineCanvas {
  private state: TimelineState | null = null;
  // "touch": a finger down that has not moved yet, so a second finger can still make it a pinch.
  private drag: "seek" | "overview" | "boundary" | "touch" | "pinch" | null = null;
  /** Fingers on the lanes: where each went down and where it is (lane x, px). */
  private readonly fingers = new Map<number, { from: number; at: number }>();
  private pinchFrom: View | null = null;
  private dragFrom = 0;
  private dragTo = 0;
  private readonly disposers: (() => void)[] = [];
  /** Milliseconds the last draw took (shown to the speed benchmark). */
  lastDrawMs = 0;
  /** The motion lane's column peaks for the last (motion, view, width): a playhead step redraws
   * the lanes but does not move the view, and the peaks read every frame in view. */
  private peaks: { motion: Motion; start: number; end: number; columns: number; rotation: Float32Array; down: Float32Array } | null = null;

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly events: TimelineEvents,
  ) {
    const listen = <K extends keyof HTMLElementEventMap>(type: K, fn: (e: HTMLElementEventMap[K]) => void, opts?: AddEventListenerOptions): void => {
      canvas.addEventListener(type, fn as EventListener, opts);
      this.disposers.push(() => canvas.removeEventListener(type, fn as EventListener, opts));
    };
    listen("pointerdown", (e) => this.pointerDown(e));
    listen("pointermove", (e) => this.pointerMove(e));
    listen("pointerup", (e) => this.pointerUp(e));
    listen("pointercancel", (e) => this.pointerUp(e, true));
    listen("wheel", (e) => this.wheel(e), { passive: false });
    this.disposers.push(onResize(canvas, () => this.draw()));
  }

  dispose(): void {
    for (const dispose of this.disposers.splice(0)) dispose();
  }

  set(state: TimelineState): void {
    this.state = state;
    this.draw();
  }

  /** A new window on the same lanes (a zoom or pan step). */
  setView(view: View): void {
    if (!this.state || this.state.view === view) return;
    this.state = { ...this.state, view };
    this.draw();
  }

  private laneWidth(): number {
    return Math.max(this.canvas.clientWidth - LABEL_W - RIGHT_W, 1);
  }

  private motionTop(): number {
    return RULER_H + (this.state?.lanes.length ?? 0) * LANE_H;
  }

  private overviewTop(): number {
    return this.motionTop() + (this.state?.motion ? MOTION_H : 0) + 4;
  }

  draw(): void {
    const state = this.state;
    if (!state) return;
    const began = performance.now();
    const { ctx, width, height } = prepare(this.canvas);
    const laneW = Math.max(width - LABEL_W - RIGHT_W, 1);
    const { view, total, rate } = state;
    ctx.fillStyle = "#111827";
    ctx.fillRect(0, 0, width, height);
    ctx.font = "11px system-ui, sans-serif";
    ctx.textBaseline = "middle";
    // Ruler: ticks at a 1-2-5 step of frames or seconds.
    const step = tickStep(view, laneW, rate.num / rate.den);
    const first = Math.ceil(view.start / step) * step;
    ctx.fillStyle = "#9ca3af";
    ctx.strokeStyle = "#374151";
    for (let f = first; f < view.end; f += step) {
      const x = LABEL_W + frameToX(f, view, laneW);
      ctx.beginPath();
      ctx.moveTo(x + 0.5, RULER_H - 6);
      ctx.lineTo(x + 0.5, this.overviewTop() - 4);
      ctx.stroke();
      // A label that would run past the lanes' end is set to the left of its tick instead.
      const text = step < rate.num / rate.den ? `f ${f}` : formatClock(frameToMs(f, rate));
      const fits = x + 3 + ctx.measureText(text).width <= LABEL_W + laneW;
      ctx.textAlign = fits ? "left" : "right";
      ctx.fillText(text, fits ? x + 3 : x - 3, RULER_H / 2 - 1);
      ctx.textAlign = "left";
    }
    // Lanes.
    state.lanes.forEach((lane, index) => {
      const y = RULER_H + index * LANE_H;
      ctx.fillStyle = index % 2 ? "#161f2e" : "#131b28";
      ctx.fillRect(0, y, width, LANE_H);
      const [i0, i1] = visibleRange(lane.segments, view);
      for (let i = i0; i < i1; i += 1) {
        const seg = lane.segments[i] as Seg;
        const x0 = Math.max(frameToX(seg.start_frame, view, laneW), 0);
        const x1 = Math.min(frameToX(seg.end_frame, view, laneW), laneW);
        ctx.fillStyle = lane.kind === "disagreement" ? "#f43f5e" : labelColour(seg.label);
        ctx.fillRect(LABEL_W + x0, y + 3, Math.max(x1 - x0, 1), LANE_H - 6);
        if (x1 - x0 > 60 && lane.kind !== "disagreement") {
          ctx.fillStyle = "#0b0f14";
          ctx.save();
          ctx.beginPath();
          ctx.rect(LABEL_W + x0, y, x1 - x0, LANE_H);
          ctx.clip();
          ctx.fillText(seg.label, LABEL_W + x0 + 4, y + LANE_H / 2);
          ctx.restore();
        }
      }
      ctx.fillStyle = "#111827";
      ctx.fillRect(0, y, LABEL_W, LANE_H);
      ctx.fillStyle = lane.kind === "disagreement" ? "#fda4af" : lane.kind === "method" ? "#fcd34d" : "#e5e7eb";
      const nameX = lane.locked ? 6 + PADLOCK_W : 6;
      if (lane.locked) drawPadlock(ctx, 6, y + LANE_H / 2);
      ctx.fillText(ellipsis(ctx, lane.editing ? `✎ ${lane.name}` : lane.name, LABEL_W - 4 - nameX), nameX, y + LANE_H / 2);
      if (lane.editing) {
        ctx.strokeStyle = "#f59e0b";
        ctx.lineWidth = 1.5;
        ctx.strokeRect(0.75, y + 0.75, width - 1.5, LANE_H - 1.5);
        ctx.lineWidth = 1;
        const selected = state.selected;
        if (selected !== null && selected !== undefined && selected >= view.start && selected <= view.end) {
          const bx = LABEL_W + frameToX(selected, view, laneW);
          ctx.fillStyle = "#fbbf24";
          ctx.fillRect(bx - 1.5, y, 3, LANE_H);
          ctx.beginPath();
          ctx.moveTo(bx - 5, y);
          ctx.lineTo(bx + 5, y);
          ctx.lineTo(bx, y + 6);
          ctx.fill();
        }
      }
    });
    if (state.motion) this.drawMotion(ctx, state.motion, view, laneW, width);
    // Overview: the whole video, the first lane's phases, the visible window.
    const oy = this.overviewTop();
    const whole: View = { start: 0, end: Math.max(total, 1) };
    ctx.fillStyle = "#0b0f14";
    ctx.fillRect(LABEL_W, oy, laneW, OVERVIEW_H);
    const firstLane = state.lanes.find((l) => l.kind !== "disagreement");
    for (const seg of firstLane?.segments ?? []) {
      const x0 = frameToX(seg.start_frame, whole, laneW);
      const x1 = frameToX(seg.end_frame, whole, laneW);
      ctx.fillStyle = labelColour(seg.label);
      ctx.globalAlpha = 0.6;
      ctx.fillRect(LABEL_W + x0, oy + 4, Math.max(x1 - x0, 1), OVERVIEW_H - 8);
      ctx.globalAlpha = 1;
    }
    ctx.strokeStyle = "#f8fafc";
    ctx.fillStyle = "#f8fafc";
    (state.episodes ?? []).forEach((e, i) => {
      const x0 = LABEL_W + frameToX(e.start_frame, whole, laneW);
      const x1 = LABEL_W + frameToX(e.end_frame, whole, laneW);
      ctx.strokeRect(x0 + 0.5, oy + 1.5, Math.max(x1 - x0 - 1, 1), OVERVIEW_H - 3);
      if (x1 - x0 > 10) ctx.fillText(String(i + 1), x0 + 2, oy + OVERVIEW_H / 2);
    });
    // Marks: a flag with its name on the ruler where it is in view, a tick on the overview.
    ctx.fillStyle = "#fbbf24";
    for (const m of state.marks ?? []) {
      ctx.fillRect(LABEL_W + frameToX(m.frame + 0.5, whole, laneW) - 1, oy, 2, OVERVIEW_H);
      if (m.frame < view.start || m.frame >= view.end) continue;
      const mx = LABEL_W + frameToX(m.frame + 0.5, view, laneW);
      ctx.fillRect(mx - 1, 0, 2, RULER_H);
      ctx.fillText(m.name, mx + 4, RULER_H / 2 + 4);
    }
    const wx0 = frameToX(view.start, whole, laneW);
    const wx1 = frameToX(view.end, whole, laneW);
    ctx.strokeStyle = "#e5e7eb";
    ctx.lineWidth = 1.5;
    ctx.strokeRect(LABEL_W + wx0 + 0.5, oy + 0.5, Math.max(wx1 - wx0, 2), OVERVIEW_H - 1);
    ctx.lineWidth = 1;
    ctx.fillStyle = "#9ca3af";
    ctx.fillText("overview", 6, oy + OVERVIEW_H / 2);
    // Playhead: across the lanes, and on the overview.
    const px = LABEL_W + frameToX(state.playhead + 0.5, view, laneW);
    if (px >= LABEL_W && px <= LABEL_W + laneW) {
      ctx.fillStyle = "#f8fafc";
      ctx.fillRect(px - 0.75, 0, 1.5, this.overviewTop() - 4);
    }
    this.canvas.dataset.playheadX = px.toFixed(1);
    // The lanes as drawn, top to bottom (a locked one marked), for tests and assistive reading.
    this.canvas.dataset.laneNames = state.lanes.map((l) => (l.locked ? `${l.name} (locked)` : l.name)).join(" | ");
    ctx.fillStyle = "#f8fafc";
    ctx.fillRect(LABEL_W + frameToX(state.playhead, whole, laneW) - 0.5, oy, 1, OVERVIEW_H);
    void height;
    this.lastDrawMs = performance.now() - began;
  }

  /** Rotation rate up from the centre line, downward rate down from it, per pixel column. */
  private drawMotion(ctx: CanvasRenderingContext2D, motion: Motion, view: View, laneW: number, width: number): void {
    const top = this.motionTop();
    const mid = top + MOTION_H / 2;
    const half = MOTION_H / 2 - 2;
    ctx.fillStyle = "#0b0f14";
    ctx.fillRect(0, top, width, MOTION_H);
    const columns = Math.ceil(laneW);
    let p = this.peaks;
    if (!p || p.motion !== motion || p.start !== view.start || p.end !== view.end || p.columns !== columns) {
      p = { motion, start: view.start, end: view.end, columns, rotation: columnPeaks(motion.rotationDegS, view, columns), down: columnPeaks(motion.downFhS, view, columns) };
      this.peaks = p;
    }
    const { rotation, down } = p;
    // One path a colour, filled once: a fill style set and a rect drawn per column cost a
    // zoom's wheel step 2 ms (measured).
    const up = new Path2D();
    const under = new Path2D();
    for (let c = 0; c < columns; c += 1) {
      const r = rotation[c] as number;
      const d = down[c] as number;
      if (Number.isFinite(r)) {
        const h = Math.min(r / motion.rotationScale, 1) * half;
        up.rect(LABEL_W + c, mid - h, 1, Math.max(h, 0.5));
      }
      if (Number.isFinite(d)) {
        const h = Math.min(d / motion.downScale, 1) * half;
        under.rect(LABEL_W + c, mid, 1, Math.max(h, 0.5));
      }
    }
    ctx.fillStyle = "#e4572e";
    ctx.fill(up);
    ctx.fillStyle = "#35b779";
    ctx.fill(under);
    // The rules' thresholds, faint: a bar past its line is a reading the rules count.
    ctx.setLineDash([3, 3]);
    for (const [value, scale, sign, colour] of [
      [motion.rotationThreshold, motion.rotationScale, -1, "rgba(228,87,46,0.7)"],
      [motion.downThreshold, motion.downScale, 1, "rgba(53,183,121,0.7)"],
    ] as const) {
      if (!(value > 0)) continue;
      const y = Math.round(mid + sign * Math.min(value / scale, 1) * half) + 0.5;
      ctx.strokeStyle = colour;
      ctx.beginPath();
      ctx.moveTo(LABEL_W, y);
      ctx.lineTo(LABEL_W + laneW, y);
      ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.strokeStyle = "#374151";
    ctx.beginPath();
    ctx.moveTo(LABEL_W, mid + 0.5);
    ctx.lineTo(LABEL_W + laneW, mid + 0.5);
    ctx.stroke();
    ctx.fillStyle = "#9ca3af";
    ctx.fillText("motion", 6, mid - 7);
    ctx.font = "10px system-ui, sans-serif";
    ctx.fillStyle = "#e4572e";
    ctx.fillText("▲ rotation", 50, mid - 7);
    ctx.fillStyle = "#35b779";
    ctx.fillText("▼ downward", 50, mid + 8);
    ctx.font = "11px system-ui, sans-serif";
  }

  private localX(e: PointerEvent | WheelEvent): number {
    return e.clientX - this.canvas.getBoundingClientRect().left - LABEL_W;
  }

  private inOverview(e: PointerEvent): boolean {
    const y = e.clientY - this.canvas.getBoundingClientRect().top;
    return y >= this.overviewTop();
  }

  private seekTo(e: PointerEvent): void {
    const state = this.state;
    if (!state) return;
    const x = this.localX(e);
    if (this.drag === "overview") {
      const centre = xToFrame(x, { start: 0, end: state.total }, this.laneWidth());
      const span = state.view.end - state.view.start;
      this.events.view(pan(state.view, centre - span / 2 - state.view.start, state.total));
    } else {
      this.events.seek(xToFrameIndex(x, state.view, this.laneWidth(), state.total));
    }
  }

  /** The boundary of the edited lane under the pointer, or null. */
  private grabbed(e: PointerEvent): number | null {
    const state = this.state;
    if (!state || !this.events.boundary) return null;
    const index = Math.floor((e.clientY - this.canvas.getBoundingClientRect().top - RULER_H) / LANE_H);
    const lane = state.lanes[index];
    if (!lane?.editing) return null;
    return hitBoundary(boundariesOf(lane.segments), this.localX(e), state.view, this.laneWidth(), GRAB_PX);
  }

  private pointerDown(e: PointerEvent): void {
    if (e.pointerType === "touch" && this.fingerDown(e)) return;
    if (this.localX(e) < 0 || e.button !== 0) return;
    const grabbed = this.grabbed(e);
    this.canvas.setPointerCapture(e.pointerId);
    if (grabbed !== null) {
      this.drag = "boundary";
      this.dragFrom = grabbed;
      this.dragTo = grabbed;
      this.events.boundary?.(grabbed, grabbed, false);
      return;
    }
    this.drag = this.inOverview(e) ? "overview" : e.pointerType === "touch" ? "touch" : "seek";
    if (this.drag !== "touch") this.seekTo(e);
  }

  /** A finger down: the second one turns what the first began into a pinch (true: handled). */
  private fingerDown(e: PointerEvent): boolean {
    const x = this.localX(e);
    this.fingers.set(e.pointerId, { from: x, at: x });
    if (this.fingers.size !== 2 || !this.state || this.drag === "boundary") return false;
    this.canvas.setPointerCapture(e.pointerId);
    for (const f of this.fingers.values()) f.from = f.at;
    this.drag = "pinch";
    this.pinchFrom = this.state.view;
    return true;
  }

  private pointerMove(e: PointerEvent): void {
    const state = this.state;
    const finger = this.fingers.get(e.pointerId);
    if (finger) finger.at = this.localX(e);
    if (this.drag === "pinch" && state && this.pinchFrom) {
      const [a, b] = [...this.fingers.values()];
      if (a && b) this.events.view(pinch(this.pinchFrom, a.from, b.from, a.at, b.at, this.laneWidth(), state.total));
      return;
    }
    if (this.drag === "touch" && finger && Math.abs(finger.at - finger.from) > TOUCH_SLOP_PX) this.drag = "seek";
    if (this.drag === "touch") return;
    if (this.drag === "boundary" && state) {
      this.dragTo = Math.round(xToFrame(this.localX(e), state.view, this.laneWidth()));
      this.events.boundary?.(this.dragFrom, this.dragTo, false);
    } else if (this.drag) {
      this.seekTo(e);
    } else {
      this.canvas.style.cursor = this.grabbed(e) !== null ? "col-resize" : "";
    }
  }

  private pointerUp(e: PointerEvent, cancelled = false): void {
    this.fingers.delete(e.pointerId);
    if (this.drag === "boundary") this.events.boundary?.(this.dragFrom, this.dragTo, true);
    if (this.drag === "touch" && !cancelled) this.seekTo(e); // a tap
    // A pinch ends with its last finger: the one left does not start seeking on its own.
    this.drag = this.drag === "pinch" && this.fingers.size > 0 ? "pinch" : null;
    if (this.drag === null) this.pinchFrom = null;
    if (this.canvas.hasPointerCapture(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
  }

  private wheel(e: WheelEvent): void {
    const state = this.state;
    if (!state) return;
    e.preventDefault();
    const laneW = this.laneWidth();
    const span = state.view.end - state.view.start;
    if (e.shiftKey || Math.abs(e.deltaX) > Math.abs(e.deltaY)) {
      const delta = (e.shiftKey ? e.deltaY : e.deltaX) || e.deltaY;
      this.events.view(pan(state.view, (delta / laneW) * span, state.total));
      return;
    }
    const anchor = xToFrame(Math.max(this.localX(e), 0), state.view, laneW);
    this.events.view(zoom(state.view, Math.exp(-e.deltaY * 0.002), anchor, state.total));
  }
}

/** A padlock 9 px wide whose left edge is at x, centred on y: a shackle over a body. */
function drawPadlock(ctx: CanvasRenderingContext2D, x: number, y: number): void {
  ctx.save();
  ctx.strokeStyle = "#e5e7eb";
  ctx.fillStyle = "#e5e7eb";
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.arc(x + 4.5, y - 1.5, 3, Math.PI, 0);
  ctx.stroke();
  ctx.fillRect(x, y - 1.5, 9, 6.5);
  ctx.restore();
}

function ellipsis(ctx: CanvasRenderingContext2D, text: string, width: number): string {
  if (ctx.measureText(text).width <= width) return text;
  let cut = text.length;
  while (cut > 1 && ctx.measureText(`${text.slice(0, cut)}…`).width > width) cut -= 1;
  return `${text.slice(0, cut)}…`;
}
