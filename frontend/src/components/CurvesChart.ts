// Curves over the whole video with uPlot: the legend shows the values at the playhead (or
// under the pointer while it hovers), thresholds and dead bands as lines labelled at the axis
// edge, a playhead that moves without redrawing the data, click to seek, and an x range that
// follows the timeline's view. The plot spans the same pixel columns as the timeline's lanes.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { Gap } from "../lib/gaps";
import { spreadLabels } from "../lib/labels";
import { strokeColumns } from "../lib/stroke";
import type { View } from "../lib/timeline-math";
import { LABEL_W, RIGHT_W } from "./TimelineCanvas";

export interface CurveSeries {
  readonly label: string;
  readonly values: readonly (number | null)[];
  readonly colour: string;
  readonly scale?: string;
}

export interface Threshold {
  readonly value: number;
  readonly label: string;
  readonly colour: string;
  readonly dashed: boolean;
  readonly scale?: string;
}

export interface CurvesSpec {
  readonly series: readonly CurveSeries[];
  readonly thresholds: readonly Threshold[];
  readonly axes: readonly { scale: string; label: string; side: "left" | "right" }[];
  /** Where the chart's main series has nothing measured, and why (labelled where wide enough). */
  readonly gaps?: readonly Gap[];
}

/** A series' path: gaps as breaks rather than uPlot's clip region, a band where the points are
 * denser than the pixels, a line of four vertices a column at most elsewhere (lib/stroke): a
 * zoom costs what the chart is wide, not what it holds. */
function columnsPath(colour: string): uPlot.Series.PathBuilder {
  return (u, seriesIdx, idx0, idx1) => {
    const scale = u.series[seriesIdx]?.scale ?? "y";
    const stroke = new Path2D();
    const fill = new Path2D();
    const xs = u.data[0] as ArrayLike<number>;
    const ys = u.data[seriesIdx] as ArrayLike<number | null | undefined>;
    strokeColumns(xs, ys, idx0, idx1, (v) => u.valToPos(v, "x", true), (v) => u.valToPos(v, scale, true), stroke, fill);
    return { stroke, fill, _fill: colour, clip: null, band: null, flags: 0 };
  };
}

/** The room a y axis's title takes beside its tick values, px. */
const AXIS_LABEL_PX = 18;

export class CurvesChart {
  private readonly plot: uPlot;
  private readonly playhead: HTMLDivElement;
  private frame = 0;
  private hovering = false;
  /** Each point's x (frames; a record at its frame's centre). */
  private frames: ArrayLike<number>;
  private view: View | null = null;
  /** The series last drawn (new data comes as a new spec). */
  private spec: CurvesSpec;
  /** On screen (in the curves panel's scrolled-to part): charts out of sight do not redraw. */
  private visible = true;
  private stale = false;
  private readonly disposers: (() => void)[] = [];

