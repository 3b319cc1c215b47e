import fc from "fast-check";
import { describe, expect, it } from "vitest";
import { clampPanel, keyResize, parseSize } from "../../frontend/src/lib/panels";

const limits = { min: 60, max: 400 };

describe("clampPanel", () => {
  it("keeps any size within the limits", () => {
    fc.assert(
      fc.property(fc.double({ noNaN: false }), (size) => {
        const out = clampPanel(size, limits);
        return out >= limits.min && out <= limits.max;
      }),
    );
  });

  it("lets the minimum win on a screen too small for both limits", () => {
    expect(clampPanel(10, { min: 120, max: 80 })).toBe(120);
  });
});

describe("keyResize", () => {
  it("steps with the arrows and the page keys, and jumps with Home and End", () => {
    expect(keyResize(200, "ArrowUp", limits)).toBe(220);
    expect(keyResize(200, "ArrowDown", limits)).toBe(180);
    expect(keyResize(200, "PageUp", limits)).toBe(280);
    expect(keyResize(390, "PageUp", limits)).toBe(400);
    expect(keyResize(200, "Home", limits)).toBe(400);
    expect(keyResize(200, "End", limits)).toBe(60);
    expect(keyResize(200, "x", limits)).toBeNull();
  });
});

describe("parseSize", () => {
  it("reads a stored number and falls back on nothing or garbage", () => {
    expect(parseSize("240", 100)).toBe(240);
    expect(parseSize(null, 100)).toBe(100);
    expect(parseSize("wide", 100)).toBe(100);
    expect(parseSize("-5", 100)).toBe(100);
  });
});
