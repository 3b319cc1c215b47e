import fc from "fast-check";
import { describe, expect, it } from "vitest";
import type { Plotted } from "../../frontend/src/lib/envelope";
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

const records = (frames: number[], rotation: (number | null)[], down: (number | null)[]): Plotted => ({
  x: Float64Array.from(frames, (f) => f + 0.5),
  values: new Map([
    ["rotation_deg_s", Float32Array.from(rotation, (v) => v ?? Number.NaN)],
    ["shift_down_px", Float32Array.from(down, (v) => v ?? Number.NaN)],
  ]),
  perFrame: true,
  start: 0,
  end: 5,
  framesPerPoint: 1,
  runs: null,
});
const opts = { total: 5, fps: 30, processHeight: 270, rotationThreshold: 50, downThreshold: 0.1 };

describe("motionStrip", () => {
  it("places each record at its frame, in the rules' units, with failed fits capped", () => {
    const m = motionStrip([records([0, 2, 3], [-100, 9000, null], [3, -2, 1.5])], opts);
    expect(Array.from(m.rotationDegS)).toEqual([100, Number.NaN, 720, Number.NaN, Number.NaN]);
    expect(m.downFhS[0]).toBeCloseTo((3 * 30) / 270);
    expect(m.downFhS[2]).toBe(0); // the ground moving up is no downward rate
    expect(Number.isNaN(m.downFhS[1] as number)).toBe(true);
  });

  it("spreads a run's strongest reading over its frames, and finer data wins where it is", () => {
    const overview: Plotted = {
      x: Float64Array.from([0.5, 1.5, 3, 4]),
      values: new Map([
        ["rotation_deg_s", Float32Array.from([-200, 50, Number.NaN, Number.NaN])],
        ["shift_down_px", Float32Array.from([0, 9, Number.NaN, Number.NaN])],
      ]),
      perFrame: false,
      start: 0,
      end: 5,
      framesPerPoint: 1,
      runs: { lo: Int32Array.from([0, 2]), hi: Int32Array.from([2, 5]) },
    };
    const m = motionStrip([overview, records([1], [10], [null])], opts);
    expect(Array.from(m.rotationDegS)).toEqual([200, 10, Number.NaN, Number.NaN, Number.NaN]);
    expect(m.downFhS[0]).toBeCloseTo((9 * 30) / 270);
    expect(Number.isNaN(m.downFhS[1] as number)).toBe(true);
  });

  it("never scales under twice the threshold, so a calm flight draws small", () => {
    expect(scaleFor(Float32Array.from([1, 2, 3]), 50)).toBe(100);
    expect(scaleFor(Float32Array.from([Number.NaN]), 0)).toBe(1);
  });
});
