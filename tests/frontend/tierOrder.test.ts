import { describe, expect, it } from "vitest";
import { moveTier, orderTiers, parseOrder } from "../../frontend/src/lib/tierOrder";

const t = (id: number, kind: string) => ({ id, kind });

describe("lane order", () => {
  // As the server lists them: expert tiers by name, then the method's.
  const served = [t(3, "expert"), t(1, "expert"), t(2, "expert"), t(10, "method"), t(11, "method")];

  it("puts the method's tiers first, then the experts in the chosen order", () => {
    expect(orderTiers(served, []).map((x) => x.id)).toEqual([10, 11, 3, 1, 2]);
    expect(orderTiers(served, [2, 3, 1]).map((x) => x.id)).toEqual([10, 11, 2, 3, 1]);
  });

  it("appends tiers the order does not name, in the server's order, and forgets deleted ones", () => {
    expect(orderTiers(served, [2, 99]).map((x) => x.id)).toEqual([10, 11, 2, 3, 1]);
    expect(orderTiers([t(5, "expert"), t(2, "expert")], [2, 3, 1]).map((x) => x.id)).toEqual([2, 5]);
  });

  it("moves a tier among the experts, clamped at either end", () => {
    const ordered = orderTiers(served, []);
    expect(moveTier(ordered, 2, -1)).toEqual([3, 2, 1]);
    expect(moveTier(ordered, 3, -1)).toEqual([3, 1, 2]);
    expect(moveTier(ordered, 3, 5)).toEqual([1, 2, 3]);
    expect(moveTier(ordered, 10, 1)).toEqual([3, 1, 2]); // a method tier does not move
  });

  it("reads a stored order, and anything else as none", () => {
    expect(parseOrder("[4, 2]")).toEqual([4, 2]);
    expect(parseOrder(null)).toEqual([]);
    expect(parseOrder("{not json")).toEqual([]);
    expect(parseOrder('[1, "x", 2.5, 3]')).toEqual([1, 3]);
  });
});
