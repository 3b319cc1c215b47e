import fc from "fast-check";
import { describe, expect, it } from "vitest";
import { spreadLabels } from "../../frontend/src/lib/labels";

describe("spreadLabels", () => {
  it("leaves labels far apart where their lines are", () => {
    expect(spreadLabels([10, 50, 90], 12, 0, 100)).toEqual([10, 50, 90]);
  });

  it("moves close labels apart, keeping their order, inside the chart", () => {
    const out = spreadLabels([95, 96, 97], 12, 0, 100);
    expect(out).toEqual([76, 88, 100]);
  });

  it("never overlaps two labels when there is room for all, and keeps their order", () => {
    fc.assert(
      fc.property(fc.array(fc.double({ min: 0, max: 200, noNaN: true }), { maxLength: 8 }), (ys) => {
        const out = spreadLabels(ys, 12, 0, 200);
        const byLine = ys.map((y, i) => [y, out[i] as number, i] as const).sort((a, b) => a[0] - b[0] || a[2] - b[2]);
        for (let k = 1; k < byLine.length; k += 1) {
          const [, prev] = byLine[k - 1] as readonly [number, number, number];
          const [, here] = byLine[k] as readonly [number, number, number];
          if (here - prev < 12 - 1e-9) return false;
        }
        return out.every((y) => y >= 0 - 1e-9 && y <= 200 + 1e-9);
      }),
    );
  });
});
