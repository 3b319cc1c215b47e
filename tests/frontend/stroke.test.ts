import fc from "fast-check";
import { describe, expect, it } from "vitest";
import { BAND_DENSITY, type PathSink, strokeColumns } from "../../frontend/src/lib/stroke";

type Op = { kind: "move" | "line"; x: number; y: number };

function record(): PathSink & { ops: Op[] } {
  const ops: Op[] = [];
  return { ops, moveTo: (x, y) => ops.push({ kind: "move", x, y }), lineTo: (x, y) => ops.push({ kind: "line", x, y }) };
}

interface Run {
  /** Each pixel column's [min, max]. */
  columns: Map<number, [number, number]>;
  points: number;
}

/** The runs of points between gaps (brute force). */
function runsOf(xs: number[], ys: (number | null)[], toX: (v: number) => number): Run[] {
  const runs: Run[] = [];
  let current: Run | null = null;
  ys.forEach((y, i) => {
    if (y === null || !Number.isFinite(y)) {
      current = null;
      return;
    }
    if (!current) {
      current = { columns: new Map(), points: 0 };
      runs.push(current);
    }
    current.points += 1;
    const x = Math.round(toX(xs[i] as number));
    const [lo, hi] = current.columns.get(x) ?? [y, y];
    current.columns.set(x, [Math.min(lo, y), Math.max(hi, y)]);
  });
  return runs;
}

function split(ops: Op[]): Op[][] {
  const runs: Op[][] = [];
  for (const op of ops) {
    if (op.kind === "move") runs.push([op]);
    else runs[runs.length - 1]?.push(op);
  }
  return runs;
}

describe("strokeColumns", () => {
  it("covers each pixel column's extremes, breaks at every gap, and bands only the dense runs", () => {
    const point = fc.oneof(fc.constant(null), fc.constant(Number.NaN), fc.double({ min: -50, max: 50, noNaN: true }));
    fc.assert(
      fc.property(fc.array(point, { minLength: 1, maxLength: 300 }), fc.double({ min: 0.05, max: 3, noNaN: true }), (ys, pxPerPoint) => {
        const xs = ys.map((_, i) => i + 0.5);
        const toX = (v: number): number => v * pxPerPoint;
        const line = record();
        const band = record();
        const emitted = strokeColumns(xs, ys, 0, ys.length - 1, toX, (v) => v, line, band);
        expect(emitted).toBe(line.ops.length + band.ops.length);
        const want = runsOf(xs, ys, toX);
        const dense = want.filter((r) => r.points >= BAND_DENSITY * r.columns.size);
        const sparse = want.filter((r) => r.points < BAND_DENSITY * r.columns.size);
        const lines = split(line.ops);
        const bands = split(band.ops);
        expect([lines.length, bands.length]).toEqual([sparse.length, dense.length]);
        lines.forEach((ops, r) => {
          const { columns } = sparse[r] as Run;
          const lone = columns.size === 1 && ops.length === 2 && ops[1]?.x === (ops[0]?.x ?? 0) + 1;
          for (const [x, [lo, hi]] of columns) {
            const ysAt = ops.filter((o) => o.x === x).map((o) => o.y);
            expect(ysAt.length).toBeGreaterThan(0);
            expect(ysAt.length).toBeLessThanOrEqual(4);
            expect(Math.min(...ysAt)).toBe(lo);
            expect(Math.max(...ysAt)).toBe(hi);
          }
          expect(ops.filter((o) => !columns.has(o.x)).length).toBe(lone ? 1 : 0);
        });
        bands.forEach((ops, r) => {
          // Along the top left to right, two vertices a column, then back along the bottom.
          const columns = [...(dense[r] as Run).columns].sort((a, b) => a[0] - b[0]);
          const n = columns.length;
          expect(ops.length).toBe(4 * n);
          columns.forEach(([x, [lo, hi]], k) => {
            const at = (i: number): Op => ops[i] as Op;
            const [t0, t1, b1, b0] = [at(2 * k), at(2 * k + 1), at(4 * n - 2 - 2 * k), at(4 * n - 1 - 2 * k)];
            expect([t0.x, t1.x, b1.x, b0.x]).toEqual([x - 0.5, x + 0.5, x + 0.5, x - 0.5]);
            expect(t0.y).toBe(t1.y);
            expect(b0.y).toBe(b1.y);
            expect(t0.y).toBeLessThanOrEqual(lo);
            expect(b0.y).toBeGreaterThanOrEqual(hi);
            expect(b0.y - t0.y).toBeLessThanOrEqual(Math.max(hi - lo, 1.2) + 1e-9); // no taller than it must be
          });
        });
      }),
    );
  });

  it("draws a lone reading between gaps as a one-pixel dash", () => {
    const sink = record();
    strokeColumns([0.5, 1.5, 2.5], [null, 7, null], 0, 2, (v) => v * 10, (v) => v, sink);
    expect(sink.ops).toEqual([
      { kind: "move", x: 15, y: 7 },
      { kind: "line", x: 16, y: 7 },
    ]);
  });

  it("keeps a column's lowest and highest in the order they came", () => {
    const sink = record();
    // All in one column: first 5, then the highest 9, then the lowest 1, last 4.
    // (Four points in one column are dense: drawn as a band unless the band goes elsewhere.)
    strokeColumns([0, 0.1, 0.2, 0.3], [5, 9, 1, 4], 0, 3, () => 3, (v) => v, sink, record());
    expect(sink.ops).toEqual([]);
    strokeColumns([0, 0.1, 0.2, 0.3, 10, 20, 30, 40], [5, 9, 1, 4, 4, 4, 4, 4], 0, 7, (v) => (v < 1 ? 3 : v), (v) => v, sink, record());
    expect(sink.ops.map((o) => o.y).slice(0, 4)).toEqual([5, 9, 1, 4]);
  });

  it("reads only the range it is given", () => {
    const sink = record();
    const n = strokeColumns([0, 1, 2, 3, 4], [1, 2, 3, 4, 5], 1, 3, (v) => v, (v) => v, sink);
    expect(n).toBe(3);
    expect(sink.ops.map((o) => o.x)).toEqual([1, 2, 3]);
  });
});
