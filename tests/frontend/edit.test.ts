import fc from "fast-check";
import { describe, expect, test } from "vitest";
import { boundariesOf, boundaryRange, clearFrom, isValidTier, mergeAt, moveBoundary, sameSegments, setFrom, splitAt } from "../../frontend/src/lib/edit";
import type { Seg } from "../../frontend/src/lib/segments";
import { toggled } from "../../frontend/src/lib/sets";
import { push, redo, start, UNDO_LIMIT, undo } from "../../frontend/src/lib/undo";

const PHASES = ["rotation", "diving", "recovery"] as const;
const s = (start_frame: number, end_frame: number, label: string): Seg => ({ start_frame, end_frame, label });

/** Per-frame labels, the slow and obvious way: the model every operation is checked against. */
function frames(segments: readonly Seg[], total: number): (string | null)[] {
  const out: (string | null)[] = new Array(total).fill(null);
  for (const x of segments) for (let f = x.start_frame; f < x.end_frame; f += 1) out[f] = x.label;
  return out;
}

function internalGaps(segments: readonly Seg[]): number {
  let gaps = 0;
  for (let i = 1; i < segments.length; i += 1) if ((segments[i - 1] as Seg).end_frame < (segments[i] as Seg).start_frame) gaps += 1;
  return gaps;
}

function noTouchingTwins(segments: readonly Seg[]): boolean {
  return segments.every((x, i) => {
    const prev = segments[i - 1];
    return !prev || prev.end_frame < x.start_frame || prev.label !== x.label;
  });
}

/** A tier as experts leave them: sorted runs, some gaps, touching neighbours of different phases. */
const tierArb = fc.integer({ min: 1, max: 240 }).chain((total) =>
  fc
    .tuple(
      fc.uniqueArray(fc.integer({ min: 0, max: total }), { minLength: 2, maxLength: 12 }),
      fc.array(fc.tuple(fc.boolean(), fc.constantFrom(...PHASES)), { minLength: 12, maxLength: 12 }),
    )
    .map(([cuts, choices]) => {
      const points = [...cuts].sort((a, b) => a - b);
      const segments: Seg[] = [];
      for (let i = 0; i + 1 < points.length; i += 1) {
        const [gap, phase] = choices[i] as [boolean, string];
        if (gap && i % 3 === 2) continue;
        const prev = segments[segments.length - 1];
        const label = prev && prev.end_frame === points[i] && prev.label === phase ? PHASES[(PHASES.indexOf(phase as never) + 1) % 3] : phase;
        segments.push(s(points[i] as number, points[i + 1] as number, label as string));
      }
      return { total, segments };
    }),
);

const frameIn = (total: number) => fc.integer({ min: 0, max: total - 1 });

function checkShape(after: readonly Seg[], total: number): void {
  expect(isValidTier(after, total)).toBe(true);
  expect(noTouchingTwins(after)).toBe(true);
}

