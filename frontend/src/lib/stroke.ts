// A curve as a software canvas draws it cheaply. A stretch denser than the pixels becomes a
// filled band from each pixel column's lowest to its highest value, elsewhere a line through at
// most four vertices a column; a gap (null or NaN) is a break. Measured on a 20-minute flight's
// zoom (scripts/browser_bench.py): full-height strokes, one per column, cost the canvas 100 ms
// a frame zoomed out, and uPlot's clip region for thousands of gaps more again. Pure: points
// in, moveTo/lineTo calls out.

/** Where the vertices go (a Path2D, or a recorder in tests). */
export interface PathSink {
  moveTo(x: number, y: number): void;
  lineTo(x: number, y: number): void;
}

/** Points per pixel column from which a run of the curve is drawn as a band, not a line. */
export const BAND_DENSITY = 2;

interface Column {
  x: number;
  first: number;
  low: number;
  high: number;
  last: number;
  /** Whether the lowest came before the highest. */
  lowFirst: boolean;
}

/**
 * Draws points `[i0, i1]` (x ascending) as a curve; returns the vertices emitted.
 *
 * Each run of points between gaps (null or NaN) is drawn on its own: where it holds at least
 * `BAND_DENSITY` points per pixel column, as a filled band from each column's lowest to its
 * highest value (`band`: what a line through every point would cover, as an audio editor
 * draws a long waveform; rasterising thousands of full-height strokes is what made a zoomed-out
 * chart cost 100 ms a frame); otherwise as a line (`line`) through each column's first, lowest,
 * highest and last value, in the order they came. `toX` and `toY` turn values into canvas
 * pixels; x is rounded to whole columns. A lone reading becomes a one-pixel dash.
 */
export function strokeColumns(
  xs: ArrayLike<number>,
  ys: ArrayLike<number | null | undefined>,
  i0: number,
  i1: number,
  toX: (value: number) => number,
  toY: (value: number) => number,
  line: PathSink,
  band: PathSink = line,
): number {
  let emitted = 0;
  let run: Column[] = [];
  let points = 0;
  let seen = 0;
  let lowAt = 0;
  let highAt = 0;

  const end = (): void => {
    if (run.length === 0) return;
    emitted += points >= BAND_DENSITY * run.length ? drawBand(run, band) : drawLine(run, line);
    run = [];
    points = 0;
  };

  for (let i = i0; i <= i1; i += 1) {
    const value = ys[i];
    if (value === null || value === undefined || !Number.isFinite(value)) {
      end();
      continue;
    }
    const x = Math.round(toX(xs[i] as number));
    const y = toY(value);
    points += 1;
    let column = run[run.length - 1];
    if (!column || column.x !== x) {
      column = { x, first: y, low: y, high: y, last: y, lowFirst: true };
      run.push(column);
      seen = lowAt = highAt = 0;
    }
    seen += 1;
    column.last = y;
    if (y < column.low) {
      column.low = y;
      lowAt = seen;
    }
    if (y > column.high) {
      column.high = y;
      highAt = seen;
    }
    column.lowFirst = lowAt <= highAt;
  }
  end();
  return emitted;
}

function drawLine(run: readonly Column[], sink: PathSink): number {
  let emitted = 0;
  let lastX = 0;
  let lastY = 0;
  const vertex = (x: number, y: number): void => {
    if (emitted === 0) sink.moveTo(x, y);
    else sink.lineTo(x, y);
    emitted += 1;
    lastX = x;
    lastY = y;
  };
  for (const c of run) {
    const [a, b] = c.lowFirst ? [c.low, c.high] : [c.high, c.low];
    vertex(c.x, c.first);
    if (a !== c.first) vertex(c.x, a);
    if (b !== a) vertex(c.x, b);
    if (c.last !== b) vertex(c.x, c.last);
  }
  if (emitted === 1) {
    sink.lineTo(lastX + 1, lastY); // a lone reading: a dash, or it would draw nothing
    emitted += 1;
  }
  return emitted;
}

/** Half the least height a band is drawn with, px: a flat stretch still shows, as a line would. */
const HALF_LINE_PX = 0.6;

function drawBand(run: readonly Column[], sink: PathSink): number {
  // Each column spans [x - 0.5, x + 0.5]: along the top edge left to right, back along the bottom.
  for (const [k, c] of run.entries()) {
    const mid = (c.low + c.high) / 2;
    const top = Math.min(c.low, mid - HALF_LINE_PX);
    if (k === 0) sink.moveTo(c.x - 0.5, top);
    else sink.lineTo(c.x - 0.5, top);
    sink.lineTo(c.x + 0.5, top);
  }
  for (let k = run.length - 1; k >= 0; k -= 1) {
    const c = run[k] as Column;
    const mid = (c.low + c.high) / 2;
    const bottom = Math.max(c.high, mid + HALF_LINE_PX);
    sink.lineTo(c.x + 0.5, bottom);
    sink.lineTo(c.x - 0.5, bottom);
  }
  return 4 * run.length;
}
