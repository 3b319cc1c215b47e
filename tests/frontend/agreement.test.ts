import { describe, expect, it } from "vitest";
import { defaultMethod, defaultTruth, holdsPhases, parseRemembered, phaseTiers } from "../../frontend/src/lib/agreement";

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

  it("falls back to the reference tier when none is named 'human expert'", () => {
    const reference = { ...tier(7, "Ann's labels", "expert"), reference: true };
    expect(defaultTruth([ux, reference, method], null)).toBe(7);
    expect(defaultTruth([ux, reference, human], null)).toBe(3); // 'human expert' first
    expect(defaultTruth([{ ...reference, segments: [] }, ux], null)).toBe(2); // no phases: not offered
  });

  it("keeps a remembered choice while it still holds phases", () => {
    expect(defaultTruth([ux, human], 2)).toBe(2);
    expect(defaultTruth([transcription, human], 1)).toBe(3); // not a phase tier: back to the default
    expect(defaultTruth([human], 99)).toBe(3); // deleted
    expect(parseRemembered("12")).toBe(12);
    expect(parseRemembered(null)).toBeNull();
    expect(parseRemembered("12abc")).toBeNull();
  });

  it("scores this analysis's vision tier, not the gyroscope's it made beside it", () => {
    // The server lists an analysis's tiers by name: 'gyroscope #7' before 'our method #7'.
    const gyro = { ...tier(7, "gyroscope #7", "method"), analysis_id: 7 };
    const ours = { ...tier(8, "our method #7", "method"), analysis_id: 7 };
    const older = { ...tier(9, "our method #3", "method"), analysis_id: 3 };
    expect(defaultMethod([human, older, gyro, ours], 7)).toBe(8);
    expect(defaultMethod([human, older, gyro], 7)).toBe(7); // its only tier with phases
    expect(defaultMethod([human, older], 7)).toBe(9); // none of its own: the first method tier
    expect(defaultMethod([human, { ...ours, segments: [] }], 7)).toBeNull(); // nothing to score
  });
});
