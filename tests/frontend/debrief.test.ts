import { describe, expect, test } from "vitest";
import { clock, scaleFor, shown, slotX, verdict } from "../../frontend/src/lib/debrief";

describe("debrief", () => {
  test("values are shown to a tenth, nothing as a dash", () => {
    expect(shown(2.04)).toBe("2.0");
    expect(shown(null)).toBe("–");
    expect(shown("left")).toBe("left");
  });
  test("a verdict only where there is something to judge", () => {
    const check = { measure: "pull-out (s)", briefed: 5, flown: 6.2, note: "" };
    expect(verdict({ ...check, ok: false })).toBe("outside");
    expect(verdict({ ...check, ok: true })).toBe("within");
    expect(verdict({ ...check, ok: null })).toBe("");
  });
  test("clock times", () => {
    expect(clock(75.25)).toBe("1:15.3");
    expect(clock(3)).toBe("0:03.0");
  });
  test("the scale puts the largest value near the top and zero at the bottom", () => {
    const s = scaleFor([2, 2.5, null, 3], 100, 10);
    expect(s.y(0)).toBeCloseTo(90);
    expect(s.y(null)).toBeNull();
    expect((s.y(3) as number) > 10 && (s.y(3) as number) < 20).toBe(true);
    expect(slotX(0, 4, 400)).toBe(50);
  });
});
