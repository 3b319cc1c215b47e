import { describe, expect, it } from "vitest";
import { clipAt, MAX_RATE_DEG_S } from "../../frontend/src/lib/clip";

describe("impossible readings", () => {
  it("are drawn at the cap and marked, the rest untouched", () => {
    const { values, clipped } = clipAt([10, null, 5000, -900, 719], MAX_RATE_DEG_S);
    expect(values).toEqual([10, null, 720, -720, 719]);
    expect(clipped).toEqual([null, null, 720, 720, null]);
  });
});