  constructor(
    element: HTMLElement,
    frames: ArrayLike<number>,
    spec: CurvesSpec,
    height: number,
    onSeek: (frame: number) => void,
  ) {
    const thresholds = spec.thresholds;
    this.frames = frames;
    this.spec = spec;
    const options: uPlot.Options = {
      width: Math.max(element.clientWidth, 200),
      height,
      pxAlign: 1,
      // No side padding: the axes' sizes alone set where the plot starts and ends (the lanes').
      padding: [10, 0, 0, 0],
      cursor: { drag: { x: false, y: false }, points: { size: 5 } },
      legend: { live: true },
      scales: { x: { time: false } },
      axes: [
        // Frames along x, as on the timeline's ruler just below (no title: the room goes to the data).
        { stroke: "#9ca3af", grid: { stroke: "#1f2937" }, ticks: { stroke: "#374151" }, size: 26 },
        ...spec.axes.map((a) => ({
          scale: a.scale,
          side: a.side === "left" ? 3 : 1,
          label: a.label,
          stroke: "#9ca3af",
          grid: { show: a.side === "left", stroke: "#1f2937" },
          ticks: { stroke: "#374151" },
          // uPlot adds the label's room to the size: the two together are the lanes' gutters.
          labelSize: AXIS_LABEL_PX,
          labelGap: 0,
          size: (a.side === "left" ? LABEL_W : RIGHT_W) - AXIS_LABEL_PX,
        })),
        // Charts without a right axis get an empty one, so every chart's x axis lines up.
        ...(spec.axes.some((a) => a.side === "right")
          ? []
          : [{ scale: spec.axes[0]?.scale ?? "y", side: 1, size: RIGHT_W, values: () => [], grid: { show: false }, ticks: { show: false } }]),
      ],
      series: [
        { label: "frame", value: (_u, v) => (v === null ? "–" : String(Math.floor(v))) },
        ...spec.series.map((s) => ({
          label: s.label,
          stroke: s.colour,
          // One pixel: a hairline, which the canvas rasterises several times faster than a
          // wider stroke (zoom 52 against 39 frames a second on a 20-minute flight, measured).
          width: 1,
          scale: s.scale ?? spec.axes[0]?.scale ?? "y",
          paths: columnsPath(s.colour),
          value: (_u: uPlot, v: number | null) => (v === null ? "–" : Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(3)),
        })),
      ],
      hooks: {
        // uPlot applies a new scale after the call that set it (in a microtask): the playhead is
        // placed once it has, or a zoom would leave it at the old frame's x.
        setScale: [
          (_u, key) => {
            if (key === "x" && this.playhead !== undefined) this.placePlayhead();
          },
        ],
        draw: [
          (u) => {
            drawThresholds(u, thresholds, spec.axes);
            // The reasons drawn, for tests and for reading without the canvas.
            element.dataset.gapReasons = drawGaps(u, this.spec.gaps ?? []).join(" | ");
          },
        ],
        // Off the chart, the legend goes back to the playhead's values.
        setCursor: [
          (u) => {
            if (u.cursor.idx === null && !this.hovering) this.showPlayheadValues();
          },
        ],
      },
    };
    const data = [Float64Array.from(frames), ...spec.series.map((s) => s.values as (number | null)[])] as uPlot.AlignedData;
    this.plot = new uPlot(options, data, element);
    this.playhead = document.createElement("div");
    this.playhead.className = "curve-playhead";
    this.plot.over.appendChild(this.playhead);
    const click = (e: MouseEvent): void => {
      const value = this.plot.posToVal(e.offsetX, "x");
      if (Number.isFinite(value)) onSeek(Math.max(0, Math.floor(value)));
    };
    const enter = (): void => {
      this.hovering = true;
    };
    const leave = (): void => {
      this.hovering = false;
      this.showPlayheadValues();
    };
    this.plot.over.addEventListener("click", click);
    this.plot.over.addEventListener("mouseenter", enter);
    this.plot.over.addEventListener("mouseleave", leave);
    this.disposers.push(() => {
      this.plot.over.removeEventListener("click", click);
      this.plot.over.removeEventListener("mouseenter", enter);
      this.plot.over.removeEventListener("mouseleave", leave);
    });
    // A chart scrolled out of the panel skips the view's changes and catches up when it is back:
    // redrawing every chart on each wheel step is what held a zoom to 30 frames a second.
    const sight = new IntersectionObserver((entries) => {
      this.visible = entries.some((e) => e.isIntersecting);
      if (!this.visible || !this.stale) return;
      if (this.view) this.setView(this.view);
      this.showPlayheadValues();
    });
    sight.observe(element);
    this.disposers.push(() => sight.disconnect());
    const observer = new ResizeObserver(() => {
      this.plot.setSize({ width: Math.max(element.clientWidth, 200), height });
      this.placePlayhead();
    });
    observer.observe(element);
    this.disposers.push(() => observer.disconnect());
  }

  setPlayhead(frame: number): void {
    this.frame = frame;
    this.placePlayhead();
    // The legend's text of a chart out of sight waits until it is back (playback moves this 30+ times a second).
    if (!this.visible) this.stale = true;
    else if (!this.hovering) this.showPlayheadValues();
  }

  /** The legend at the playhead's record (the nearest one at or before it). */
  private showPlayheadValues(): void {
    if (!this.plot) return; // a hook while uPlot is still being built
    const idx = recordIndex(this.frames, this.frame + 0.5);
    if (idx !== null) this.plot.setLegend({ idx }, false);
  }

  setView(view: View): void {
    this.view = view;
    this.stale = !this.visible;
    if (this.stale) return;
    this.plot.setScale("x", { min: view.start, max: view.end }); // the setScale hook places the playhead
  }

  /** New points for the same series (a range fetched for the view); the view stays. */
  setData(x: ArrayLike<number>, spec: CurvesSpec): void {
    if (spec === this.spec) return; // what the chart was built with, or last given
    this.spec = spec;
    this.frames = x;
    this.plot.setData([Float64Array.from(x), ...spec.series.map((s) => s.values as (number | null)[])] as uPlot.AlignedData);
    if (this.view) this.setView(this.view);
    if (!this.hovering) this.showPlayheadValues();
  }

