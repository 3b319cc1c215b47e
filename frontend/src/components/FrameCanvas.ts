// The frame viewer's drawing: the exact frame, or frames t-1 and t blended, and the paper's
// Figure 3/4 overlays (keypoints of both frames, displacements kept and rejected, the A_R peak).
import type { FrameDetail } from "../api/client";
import { fitRect, toCanvas } from "../lib/geometry";
import type { MaskRect } from "../lib/maskEdit";
import { prepare } from "./canvas";

/** Which overlays are drawn. */
export interface Overlays {
  readonly previous: boolean;
  readonly current: boolean;
  readonly displacements: boolean;
  readonly rejected: boolean;
  readonly peak: boolean;
  readonly blend: boolean;
  /** The aircraft masked out of detection (the analysis's static_mask). */
  readonly aircraft: boolean;
}

export const DEFAULT_OVERLAYS: Overlays = {
  previous: true,
  current: true,
  displacements: true,
  rejected: true,
  peak: true,
  blend: false,
  aircraft: true,
};


export const OVERLAY_COLOURS = {
  previous: "#38bdf8",
  current: "#facc15",
  kept: "#4ade80",
  rejected: "#f87171",
  peak: "#f472b6",
  aircraft: "rgba(148, 163, 184, 0.45)",
};

/** What was drawn, for tests and the status line. */
export interface Drawn {
  readonly kept: number;
  readonly rejected: number;
  readonly peak: boolean;
  /** Rectangles of the aircraft mask drawn. */
  readonly masked: number;
}

export class FrameCanvas {
  /** Where the last frame was drawn in the canvas, CSS px (for pointing at the frame). */
  lastFit: { dx: number; dy: number; width: number; height: number } | null = null;

  constructor(private readonly canvas: HTMLCanvasElement) {}

  draw(
    image: ImageBitmap | null,
    previous: ImageBitmap | null,
    detail: FrameDetail | null,
    overlays: Overlays,
    mask: readonly MaskRect[] = [],
  ): Drawn {
    const { ctx, width, height } = prepare(this.canvas);
    ctx.fillStyle = "#0b0f14";
    ctx.fillRect(0, 0, width, height);
    if (!image) return { kept: 0, rejected: 0, peak: false, masked: 0 };
    const fit = fitRect(image.width, image.height, width, height);
    this.lastFit = fit;
    if (overlays.blend && previous) {
      ctx.globalAlpha = 1;
      ctx.drawImage(previous, fit.dx, fit.dy, fit.width, fit.height);
      ctx.globalAlpha = 0.5;
      ctx.drawImage(image, fit.dx, fit.dy, fit.width, fit.height);
      ctx.globalAlpha = 1;
    } else {
      ctx.drawImage(image, fit.dx, fit.dy, fit.width, fit.height);
    }
    // Where keypoints were never looked for: the aircraft, found or given.
    const masked = overlays.aircraft ? mask.length : 0;
    if (masked > 0) {
      ctx.fillStyle = OVERLAY_COLOURS.aircraft;
      for (const [x0, y0, x1, y1] of mask) {
        ctx.fillRect(fit.dx + x0 * fit.width, fit.dy + y0 * fit.height, (x1 - x0) * fit.width, (y1 - y0) * fit.height);
      }
    }
    if (!detail) return { kept: 0, rejected: 0, peak: false, masked };
    // Pairs are in the analysed frame's pixels (process size), not the preview's.
    const axes = detail.a_r_axes;
    const place = { ...fit, scale: fit.width / axes.frame_width };
    let kept = 0;
    let rejected = 0;
    ctx.lineWidth = 1.25;
    for (let i = 0; i < detail.pairs.length; i += 1) {
      const pair = detail.pairs[i] as number[];
      const isKept = detail.kept[i] === true;
      if (!isKept && !overlays.rejected) continue;
      const [x0, y0] = toCanvas(place, pair[0] as number, pair[1] as number);
      const [x1, y1] = toCanvas(place, pair[2] as number, pair[3] as number);
      if (overlays.displacements) {
        ctx.strokeStyle = isKept ? OVERLAY_COLOURS.kept : OVERLAY_COLOURS.rejected;
        ctx.beginPath();
        ctx.moveTo(x0, y0);
        ctx.lineTo(x1, y1);
        ctx.stroke();
      }
      if (overlays.previous) {
        ctx.fillStyle = OVERLAY_COLOURS.previous;
        ctx.fillRect(x0 - 1.5, y0 - 1.5, 3, 3);
      }
      if (overlays.current) {
        ctx.strokeStyle = OVERLAY_COLOURS.current;
        ctx.beginPath();
        ctx.arc(x1, y1, 2.5, 0, Math.PI * 2);
        ctx.stroke();
      }
      if (isKept) kept += 1;
      else rejected += 1;
    }
    let peak = false;
    if (overlays.peak && detail.a_r_peak) {
      const [px, py] = toCanvas(place, detail.a_r_peak[0] as number, detail.a_r_peak[1] as number);
      const x = Math.min(Math.max(px, 8), width - 8);
      const y = Math.min(Math.max(py, 8), height - 8);
      const outside = x !== px || y !== py; // the axis lies beyond the frame: mark the edge
      ctx.strokeStyle = OVERLAY_COLOURS.peak;
      ctx.lineWidth = 2;
      ctx.beginPath();
      if (outside) {
        ctx.arc(x, y, 6, 0, Math.PI * 2);
      } else {
        ctx.moveTo(x - 10, y);
        ctx.lineTo(x + 10, y);
        ctx.moveTo(x, y - 10);
        ctx.lineTo(x, y + 10);
        ctx.moveTo(x + 6, y);
        ctx.arc(x, y, 6, 0, Math.PI * 2);
      }
      ctx.stroke();
      peak = true;
    }
    return { kept, rejected, peak, masked };
  }
}
