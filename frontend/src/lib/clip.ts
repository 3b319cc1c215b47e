// Readings no aircraft can produce (a failed fit on one frame reads thousands of deg/s) would
// flatten a rate chart to a line at zero. They are drawn at the chart's cap instead, and a
// series of their own marks where that happened.

/** Faster than any aircraft spins (the summary keeps such readings out too; pipeline/summary.py). */
export const MAX_RATE_DEG_S = 720;

/** ``values`` with every magnitude over ``cap`` drawn at the cap, and the marks: the cap
 * where a value was clipped, null elsewhere. */
export function clipAt(values: readonly (number | null)[], cap: number): { values: (number | null)[]; clipped: (number | null)[] } {
  const out: (number | null)[] = [];
  const clipped: (number | null)[] = [];
  for (const v of values) {
    if (v !== null && Math.abs(v) > cap) {
      out.push(Math.sign(v) * cap);
      clipped.push(cap);
    } else {
      out.push(v);
      clipped.push(null);
    }
  }
  return { values: out, clipped };
}
