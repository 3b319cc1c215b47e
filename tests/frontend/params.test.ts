import { describe, expect, it } from "vitest";
import { changedIn, groupBySteps } from "../../frontend/src/lib/params";

const field = (name: string, step: string) => ({ name, step });

describe("parameters by step", () => {
  const fields = [
    field("process_width", "Processing size"),
    field("contrast", "Step 1"),
    field("detector", "Step 1"),
    field("k_sigma", "Step 2"),
    field("t_r", "Step 6"),
    field("dead_r", "Step 6"),
  ];

  it("groups consecutive fields of a step, in the server's order", () => {
    const groups = groupBySteps(fields);
    expect(groups.map((g) => g.step)).toEqual(["Processing size", "Step 1", "Step 2", "Step 6"]);
    expect(groups[1]?.fields.map((f) => f.name)).toEqual(["contrast", "detector"]);
    expect(groupBySteps([]).length).toBe(0);
  });

  it("never merges a step that comes back later (the server's order stands)", () => {
    const groups = groupBySteps([field("a", "X"), field("b", "Y"), field("c", "X")]);
    expect(groups.map((g) => g.fields.length)).toEqual([1, 1, 1]);
  });

  it("counts the edits inside a group", () => {
    const [, step1] = groupBySteps(fields);
    expect(step1 && changedIn(step1, { detector: "sift", t_r: 0.2 })).toBe(1);
  });
});