  private placePlayhead(): void {
    const x = this.plot.valToPos(this.frame + 0.5, "x");
    const visible = Number.isFinite(x) && x >= 0 && x <= this.plot.over.clientWidth;
    this.playhead.style.display = visible ? "block" : "none";
    this.playhead.style.transform = `translateX(${x}px)`;
  }

  dispose(): void {
    for (const dispose of this.disposers.splice(0)) dispose();
    this.plot.destroy();
  }
}

/** The index of the record of `frame` (or of the last one before it), by bisection; null if none. */
export function recordIndex(frames: ArrayLike<number>, frame: number): number | null {
  let lo = 0;
  let hi = frames.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if ((frames[mid] as number) <= frame) lo = mid + 1;
    else hi = mid;
  }
  return lo === 0 ? null : lo - 1;
}

/** Fewest CSS pixels a gap needs for its reason to be written in it. */
const GAP_LABEL_PX = 90;

/** A faint band over each gap in view, and its reason written where the gap is wide enough;
 * the distinct reasons written, in order. */
function drawGaps(u: uPlot, gaps: readonly Gap[]): string[] {
  const ctx = u.ctx;
  const dpr = window.devicePixelRatio || 1;
  const { left, top, width, height } = u.bbox;
  const written: string[] = [];
  ctx.save();
  ctx.beginPath();
  ctx.rect(left, top, width, height);
  ctx.clip();
  ctx.font = `${10 * dpr}px system-ui, sans-serif`;
  ctx.textBaseline = "top";
  ctx.textAlign = "center";
  for (const gap of gaps) {
    const x0 = Math.max(u.valToPos(gap.from, "x", true), left);
    const x1 = Math.min(u.valToPos(gap.to, "x", true), left + width);
    if (!(x1 > x0)) continue;
    ctx.fillStyle = "rgba(148,163,184,0.08)";
    ctx.fillRect(x0, top, x1 - x0, height);
    if (x1 - x0 < GAP_LABEL_PX * dpr) continue;
    ctx.fillStyle = "#94a3b8";
    ctx.fillText(ellipsize(ctx, gap.reason, x1 - x0 - 8 * dpr), (x0 + x1) / 2, top + height / 2 - 5 * dpr);
    if (!written.includes(gap.reason)) written.push(gap.reason);
  }
  ctx.restore();
  return written;
}

function ellipsize(ctx: CanvasRenderingContext2D, text: string, width: number): string {
  if (ctx.measureText(text).width <= width) return text;
  let cut = text.length;
  while (cut > 1 && ctx.measureText(`${text.slice(0, cut)}…`).width > width) cut -= 1;
  return `${text.slice(0, cut)}…`;
}

/** Threshold lines across the plot, each labelled at its own axis's edge, clear of the others. */
function drawThresholds(u: uPlot, thresholds: readonly Threshold[], axes: CurvesSpec["axes"]): void {
  const ctx = u.ctx;
  const dpr = window.devicePixelRatio || 1;
  const { left, top, width, height } = u.bbox;
  const shown = thresholds
    .map((t) => ({ t, scale: t.scale ?? axes[0]?.scale ?? "y" }))
    .map((x) => ({ ...x, y: u.valToPos(x.t.value, x.scale, true) }))
    .filter((x) => Number.isFinite(x.y) && x.y >= top && x.y <= top + height);
  ctx.save();
  for (const { t, y } of shown) {
    ctx.strokeStyle = t.colour;
    ctx.lineWidth = dpr;
    ctx.setLineDash(t.dashed ? [6, 4] : []);
    ctx.beginPath();
    ctx.moveTo(left, y);
    ctx.lineTo(left + width, y);
    ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.font = `${10 * dpr}px system-ui, sans-serif`;
  ctx.textBaseline = "middle";
  for (const side of ["left", "right"] as const) {
    const here = shown.filter((x) => (axes.find((a) => a.scale === x.scale)?.side ?? "left") === side);
    const ys = spreadLabels(here.map((x) => x.y), 12 * dpr, top + 6 * dpr, top + height - 6 * dpr);
    here.forEach(({ t }, k) => {
      const y = ys[k] as number;
      const textW = ctx.measureText(t.label).width;
      const x = side === "left" ? left + 3 * dpr : left + width - textW - 3 * dpr;
      ctx.fillStyle = "rgba(11,15,20,0.85)";
      ctx.fillRect(x - 2 * dpr, y - 6 * dpr, textW + 4 * dpr, 12 * dpr);
      ctx.fillStyle = t.colour;
      ctx.fillText(t.label, x, y);
    });
  }
  ctx.restore();
}
