import { describe, expect, it } from "vitest";
import { maskRects } from "../../frontend/src/lib/maskEdit";

describe("maskRects", () => {
  it("reads an analysis's static_mask as rectangles of the frame", () => {
    expect(maskRects({ static_mask: [[0, 0.8, 1, 1], [0.4, 0.5, 0.6, 0.8]] })).toEqual([
      [0, 0.8, 1, 1],
      [0.4, 0.5, 0.6, 0.8],
    ]);
  });

  it("draws nothing for parameters without one, or for what is not rectangles", () => {
    expect(maskRects(null)).toEqual([]);
    expect(maskRects({})).toEqual([]);
    expect(maskRects({ static_mask: "cowling" })).toEqual([]);
    expect(maskRects({ static_mask: [[0, 0.8, 1], [0, 0.8, 1, 2], ["a", 0, 1, 1], [0, 0.9, 1, 1]] })).toEqual([[0, 0.9, 1, 1]]);
  });
});
