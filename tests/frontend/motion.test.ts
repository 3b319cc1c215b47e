import fc from "fast-check";
import { describe, expect, it } from "vitest";
import { columnPeaks, motionStrip, scaleFor } from "../../frontend/src/lib/motion";

/** Frame by frame: the largest finite value among the frames whose extent touches each column. */
function bruteForce(values: Float32Array, view: { start: number; end: number }, columns: number): number[] {
  const span = view.end - view.start;
  return Array.from({ length: columns }, (_, c) => {
    const x0 = view.start + (c / columns) * span;
    const x1 = view.start + ((c + 1) / columns) * span;
    let peak = Number.NaN;
    for (let f = 0; f < values.length; f += 1) {
      const v = values[f] as number;
      if (f + 1 > x0 && f < x1 && Number.isFinite(v) && !(v <= peak)) peak = v;
    }
    return peak;
  });
}

describe("columnPeaks", () => {
  it("agrees with a frame-by-frame reference at any zoom", () => {
    fc.assert(
      fc.property(
        fc.array(fc.oneof(fc.constant(Number.NaN), fc.integer({ min: 0, max: 500 })), { minLength: 1, maxLength: 300 }),
        fc.integer({ min: 1, max: 120 }),
        fc.nat(),
        fc.nat(),
        (raw, columns, a, b) => {
          const values = Float32Array.from(raw);
          const start = a % values.length;
          const end = start + 1 + (b % (values.length - start));
          const out = Array.from(columnPeaks(values, { start, end }, columns));
          expect(out).toEqual(bruteForce(values, { start, end }, columns));
        },
      ),
    );
  });

  it("marks a column with no measured frame as NaN, not zero", () => {
    const values = Float32Array.from([Number.NaN, Number.NaN, 5, 7]);
    const out = columnPeaks(values, { start: 0, end: 4 }, 2);
    expect(Number.isNaN(out[0])).toBe(true);
    expect(out[1]).toBe(7);
  });
});

describe("motionStrip", () => {
  it("places each record at its frame, in the rules' units, with failed fits capped", () => {
    const m = motionStrip([0, 2, 3], [-100, 9000, null], [3, -2, 1.5], {
      total: 5,
      fps: 30,
      processHeight: 270,
      rotationThreshold: 50,
      downThreshold: 0.1,
    });
    expect(Array.from(m.rotationDegS)).toEqual([100, Number.NaN, 720, Number.NaN, Number.NaN]);
    expect(m.downFhS[0]).toBeCloseTo((3 * 30) / 270);
    expect(m.downFhS[2]).toBe(0); // the ground moving up is no downward rate
    expect(Number.isNaN(m.downFhS[1] as number)).toBe(true);
  });

  it("never scales under twice the threshold, so a calm flight draws small", () => {
    expect(scaleFor(Float32Array.from([1, 2, 3]), 50)).toBe(100);
    expect(scaleFor(Float32Array.from([Number.NaN]), 0)).toBe(1);
  });
});
