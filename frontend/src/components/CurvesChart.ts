// Curves over the whole video with uPlot: values on hover (the legend), thresholds and dead
// bands as lines, a playhead that moves without redrawing the data, click to seek, and an x
// range that follows the timeline's view.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { View } from "../lib/timeline-math";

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
}

export class CurvesChart {
  private readonly plot: uPlot;
  private readonly playhead: HTMLDivElement;
  private frame = 0;
  private readonly disposers: (() => void)[] = [];

  constructor(
    element: HTMLElement,
    frames: readonly number[],
    spec: CurvesSpec,
    height: number,
    onSeek: (frame: number) => void,
  ) {
    const thresholds = spec.thresholds;
    const options: uPlot.Options = {
      width: Math.max(element.clientWidth, 200),
      height,
      pxAlign: false,
      cursor: { drag: { x: false, y: false }, points: { size: 5 } },
      legend: { live: true },
      scales: { x: { time: false } },
      axes: [
        { stroke: "#9ca3af", grid: { stroke: "#1f2937" }, ticks: { stroke: "#374151" }, label: "frame", labelSize: 14, size: 32 },
        ...spec.axes.map((a) => ({
          scale: a.scale,
          side: a.side === "left" ? 3 : 1,
          label: a.label,
          stroke: "#9ca3af",
          grid: { show: a.side === "left", stroke: "#1f2937" },
          ticks: { stroke: "#374151" },
          size: 56,
        })),
        // Charts without a right axis get an empty one, so every chart's x axis lines up.
        ...(spec.axes.some((a) => a.side === "right")
          ? []
          : [{ scale: spec.axes[0]?.scale ?? "y", side: 1, size: 56, values: () => [], grid: { show: false }, ticks: { show: false } }]),
      ],
      series: [
        { label: "frame", value: (_u, v) => (v === null ? "–" : String(v)) },
        ...spec.series.map((s) => ({
          label: s.label,
          stroke: s.colour,
          width: 1.25,
          scale: s.scale ?? spec.axes[0]?.scale ?? "y",
          spanGaps: false,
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
            const ctx = u.ctx;
            ctx.save();
            thresholds.forEach((t, index) => {
              const y = u.valToPos(t.value, t.scale ?? spec.axes[0]?.scale ?? "y", true);
              if (!Number.isFinite(y) || y < u.bbox.top || y > u.bbox.top + u.bbox.height) return;
              ctx.strokeStyle = t.colour;
              ctx.lineWidth = window.devicePixelRatio || 1;
              ctx.setLineDash(t.dashed ? [6, 4] : []);
              ctx.beginPath();
              ctx.moveTo(u.bbox.left, y);
              ctx.lineTo(u.bbox.left + u.bbox.width, y);
              ctx.stroke();
              ctx.fillStyle = t.colour;
              ctx.font = `${11 * (window.devicePixelRatio || 1)}px system-ui, sans-serif`;
              // Labels side by side, so thresholds close in value stay readable.
              ctx.fillText(t.label, u.bbox.left + 6 + index * 90 * (window.devicePixelRatio || 1), y - 3);
            });
            ctx.restore();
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
      if (Number.isFinite(value)) onSeek(Math.max(0, Math.round(value)));
    };
    this.plot.over.addEventListener("click", click);
    this.disposers.push(() => this.plot.over.removeEventListener("click", click));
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
  }

  setView(view: View): void {
    this.plot.setScale("x", { min: view.start, max: view.end }); // the setScale hook places the playhead
  }

  private placePlayhead(): void {
    const x = this.plot.valToPos(this.frame, "x");
    const visible = Number.isFinite(x) && x >= 0 && x <= this.plot.over.clientWidth;
    this.playhead.style.display = visible ? "block" : "none";
    this.playhead.style.transform = `translateX(${x}px)`;
  }

  dispose(): void {
    for (const dispose of this.disposers.splice(0)) dispose();
    this.plot.destroy();
  }
}
