import { describe, expect, it } from "vitest";
import { covers, fromRecords, fromRuns } from "../../frontend/src/lib/envelope";
import type { WireColumns } from "../../frontend/src/lib/wire";

const wire = (bins: number | null, start: number, end: number, arrays: Record<string, Float32Array | Int32Array>): WireColumns => ({
  header: { start, end, bins, total: 1000, arrays: [] },
  arrays: new Map(Object.entries(arrays)),
});

describe("fromRecords", () => {
  it("puts each record at its frame's centre, and a field never sent is a gap", () => {
    const p = fromRecords(wire(null, 10, 13, { frame: Int32Array.from([10, 11, 12]), hs_r: Float32Array.from([1, 2, 3]) }), ["frame", "hs_r", "kept"]);
    expect(Array.from(p.x)).toEqual([10.5, 11.5, 12.5]);
    expect(Array.from(p.values.get("hs_r") ?? [])).toEqual([1, 2, 3]);
    expect(Array.from(p.values.get("kept") ?? [])).toEqual([Number.NaN, Number.NaN, Number.NaN]);
    expect(p.perFrame).toBe(true);
  });
});

describe("fromRuns", () => {
  it("draws each run as its min then its max, inside the run", () => {
    const p = fromRuns(
      wire(2, 0, 100, {
        frame: Int32Array.from([0, 50]),
        frame_end: Int32Array.from([50, 100]),
        "hs_r.min": Float32Array.from([0.1, Number.NaN]),
        "hs_r.max": Float32Array.from([0.9, Number.NaN]),
      }),
      ["hs_r"],
    );
    expect(Array.from(p.x)).toEqual([12.5, 37.5, 62.5, 87.5]);
    expect(Array.from(p.values.get("hs_r") ?? []).map((v) => Math.round(v * 10) / 10)).toEqual([0.1, 0.9, Number.NaN, Number.NaN]);
    expect(p.framesPerPoint).toBe(25);
  });
});

describe("covers", () => {
  const runs = fromRuns(wire(4, 0, 1000, { frame: Int32Array.from([0, 250, 500, 750]), frame_end: Int32Array.from([250, 500, 750, 1000]) }), []);
  it("is true for a view inside the data at no finer a zoom than its points", () => {
    expect(covers(runs, { start: 0, end: 1000 }, 4)).toBe(true);
    expect(covers(runs, { start: 0, end: 1000 }, 1000)).toBe(false); // a frame per pixel needs finer data
    expect(covers(runs, { start: -1, end: 500 }, 2)).toBe(false);
  });
});
