import { describe, expect, it } from "vitest";
import { eraseAt, onFrame, paramsWithMask, regionFrom } from "../../frontend/src/lib/maskEdit";

describe("regionFrom", () => {
  it("spans a drag in any direction, clamped to the frame", () => {
    expect(regionFrom({ x: 0.6, y: 1.2 }, { x: 0.2, y: 0.7 })).toEqual([0.2, 0.7, 0.6, 1]);
  });
  it("is nothing for a click", () => {
    expect(regionFrom({ x: 0.5, y: 0.5 }, { x: 0.503, y: 0.6 })).toBeNull();
  });
});

describe("eraseAt", () => {
  const mask = [
    [0, 0.8, 1, 1],
    [0.4, 0.7, 0.6, 0.9],
  ] as const;
  it("erases the region on top under the point", () => {
    expect(eraseAt(mask, { x: 0.5, y: 0.85 })).toEqual([[0, 0.8, 1, 1]]);
    expect(eraseAt(mask, { x: 0.1, y: 0.85 })).toEqual([[0.4, 0.7, 0.6, 0.9]]);
  });
  it("keeps the mask where no region is", () => {
    expect(eraseAt(mask, { x: 0.1, y: 0.1 })).toBe(mask);
  });
});

describe("paramsWithMask", () => {
  it("keeps the other params and turns the finder off for an emptied mask", () => {
    const params = { t_r: 0.1, aircraft_mask: "auto", static_mask: [[0, 0, 1, 0.1]] };
    expect(paramsWithMask(params, [[0, 0.9, 1, 1]])).toEqual({ t_r: 0.1, aircraft_mask: "auto", static_mask: [[0, 0.9, 1, 1]] });
    expect(paramsWithMask(params, [])).toEqual({ t_r: 0.1, aircraft_mask: "off", static_mask: [] });
  });
});

describe("onFrame", () => {
  const fit = { dx: 10, dy: 0, width: 200, height: 100 };
  it("maps the canvas to the frame's fractions, and the letterbox to nothing", () => {
    expect(onFrame(110, 50, fit)).toEqual({ x: 0.5, y: 0.5 });
    expect(onFrame(5, 50, fit)).toBeNull();
    expect(onFrame(5, 150, fit, true)).toEqual({ x: 0, y: 1 }); // a drag past the edge stops at it
  });
});
