// The timeline's "motion" lane: the image's rotation rate above its centre line and the
// ground's downward rate below it, as an audio editor draws a waveform, so a boundary can be
// placed by eye. Per pixel column the strongest reading in its frames is drawn. Pure.
import { MAX_RATE_DEG_S } from "./clip";
import type { Plotted } from "./envelope";
import type { View } from "./timeline-math";

/** Per-frame rates over the whole video (NaN where nothing was measured) and their scales. */
export interface Motion {
  /** |image rotation| per frame, deg/s. */
  readonly rotationDegS: Float32Array;
  /** The ground's downward rate per frame, frame heights per second (upward motion is 0). */
  readonly downFhS: Float32Array;
  /** The rate drawn at full height: at least twice the rule's threshold. */
  readonly rotationScale: number;
  readonly downScale: number;
  /** The rules' thresholds, drawn as lines (NaN: none). */
  readonly rotationThreshold: number;
  readonly downThreshold: number;
}

/** The motion lane's data over the whole video from what has been fetched: a whole-flight
 * overview (runs' extremes spread over their frames), then finer data over it where there is. */
export function motionStrip(
  sources: readonly Plotted[],
  opts: { total: number; fps: number; processHeight: number; rotationThreshold: number; downThreshold: number },
): Motion {
  const rotation = new Float32Array(opts.total).fill(Number.NaN);
  const down = new Float32Array(opts.total).fill(Number.NaN);
  const toDown = (px: number): number => (opts.processHeight > 0 ? Math.max((px * opts.fps) / opts.processHeight, 0) : Number.NaN);
  for (const source of sources) {
    const r = source.values.get("rotation_deg_s");
    const d = source.values.get("shift_down_px");
    const runs = source.runs;
    if (runs) {
      for (let k = 0; k < runs.lo.length; k += 1) {
        // A run's strongest reading either way (its min may be the larger magnitude).
        const rk = Math.max(Math.abs(r?.[2 * k] ?? Number.NaN), Math.abs(r?.[2 * k + 1] ?? Number.NaN));
        const dk = toDown(d?.[2 * k + 1] ?? Number.NaN);
        const lo = Math.max(runs.lo[k] as number, 0);
        const hi = Math.min(runs.hi[k] as number, opts.total);
        if (Number.isFinite(rk)) rotation.fill(Math.min(rk, MAX_RATE_DEG_S), lo, hi);
        if (Number.isFinite(dk)) down.fill(dk, lo, hi);
      }
      continue;
    }
    source.x.forEach((x, i) => {
      const frame = Math.floor(x);
      if (frame < 0 || frame >= opts.total) return;
      const rv = r?.[i] ?? Number.NaN;
      const dv = d?.[i] ?? Number.NaN;
      rotation[frame] = Number.isFinite(rv) ? Math.min(Math.abs(rv), MAX_RATE_DEG_S) : Number.NaN;
      down[frame] = Number.isFinite(dv) ? toDown(dv) : Number.NaN;
    });
  }
  return {
    rotationDegS: rotation,
    downFhS: down,
    rotationScale: scaleFor(rotation, opts.rotationThreshold),
    downScale: scaleFor(down, opts.downThreshold),
    rotationThreshold: opts.rotationThreshold,
    downThreshold: opts.downThreshold,
  };
}

/** The 98th percentile of the finite values, and never under twice the threshold (or 1). */
export function scaleFor(values: Float32Array, threshold: number): number {
  const finite = values.filter(Number.isFinite).sort(); // a typed array sorts by value
  const high = finite.length ? (finite[Math.min(finite.length - 1, Math.floor(finite.length * 0.98))] as number) : 0;
  const floor = Number.isFinite(threshold) && threshold > 0 ? 2 * threshold : 1;
  return Math.max(high, floor);
}

/** The largest finite value in each of `columns` pixel columns of `view` (NaN: none there). */
export function columnPeaks(values: Float32Array, view: View, columns: number): Float32Array {
  const out = new Float32Array(Math.max(columns, 0)).fill(Number.NaN);
  const span = view.end - view.start;
  if (span <= 0) return out;
  for (let c = 0; c < columns; c += 1) {
    // The frames whose extent [f, f + 1) overlaps this column's [x, x + 1).
    const from = Math.max(Math.floor(view.start + (c / columns) * span), 0);
    const to = Math.min(Math.ceil(view.start + ((c + 1) / columns) * span), values.length);
    let peak = Number.NaN;
    for (let f = from; f < to; f += 1) {
      const v = values[f] as number;
      if (Number.isFinite(v) && !(v <= peak)) peak = v;
    }
    out[c] = peak;
  }
  return out;
}
