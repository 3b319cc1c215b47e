import { describe, expect, it } from "vitest";
import { FIRST_FRAME, GROUND_STILL, gapRuns, NO_FIT, NO_KEYPOINTS, NO_MATCHES, NONE_KEPT, whyUnmeasured } from "../../frontend/src/lib/gaps";

describe("why a curve has a gap", () => {
  const counts = {
    keypoints: [50, 0, 80, 80, 80, 80],
    matches: [0, 0, 0, 40, 40, 40],
    kept: [0, 0, 0, 0, 30, 30],
    medianMotionPx: [Number.NaN, Number.NaN, Number.NaN, Number.NaN, 0.2, 3],
  };
  const params = { minMotionPx: 0.75 };
  const why = (i: number): string => whyUnmeasured(i + 0.5, counts, i, params);

  it("reads the counts in order: first frame, no keypoints, no match, none kept, still, no fit", () => {
    expect([0, 1, 2, 3, 4, 5].map(why)).toEqual([FIRST_FRAME, NO_KEYPOINTS, NO_MATCHES, NONE_KEPT, GROUND_STILL, NO_FIT]);
  });

  it("groups the nulls into runs from where the line stops to where it resumes, split by reason", () => {
    const x = [0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5];
    const values = [null, 1, null, null, 2, null, null];
    const reasons = ["a", "-", "b", "b", "-", "c", "d"];
    expect(gapRuns(x, values, (i) => reasons[i] as string)).toEqual([
      { from: 0.5, to: 1.5, reason: "a" },
      { from: 1.5, to: 4.5, reason: "b" },
      { from: 4.5, to: 6.5, reason: "c" },
      { from: 5.5, to: 6.5, reason: "d" },
    ]);
    expect(gapRuns(x, [1, 2, 3, 4, 5, 6, 7], () => "x")).toEqual([]);
  });
});
