import { describe, expect, test } from "vitest";
import { boundaryFrames, disagreement, framesPerLabel, nextBoundary, previousBoundary, type Seg, segmentIndexAt } from "../../frontend/src/lib/segments";

const truth: Seg[] = [
  { start_frame: 0, end_frame: 90, label: "rotation" },
  { start_frame: 90, end_frame: 150, label: "diving" },
  { start_frame: 150, end_frame: 240, label: "recovery" },
];
const pred: Seg[] = [
  { start_frame: 0, end_frame: 97, label: "rotation" },
  { start_frame: 97, end_frame: 150, label: "diving" },
  { start_frame: 150, end_frame: 230, label: "recovery" },
];

/** Per-frame labels, the slow way, to check the sweep against. */
function labels(segments: readonly Seg[], total: number): (string | null)[] {
  const out: (string | null)[] = new Array(total).fill(null);
  for (const s of segments) for (let f = s.start_frame; f < s.end_frame && f < total; f += 1) out[f] = s.label;
  return out;
}

describe("segments", () => {
  test("segment at a frame by binary search", () => {
    expect(segmentIndexAt(truth, 0)).toBe(0);
    expect(segmentIndexAt(truth, 89)).toBe(0);
    expect(segmentIndexAt(truth, 90)).toBe(1);
    expect(segmentIndexAt(truth, 239)).toBe(2);
    expect(segmentIndexAt(truth, 240)).toBe(-1);
    expect(segmentIndexAt([], 3)).toBe(-1);
  });

  test("boundaries of all tiers, sorted, once each", () => {
    expect(boundaryFrames([truth, pred])).toEqual([0, 90, 97, 150, 230, 240]);
    expect(previousBoundary([0, 90, 97], 97)).toBe(90);
    expect(previousBoundary([0, 90, 97], 0)).toBeNull();
    expect(nextBoundary([0, 90, 97], 90)).toBe(97);
    expect(nextBoundary([0, 90, 97], 97)).toBeNull();
  });

  test("disagreement runs where labels differ, merged", () => {
    expect(disagreement(truth, pred, 240)).toEqual([
      { start_frame: 90, end_frame: 97 },
      { start_frame: 230, end_frame: 240 },
    ]);
    expect(disagreement(truth, truth, 240)).toEqual([]);
    expect(disagreement(truth, [], 240)).toEqual([{ start_frame: 0, end_frame: 240 }]);
  });

  test("disagreement equals a frame-by-frame comparison on random tiers", () => {
    let seed = 7;
    const random = (n: number): number => {
      seed = (seed * 1103515245 + 12345) % 2 ** 31;
      return seed % n;
    };
    const names = ["rotation", "diving", "recovery"];
    const tier = (total: number): Seg[] => {
      const out: Seg[] = [];
      let f = random(5);
      while (f < total) {
        const len = 1 + random(30);
        out.push({ start_frame: f, end_frame: Math.min(f + len, total), label: names[random(3)] as string });
        f += len + (random(4) === 0 ? random(5) : 0); // sometimes a gap
      }
      return out;
    };
    for (let trial = 0; trial < 200; trial += 1) {
      const total = 1 + random(300);
      const a = tier(total);
      const b = tier(total);
      const la = labels(a, total);
      const lb = labels(b, total);
      const expected = la.map((x, i) => x !== lb[i]);
      const got = new Array(total).fill(false);
      const runs = disagreement(a, b, total);
      for (const r of runs) for (let f = r.start_frame; f < r.end_frame; f += 1) got[f] = true;
      expect(got).toEqual(expected);
      for (let i = 1; i < runs.length; i += 1) expect((runs[i] as Seg).start_frame).toBeGreaterThan((runs[i - 1] as Seg).end_frame);
    }
  });

  test("frames per label", () => {
    expect(Object.fromEntries(framesPerLabel(truth))).toEqual({ rotation: 90, diving: 60, recovery: 90 });
  });
});
