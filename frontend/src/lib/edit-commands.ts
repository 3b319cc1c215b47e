// What the annotation keys do to the edited tier: a key's action and the editing state in, the
// outcome out (new segments, the boundary selected, where the playhead goes, or a message).
// Pure, so the keyboard's behaviour is tested without a page.
import { boundariesOf, clearFrom, mergeAt, moveBoundary, setFrom, splitAt } from "./edit";
import type { Action } from "./keys";
import type { Seg } from "./segments";

export type EditAction = Extract<Action, { kind: "label" | "clear" | "split" | "merge" | "nudge" }>;

export interface EditState {
  readonly present: readonly Seg[];
  readonly frame: number;
  readonly total: number;
  /** The edited tier's labels, or null when no tier is being edited. */
  readonly vocabulary: readonly string[] | null;
  readonly selected: number | null;
}

export interface EditOutcome {
  readonly segments?: Seg[];
  readonly selected?: number | null;
  readonly seek?: number;
  readonly message?: string;
}

export const NO_TIER = "No tier is being edited: press e to edit an expert tier, or n to create one.";
/** `e` with no expert tier but the locked reference. */
export const LOCKED_ONLY = "The only expert tier is the reference, locked against edits: unmark it under Tiers, or press n for a new tier.";
export const NO_BOUNDARY = "Select a boundary first: [ or ] to jump to one, or click it on the edited lane.";

export function isEditAction(action: Action): action is EditAction {
  return ["label", "clear", "split", "merge", "nudge"].includes(action.kind);
}

export function editCommand(action: EditAction, state: EditState): EditOutcome {
  const { present, frame, total, vocabulary, selected } = state;
  if (vocabulary === null) return { message: NO_TIER };
  switch (action.kind) {
    case "label": {
      const label = vocabulary[action.index];
      if (label === undefined) return { message: `The tier's labels are ${vocabulary.map((v, i) => `${i + 1} ${v}`).join(", ")}.` };
      return { segments: setFrom(present, frame, label, total) };
    }
    case "clear":
      return { segments: clearFrom(present, frame) };
    case "split":
      return { segments: splitAt(present, frame) };
    case "merge":
      return { segments: mergeAt(present, frame) };
    case "nudge": {
      // The selected boundary, else the one under the playhead; the playhead follows it.
      const own = boundariesOf(present);
      const boundary = selected !== null && own.includes(selected) ? selected : own.includes(frame) ? frame : null;
      if (boundary === null) return { message: NO_BOUNDARY };
      const moved = moveBoundary(present, boundary, boundary + action.frames, total);
      return { segments: moved.segments, selected: moved.at, seek: Math.min(moved.at, total - 1) };
    }
  }
}
