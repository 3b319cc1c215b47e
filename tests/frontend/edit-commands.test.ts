import { describe, expect, test } from "vitest";
import { editCommand, isEditAction, NO_BOUNDARY, NO_TIER } from "../../frontend/src/lib/edit-commands";
import { actionFor } from "../../frontend/src/lib/keys";
import type { Seg } from "../../frontend/src/lib/segments";

const s = (start_frame: number, end_frame: number, label: string): Seg => ({ start_frame, end_frame, label });
const PHASES = ["rotation", "diving", "recovery"];
const tier = [s(0, 90, "rotation"), s(90, 150, "diving")];
const state = { present: tier, frame: 120, total: 300, vocabulary: PHASES, selected: null as number | null };
const key = (k: string, mods: Partial<{ shiftKey: boolean; altKey: boolean }> = {}) => {
  const action = actionFor({ key: k, shiftKey: false, ctrlKey: false, metaKey: false, altKey: false, ...mods });
  if (action === null || !isEditAction(action)) throw new Error(`${k} is not an edit key`);
  return action;
};

describe("annotation keys on the edited tier", () => {
  test("without a tier being edited, every edit key says how to get one", () => {
    for (const k of ["1", "0", "Enter", "Delete"]) expect(editCommand(key(k), { ...state, vocabulary: null })).toEqual({ message: NO_TIER });
  });

  test("3 sets recovery from the playhead on; a digit past the vocabulary lists it", () => {
    expect(editCommand(key("3"), state).segments).toEqual([s(0, 90, "rotation"), s(90, 120, "diving"), s(120, 150, "recovery")]);
    expect(editCommand(key("4"), state)).toEqual({ message: "The tier's labels are 1 rotation, 2 diving, 3 recovery." });
    expect(editCommand(key("2"), { ...state, vocabulary: ["spin", "dive"] }).segments?.[2]).toEqual(s(120, 150, "dive"));
  });

  test("0, Enter and Delete act at the playhead", () => {
    expect(editCommand(key("0"), state).segments).toEqual([tier[0], s(90, 120, "diving")]);
    expect(editCommand(key("Enter"), state).segments).toHaveLength(3);
    expect(editCommand(key("Delete"), state).segments).toEqual([s(0, 150, "rotation")]);
  });

  test("nudge moves the selected boundary, else the one under the playhead, and the playhead follows", () => {
    const right = key("ArrowRight", { altKey: true, shiftKey: true });
    expect(editCommand(right, { ...state, selected: 90 })).toEqual({
      segments: [s(0, 91, "rotation"), s(91, 150, "diving")],
      selected: 91,
      seek: 91,
    });
    expect(editCommand(right, { ...state, frame: 90 }).selected).toBe(91);
    expect(editCommand(right, state)).toEqual({ message: NO_BOUNDARY });
    expect(editCommand(right, { ...state, selected: 77 })).toEqual({ message: NO_BOUNDARY }); // not a boundary any more
    const end = editCommand(right, { ...state, selected: 150, total: 150 });
    expect(end.selected).toBe(150); // the video's end stops it
    expect(end.seek).toBe(149); // the playhead stays on a frame
  });
});
