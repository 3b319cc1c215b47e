// The two accumulators of the current frame (the paper's Figure 8): A_R as a heatmap with a
// colour bar and its peak, A_T as a direction histogram with the downward band F +- eps.
import type { FrameDetail } from "../api/client";
import { heatmapPixels, inferno } from "../lib/colormap";
import { fitRect, inDownwardBand } from "../lib/geometry";
import { prepare } from "./canvas";

const BAR_W = 12;
/** Room for the heatmap's axis labels: image y on the left, image x below. */
const AXIS_PAD = 14;

export function drawRotationAccumulator(canvas: HTMLCanvasElement, detail: FrameDetail | null): void {
  const { ctx, width, height } = prepare(canvas);
  ctx.fillStyle = "#0b0f14";
  ctx.fillRect(0, 0, width, height);
  if (!detail) {
    emptyText(ctx, width, height, "no accumulator for this frame");
    return;
  }
  const axes = detail.a_r_axes;
  const values = detail.a_r_values;
  const pixels = heatmapPixels(values, axes.cols);
  const source = new OffscreenCanvas(axes.cols, axes.rows);
  const sctx = source.getContext("2d");
  if (!sctx) return;
  sctx.putImageData(new ImageData(pixels, axes.cols, axes.rows), 0, 0);
  const fit = fitRect(axes.cols, axes.rows, width - BAR_W - 44 - AXIS_PAD, height - 4 - AXIS_PAD);
  const ox = fit.dx + AXIS_PAD;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(source, ox, fit.dy + 2, fit.width, fit.height);
  // The frame's own rectangle inside the (possibly larger) voting area.
  const cell = fit.scale / axes.cell_px;
  ctx.strokeStyle = "rgba(255,255,255,0.5)";
  ctx.setLineDash([4, 3]);
  ctx.strokeRect(
    ox - axes.origin_x * cell,
    fit.dy + 2 - axes.origin_y * cell,
    axes.frame_width * cell,
    axes.frame_height * cell,
  );
  ctx.setLineDash([]);
  let top = 0;
  for (const row of values) for (const v of row) if (v > top) top = v;
  if (detail.a_r_peak) {
    const x = ox + ((detail.a_r_peak[0] as number) - axes.origin_x) * cell;
    const y = fit.dy + 2 + ((detail.a_r_peak[1] as number) - axes.origin_y) * cell;
    ctx.strokeStyle = "#22d3ee";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(x, y, 7, 0, Math.PI * 2);
    ctx.stroke();
  }
  // Colour bar: 0 at the bottom, the peak's count at the top.
  const bx = width - BAR_W - 40;
  for (let k = 0; k < 64; k += 1) {
    const [r, g, b] = inferno(1 - k / 63);
    ctx.fillStyle = `rgb(${r},${g},${b})`;
    ctx.fillRect(bx, 4 + (k * (height - 8)) / 64, BAR_W, (height - 8) / 64 + 1);
  }
  ctx.fillStyle = "#cbd5e1";
  ctx.font = "11px system-ui, sans-serif";
  ctx.textBaseline = "top";
  ctx.fillText(String(top), bx + BAR_W + 4, 4);
  ctx.textBaseline = "bottom";
  ctx.fillText("0", bx + BAR_W + 4, height - 4);
  ctx.textBaseline = "middle";
  ctx.fillText("votes", bx + BAR_W + 4, height / 2);
  // Axis labels: the voting grid is the image plane (the dashed box is the frame itself).
  ctx.fillStyle = "#94a3b8";
  ctx.textAlign = "center";
  ctx.textBaseline = "bottom";
  ctx.fillText("rotation centre, image x →", ox + fit.width / 2, height);
  ctx.save();
  ctx.translate(AXIS_PAD / 2 + 1, fit.dy + 2 + fit.height / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textBaseline = "middle";
  ctx.fillText("image y ↓", 0, 0);
  ctx.restore();
  ctx.textAlign = "left";
}

export function drawDirectionAccumulator(canvas: HTMLCanvasElement, detail: FrameDetail | null): void {
  const { ctx, width, height } = prepare(canvas);
  ctx.fillStyle = "#0b0f14";
  ctx.fillRect(0, 0, width, height);
  if (!detail) {
    emptyText(ctx, width, height, "no accumulator for this frame");
    return;
  }
  const eps = detail.thresholds.eps_f_deg ?? 40;
  const left = 40;
  const right = 14; // the last tick's label ("360") centred on the axis end needs this
  const bottom = height - 28;
  const plotW = width - left - right;
  const plotH = bottom - 6;
  const top = Math.max(1, ...detail.a_t);
  // The downward band F +- eps (Eq. 4: beta 270 is straight down in the image).
  ctx.fillStyle = "rgba(53,183,121,0.18)";
  for (let beta = 1; beta <= 360; beta += 1) {
    if (inDownwardBand(beta, eps)) ctx.fillRect(left + ((beta - 1) / 360) * plotW, 6, plotW / 360 + 0.5, plotH);
  }
  for (let beta = 1; beta <= 360; beta += 1) {
    const votes = detail.a_t[beta - 1] ?? 0;
    if (votes === 0) continue;
    const h = (votes / top) * plotH;
    ctx.fillStyle = beta === detail.a_t_peak_bin ? "#facc15" : inDownwardBand(beta, eps) ? "#35b779" : "#94a3b8";
    ctx.fillRect(left + ((beta - 1) / 360) * plotW, bottom - h, Math.max(plotW / 360, 1), h);
  }
  ctx.strokeStyle = "#475569";
  ctx.beginPath();
  ctx.moveTo(left, bottom + 0.5);
  ctx.lineTo(left + plotW, bottom + 0.5);
  ctx.stroke();
  ctx.fillStyle = "#cbd5e1";
  ctx.font = "11px system-ui, sans-serif";
  ctx.textBaseline = "top";
  for (const beta of [0, 90, 180, 270, 360]) {
    const x = left + (beta / 360) * plotW;
    ctx.textAlign = "center";
    ctx.fillText(beta === 270 ? "270 ↓" : String(beta), x, bottom + 2);
  }
  ctx.textAlign = "right";
  ctx.fillText(String(top), left - 4, 6);
  ctx.fillText("0", left - 4, bottom - 11);
  // Axis labels.
  ctx.fillStyle = "#94a3b8";
  ctx.textAlign = "center";
  ctx.textBaseline = "bottom";
  ctx.fillText("displacement direction β (°)", left + plotW / 2, height);
  ctx.save();
  ctx.translate(9, 6 + plotH / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textBaseline = "middle";
  ctx.fillText("votes", 0, 0);
  ctx.restore();
  ctx.textAlign = "left";
}

function emptyText(ctx: CanvasRenderingContext2D, width: number, height: number, text: string): void {
  ctx.fillStyle = "#64748b";
  ctx.font = "12px system-ui, sans-serif";
  ctx.textAlign = "center";
  ctx.textBaseline = "middle";
  ctx.fillText(text, width / 2, height / 2);
  ctx.textAlign = "left";
}