describe("segment editing", () => {
  test("keys 1-3 label from the playhead on: split, relabel, fill a gap", () => {
    const tier = [s(0, 100, "rotation"), s(100, 200, "diving")];
    expect(setFrom(tier, 60, "diving", 300)).toEqual([s(0, 60, "rotation"), s(60, 200, "diving")]);
    expect(setFrom(tier, 150, "recovery", 300)).toEqual([s(0, 100, "rotation"), s(100, 150, "diving"), s(150, 200, "recovery")]);
    expect(setFrom(tier, 100, "rotation", 300)).toEqual([s(0, 200, "rotation")]);
    expect(setFrom(tier, 250, "recovery", 300)).toEqual([...tier, s(250, 300, "recovery")]);
    expect(setFrom([], 0, "rotation", 300)).toEqual([s(0, 300, "rotation")]);
    expect(setFrom(tier, 30, "rotation", 300)).toEqual(tier);
    expect(setFrom(tier, 300, "rotation", 300)).toEqual(tier); // past the end: nothing
  });

  test("Enter splits, 0 ends the run, Delete merges into the neighbour", () => {
    const tier = [s(0, 100, "rotation"), s(100, 200, "diving"), s(250, 300, "recovery")];
    expect(splitAt(tier, 40)).toEqual([s(0, 40, "rotation"), s(40, 100, "rotation"), ...tier.slice(1)]);
    expect(splitAt(tier, 100)).toEqual(tier);
    expect(clearFrom(tier, 150)).toEqual([tier[0], s(100, 150, "diving"), tier[2]]);
    expect(clearFrom(tier, 100)).toEqual([tier[0], tier[2]]);
    expect(mergeAt(tier, 120)).toEqual([s(0, 200, "rotation"), tier[2]]);
    expect(mergeAt(tier, 10)).toEqual([s(0, 200, "diving"), tier[2]]);
    expect(mergeAt(tier, 260)).toEqual(tier.slice(0, 2)); // no touching neighbour: removed
    expect(mergeAt(tier, 220)).toEqual(tier); // a gap: nothing
  });

  test("moving a boundary drags both neighbours and stops short of emptying one", () => {
    const tier = [s(0, 100, "rotation"), s(100, 200, "diving"), s(250, 300, "recovery")];
    expect(moveBoundary(tier, 100, 130, 400)).toEqual({ segments: [s(0, 130, "rotation"), s(130, 200, "diving"), tier[2]], at: 130 });
    expect(moveBoundary(tier, 100, 500, 400).at).toBe(199);
    expect(moveBoundary(tier, 100, -5, 400).at).toBe(1);
    expect(moveBoundary(tier, 200, 260, 400).at).toBe(250); // an outer edge stops at the next segment
    expect(moveBoundary(tier, 250, 180, 400).at).toBe(200);
    expect(moveBoundary(tier, 300, 900, 400).at).toBe(400);
    expect(moveBoundary(tier, 150, 160, 400)).toEqual({ segments: tier, at: 150 }); // not a boundary
    expect(boundaryRange(tier, 0, 400)).toEqual([0, 99]);
    expect(boundariesOf(tier)).toEqual([0, 100, 200, 250, 300]);
  });

  test("property: labelling from a frame changes exactly the frames the model says", () => {
    fc.assert(
      fc.property(tierArb.chain((t) => fc.tuple(fc.constant(t), frameIn(t.total), fc.constantFrom(...PHASES))), ([{ total, segments }, frame, label]) => {
        const after = setFrom(segments, frame, label, total);
        const model = frames(segments, total);
        const i = segments.findIndex((x) => x.start_frame <= frame && frame < x.end_frame);
        const end = i >= 0 ? (segments[i] as Seg).end_frame : (segments.find((x) => x.start_frame > frame)?.start_frame ?? total);
        for (let f = frame; f < end; f += 1) model[f] = label;
        expect(frames(after, total)).toEqual(model);
        checkShape(after, total);
      }),
      { numRuns: 400 },
    );
  });

  test("property: split keeps every frame's label and adds one boundary at most", () => {
    fc.assert(
      fc.property(tierArb.chain((t) => fc.tuple(fc.constant(t), frameIn(t.total))), ([{ total, segments }, frame]) => {
        const after = splitAt(segments, frame);
        expect(frames(after, total)).toEqual(frames(segments, total));
        expect(after.length - segments.length).toBeLessThanOrEqual(1);
        expect(isValidTier(after, total)).toBe(true);
        expect(internalGaps(after)).toBe(internalGaps(segments));
      }),
      { numRuns: 300 },
    );
  });

  test("property: moving a boundary changes only the frames it swept, by the side that grew", () => {
    const arb = tierArb.filter((t) => t.segments.length > 0).chain((t) =>
      fc.tuple(fc.constant(t), fc.constantFrom(...boundariesOf(t.segments)), fc.integer({ min: -20, max: t.total + 20 })),
    );
    fc.assert(
      fc.property(arb, ([{ total, segments }, boundary, to]) => {
        const { segments: after, at } = moveBoundary(segments, boundary, to, total);
        const range = boundaryRange(segments, boundary, total) as [number, number];
        expect(at).toBe(Math.min(Math.max(to, range[0]), range[1]));
        const model = frames(segments, total);
        const left = segments.find((x) => x.end_frame === boundary)?.label ?? null;
        const right = segments.find((x) => x.start_frame === boundary)?.label ?? null;
        for (let f = Math.min(boundary, at); f < Math.max(boundary, at); f += 1) model[f] = at > boundary ? left : right;
        expect(frames(after, total)).toEqual(model);
        checkShape(after, total);
        expect(after.length).toBeLessThanOrEqual(segments.length);
        expect(internalGaps(after)).toBeLessThanOrEqual(internalGaps(segments)); // a drag never opens a gap
      }),
      { numRuns: 400 },
    );
  });

  test("property: merge gives the segment's frames to the touching neighbour, or clears them", () => {
    fc.assert(
      fc.property(tierArb.chain((t) => fc.tuple(fc.constant(t), frameIn(t.total))), ([{ total, segments }, frame]) => {
        const after = mergeAt(segments, frame);
        const model = frames(segments, total);
        const i = segments.findIndex((x) => x.start_frame <= frame && frame < x.end_frame);
        if (i >= 0) {
          const cur = segments[i] as Seg;
          const left = segments[i - 1];
          const right = segments[i + 1];
          const to = left && left.end_frame === cur.start_frame ? left.label : right && right.start_frame === cur.end_frame ? right.label : null;
          for (let f = cur.start_frame; f < cur.end_frame; f += 1) model[f] = to;
        }
        expect(frames(after, total)).toEqual(model);
        checkShape(after, total);
      }),
      { numRuns: 400 },
    );
  });

  test("property: any sequence of edits keeps the tier valid, in order, without empty segments", () => {
    const op = fc.oneof(
      fc.record({ kind: fc.constant("set" as const), at: fc.double({ min: 0, max: 1, noNaN: true }), label: fc.constantFrom(...PHASES) }),
      fc.record({ kind: fc.constant("split" as const), at: fc.double({ min: 0, max: 1, noNaN: true }) }),
      fc.record({ kind: fc.constant("merge" as const), at: fc.double({ min: 0, max: 1, noNaN: true }) }),
      fc.record({ kind: fc.constant("clear" as const), at: fc.double({ min: 0, max: 1, noNaN: true }) }),
      fc.record({ kind: fc.constant("move" as const), at: fc.double({ min: 0, max: 1, noNaN: true }), by: fc.integer({ min: -30, max: 30 }) }),
    );
    fc.assert(
      fc.property(tierArb, fc.array(op, { maxLength: 40 }), ({ total, segments }, ops) => {
        let tier: readonly Seg[] = segments;
        for (const o of ops) {
          const frame = Math.min(Math.floor(o.at * total), total - 1);
          if (o.kind === "set") tier = setFrom(tier, frame, o.label, total);
          else if (o.kind === "split") tier = splitAt(tier, frame);
          else if (o.kind === "merge") tier = mergeAt(tier, frame);
          else if (o.kind === "clear") tier = clearFrom(tier, frame);
          else {
            const bs = boundariesOf(tier);
            const b = bs[Math.min(Math.floor(o.at * bs.length), bs.length - 1)];
            if (b !== undefined) tier = moveBoundary(tier, b, b + o.by, total).segments;
          }
          expect(isValidTier(tier, total)).toBe(true);
        }
      }),
      { numRuns: 200 },
    );
  });

  test("operations never change their input (undo keeps old states as they were)", () => {
    const tier = Object.freeze([s(0, 100, "rotation"), s(100, 200, "diving")].map((x) => Object.freeze(x)));
    const copy = JSON.stringify(tier);
    setFrom(tier, 50, "recovery", 300);
    splitAt(tier, 50);
    mergeAt(tier, 150);
    clearFrom(tier, 50);
    moveBoundary(tier, 100, 120, 300);
    expect(JSON.stringify(tier)).toBe(copy);
    expect(sameSegments(tier, JSON.parse(copy) as Seg[])).toBe(true);
    expect(sameSegments(tier, tier.slice(1))).toBe(false);
  });
});

describe("undo", () => {
  test("undo and redo walk the states; an edit drops the redo branch", () => {
    let stack = push(push(start("a"), "b"), "c");
    stack = undo(stack);
    expect(stack.present).toBe("b");
    stack = undo(undo(stack));
    expect(stack.present).toBe("a"); // nothing before the first state
    stack = redo(stack);
    expect(stack.present).toBe("b");
    stack = push(stack, "d");
    expect(redo(stack).present).toBe("d");
    expect(stack.past).toEqual(["a", "b"]);
  });

  test("history is bounded", () => {
    let stack = start(0);
    for (let i = 1; i <= UNDO_LIMIT + 50; i += 1) stack = push(stack, i);
    expect(stack.past.length).toBe(UNDO_LIMIT);
  });
});

describe("sets in state", () => {
  test("toggled adds, removes, and never changes the set it was given", () => {
    const chosen = new Set(["a"]);
    expect([...toggled(chosen, "b")]).toEqual(["a", "b"]);
    expect([...toggled(chosen, "a")]).toEqual([]);
    expect([...chosen]).toEqual(["a"]);
  });
});
