import { describe, expect, it } from "vitest";
import { defaultTruth, holdsPhases, parseRemembered, phaseTiers } from "../../frontend/src/lib/agreement";

const phases = [{ label: "rotation" }, { label: "diving" }, { label: "recovery" }];
const tier = (id: number, name: string, kind: string, segments = phases) => ({ id, name, kind, segments });

describe("agreement tiers", () => {
  const transcription = tier(1, "Transcription", "expert", [{ label: "hello" }]);
  const ux = tier(2, "UX expert", "expert");
  const human = tier(3, "human expert", "expert");
  const method = tier(4, "our method #1", "method");
  const empty = tier(5, "A new tier", "expert", []);

  it("offers only tiers with phase labels", () => {
    expect(phaseTiers([transcription, ux, human, method, empty]).map((t) => t.id)).toEqual([2, 3, 4]);
    expect(holdsPhases(tier(6, "mixed", "expert", [{ label: "note" }, { label: "diving" }]))).toBe(true);
  });

  it("defaults to 'human expert', whatever other tiers are called or were added", () => {
    // 'Transcription' and 'UX expert' sort before 'human expert': neither becomes the truth.
    expect(defaultTruth([transcription, ux, human, method], null)).toBe(3);
    expect(defaultTruth([human, ux], null)).toBe(3);
    expect(defaultTruth([transcription, ux, method], null)).toBe(2); // no 'human expert': the first with phases
    expect(defaultTruth([transcription, method, empty], null)).toBeNull(); // a method tier is never the default truth
  });

  it("keeps a remembered choice while it still holds phases", () => {
    expect(defaultTruth([ux, human], 2)).toBe(2);
    expect(defaultTruth([transcription, human], 1)).toBe(3); // not a phase tier: back to the default
    expect(defaultTruth([human], 99)).toBe(3); // deleted
    expect(parseRemembered("12")).toBe(12);
    expect(parseRemembered(null)).toBeNull();
    expect(parseRemembered("12abc")).toBeNull();
  });
});
