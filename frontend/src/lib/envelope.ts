// What the curves plot, from the server's columns: per-frame records at their frames' centres,
// or, for a range too long to plot frame by frame, each run's min and max as two points (an
// envelope, as an audio editor draws a long waveform). NaN marks a gap. Pure.
import type { WireColumns } from "./wire";

export interface Plotted {
  /** x of each point, in frames (a record of frame f sits at f + 0.5, the timeline's centre). */
  readonly x: Float64Array;
  /** Each field's value per point. */
  readonly values: ReadonlyMap<string, Float32Array>;
  /** Frame by frame (true), or runs' extremes (false: a value at x is a range's min or max). */
  readonly perFrame: boolean;
  /** The frames the points cover, [start, end). */
  readonly start: number;
  readonly end: number;
  /** Frames per point at most (1 frame by frame). */
  readonly framesPerPoint: number;
  /** For runs: each run's first frame and the frame after it (null frame by frame). */
  readonly runs: { readonly lo: Int32Array; readonly hi: Int32Array } | null;
}

/** Per-frame records as plotted points. */
export function fromRecords(wire: WireColumns, fields: readonly string[]): Plotted {
  const frames = wire.arrays.get("frame") ?? new Int32Array(0);
  const values = new Map<string, Float32Array>();
  for (const name of fields) if (name !== "frame") values.set(name, asFloat(wire.arrays.get(name), frames.length));
  return { x: Float64Array.from(frames, (f) => f + 0.5), values, perFrame: true, start: wire.header.start, end: wire.header.end, framesPerPoint: 1, runs: null };
}

/** Runs' extremes as an envelope: each run's min at a quarter of its width, its max at three quarters. */
export function fromRuns(wire: WireColumns, fields: readonly string[]): Plotted {
  const lows = wire.arrays.get("frame") ?? new Int32Array(0);
  const highs = wire.arrays.get("frame_end") ?? lows;
  const n = lows.length;
  const x = new Float64Array(2 * n);
  let widest = 1;
  for (let k = 0; k < n; k += 1) {
    const lo = lows[k] as number;
    const width = (highs[k] as number) - lo;
    widest = Math.max(widest, width);
    x[2 * k] = lo + 0.25 * width;
    x[2 * k + 1] = lo + 0.75 * width;
  }
  const values = new Map<string, Float32Array>();
  for (const name of fields) {
    if (name === "frame") continue;
    const min = asFloat(wire.arrays.get(`${name}.min`), n);
    const max = asFloat(wire.arrays.get(`${name}.max`), n);
    const both = new Float32Array(2 * n);
    for (let k = 0; k < n; k += 1) {
      both[2 * k] = min[k] as number;
      both[2 * k + 1] = max[k] as number;
    }
    values.set(name, both);
  }
  const runs = { lo: Int32Array.from(lows), hi: Int32Array.from(highs) };
  return { x, values, perFrame: false, start: wire.header.start, end: wire.header.end, framesPerPoint: widest / 2, runs };
}

/** The columns as plotted points, whichever form the server sent. */
export function plotted(wire: WireColumns, fields: readonly string[]): Plotted {
  return wire.header.bins === null ? fromRecords(wire, fields) : fromRuns(wire, fields);
}

/** Whether `p` shows `view` at the resolution of `px` pixel columns (or finer). */
export function covers(p: Plotted, view: { start: number; end: number }, px: number): boolean {
  const perPixel = (view.end - view.start) / Math.max(px, 1);
  return p.start <= Math.floor(view.start) && p.end >= Math.ceil(view.end) && (p.perFrame || p.framesPerPoint <= Math.max(perPixel, 1));
}

/** A typed array as float32 of `n` values (a field the server did not send: all NaN). */
function asFloat(values: Float32Array | Int32Array | undefined, n: number): Float32Array {
  if (values instanceof Float32Array) return values;
  return values ? Float32Array.from(values) : new Float32Array(n).fill(Number.NaN);
}
