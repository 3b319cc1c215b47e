import { describe, expect, test } from "vitest";
import { heatmapPixels, inferno, labelColour, PHASE_COLOURS } from "../../frontend/src/lib/colormap";
import { betaDirection, DOWN_BETA, fitRect, inDownwardBand, toCanvas } from "../../frontend/src/lib/geometry";

describe("colour maps", () => {
  test("inferno runs from black to pale yellow and clamps", () => {
    expect(inferno(0)).toEqual([0, 0, 4]);
    expect(inferno(1)).toEqual([252, 255, 164]);
    expect(inferno(-3)).toEqual(inferno(0));
    expect(inferno(7)).toEqual(inferno(1));
    expect(inferno(Number.NaN)).toEqual(inferno(0));
  });

  test("inferno's brightness increases monotonically", () => {
    let last = -1;
    for (let k = 0; k <= 100; k += 1) {
      const [r, g, b] = inferno(k / 100);
      const luma = 0.2126 * r + 0.7152 * g + 0.0722 * b;
      expect(luma).toBeGreaterThanOrEqual(last - 1e-9);
      last = luma;
    }
  });

  test("heatmap: zero is black, the largest count brightest, one RGBA pixel per cell", () => {
    const pixels = heatmapPixels(
      [
        [0, 1],
        [4, 2],
      ],
      2,
    );
    expect(pixels.length).toBe(16);
    expect([...pixels.slice(0, 4)]).toEqual([0, 0, 4, 255]);
    expect([...pixels.slice(8, 12)]).toEqual([252, 255, 164, 255]);
    const empty = heatmapPixels([[0, 0]], 2);
    expect([...empty.slice(0, 3)]).toEqual([0, 0, 4]);
  });

  test("phases have their own colours; other labels a stable one", () => {
    expect(labelColour("rotation")).toBe(PHASE_COLOURS.rotation);
    expect(labelColour("pull-out")).toBe(labelColour("pull-out"));
    expect(labelColour("pull-out")).not.toBe(labelColour("spin"));
  });
});

describe("geometry", () => {
  test("fit letterboxes and keeps the aspect ratio", () => {
    const fit = fitRect(480, 270, 960, 1000);
    expect(fit.scale).toBe(2);
    expect(fit.dx).toBe(0);
    expect(fit.dy).toBe((1000 - 540) / 2);
    expect(toCanvas(fit, 10, 20)).toEqual([20, fit.dy + 40]);
  });

  test("the downward band wraps around 360 and is centred on 270", () => {
    expect(DOWN_BETA).toBe(270);
    expect(inDownwardBand(270, 0)).toBe(true);
    expect(inDownwardBand(230, 40)).toBe(true);
    expect(inDownwardBand(229, 40)).toBe(false);
    expect(inDownwardBand(310, 40)).toBe(true);
    expect(inDownwardBand(311, 40)).toBe(false);
    expect(inDownwardBand(360, 100)).toBe(true);
    expect(inDownwardBand(10, 100)).toBe(true);
  });

  test("beta 270 points down the screen, 180 right", () => {
    const [dx, dy] = betaDirection(270);
    expect(dx).toBeCloseTo(0, 9);
    expect(dy).toBeCloseTo(1, 9);
    expect(betaDirection(180)[0]).toBeCloseTo(1, 9);
  });
});
