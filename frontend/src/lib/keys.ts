// The review page's keyboard map: a key press in, an action out. Pure, so it is tested and the
// help overlay is generated from the same table.

/** What a key press asks for. */
export type Action =
  | { kind: "togglePlay" }
  | { kind: "step"; frames: number }
  | { kind: "stepSeconds"; seconds: number }
  | { kind: "boundary"; direction: -1 | 1 }
  | { kind: "zoom"; factor: number }
  | { kind: "home" }
  | { kind: "end" }
  | { kind: "episode"; direction: -1 | 1 }
  | { kind: "zoomEpisode" }
  | { kind: "help" }
  | { kind: "close" }
  // Annotating the tier being edited:
  | { kind: "label"; index: number }
  | { kind: "clear" }
  | { kind: "split" }
  | { kind: "merge" }
  | { kind: "nudge"; frames: -1 | 1 }
  | { kind: "undo" }
  | { kind: "redo" }
  | { kind: "cycleTier" }
  | { kind: "newTier" }
  | { kind: "history" }
  | { kind: "importEaf" }
  | { kind: "exportTiers" }
  | { kind: "view3d" }
  | { kind: "comment" };

/** The parts of a KeyboardEvent the map reads. */
export interface KeyPress {
  readonly key: string;
  readonly shiftKey: boolean;
  readonly ctrlKey: boolean;
  readonly metaKey: boolean;
  readonly altKey: boolean;
}

/** The help overlay's rows: keys as shown, and what they do. */
export const KEY_HELP: readonly (readonly [string, string])[] = [
  ["Space", "play / pause"],
  ["← / → (or D / F)", "one frame back / forward"],
  ["Shift + ← / → (or D / F)", "one second back / forward"],
  ["[ / ]", "previous / next phase boundary (any lane)"],
  ["+ / −", "zoom the timeline in / out (or the mouse wheel)"],
  ["Home / End", "first / last frame"],
  [", / .", "previous / next spin of the flight"],
  ["z", "zoom the timeline to the spin at the playhead (again: the whole flight)"],
  ["v", "open / close the 3D view (synced to the playhead both ways)"],
  ["c", "comment at the playhead (Enter saves, Esc cancels)"],
  ["?", "this help"],
  ["Esc", "close help and dialogs, else the 3D view"],
];

/** The help overlay's rows for annotating (they act on the tier being edited). */
export const EDIT_KEY_HELP: readonly (readonly [string, string])[] = [
  ["e", "edit the next expert tier in lane order (cycles, past the locked reference; the edited lane is outlined)"],
  ["n", "new tier: empty, or a copy of the method's or another expert's"],
  ["1 / 2 / 3", "rotation / diving / recovery from the playhead on (the tier's own labels 1–9)"],
  ["0", "unlabelled from the playhead to the end of its segment (the spin ends here)"],
  ["Enter", "split the segment at the playhead"],
  ["Delete", "merge the segment at the playhead into its neighbour"],
  ["[ / ]", "also select the boundary landed on"],
  ["Alt + Shift + ← / →", "nudge the selected boundary one frame (both neighbours follow)"],
  ["Ctrl + Z", "undo (⌘ Z)"],
  ["Ctrl + Shift + Z / Ctrl + Y", "redo"],
  ["h", "the tier's history: browse and restore any version"],
  ["i", "import an ELAN .eaf (or drop it on the page)"],
  ["x", "export: .eaf with chosen tiers, or a tier as CSV / JSON"],
];

/** The action for a key press, or null when the key is not the review page's. */
export function actionFor(press: KeyPress): Action | null {
  const key = press.key.length === 1 ? press.key.toLowerCase() : press.key;
  if (press.ctrlKey || press.metaKey) {
    if (press.altKey) return null;
    if (key === "z") return press.shiftKey ? { kind: "redo" } : { kind: "undo" };
    if (key === "y" && press.ctrlKey) return { kind: "redo" };
    return null;
  }
  if (press.altKey) {
    if (press.shiftKey && press.key === "ArrowLeft") return { kind: "nudge", frames: -1 };
    if (press.shiftKey && press.key === "ArrowRight") return { kind: "nudge", frames: 1 };
    return null;
  }
  if (/^[1-9]$/.test(press.key)) return { kind: "label", index: Number(press.key) - 1 };
  switch (key) {
    case "0":
      return { kind: "clear" };
    case "Enter":
      return { kind: "split" };
    case "Delete":
    case "Backspace":
      return { kind: "merge" };
    case "e":
      return { kind: "cycleTier" };
    case "n":
      return { kind: "newTier" };
    case "h":
      return { kind: "history" };
    case "i":
      return { kind: "importEaf" };
    case "x":
      return { kind: "exportTiers" };
    case "v":
      return { kind: "view3d" };
    case "c":
      return { kind: "comment" };
    case "z":
      return { kind: "zoomEpisode" };
    // As in CVAT: d and f step back and forward (with Shift, a second).
    case "d":
      return press.shiftKey ? { kind: "stepSeconds", seconds: -1 } : { kind: "step", frames: -1 };
    case "f":
      return press.shiftKey ? { kind: "stepSeconds", seconds: 1 } : { kind: "step", frames: 1 };
  }
  switch (press.key) {
    case " ":
      return { kind: "togglePlay" };
    case "ArrowLeft":
      return press.shiftKey ? { kind: "stepSeconds", seconds: -1 } : { kind: "step", frames: -1 };
    case "ArrowRight":
      return press.shiftKey ? { kind: "stepSeconds", seconds: 1 } : { kind: "step", frames: 1 };
    case ",":
      return { kind: "episode", direction: -1 };
    case ".":
      return { kind: "episode", direction: 1 };
    case "[":
      return { kind: "boundary", direction: -1 };
    case "]":
      return { kind: "boundary", direction: 1 };
    case "+":
    case "=":
      return { kind: "zoom", factor: 1.5 };
    case "-":
    case "_":
      return { kind: "zoom", factor: 1 / 1.5 };
    case "Home":
      return { kind: "home" };
    case "End":
      return { kind: "end" };
    case "?":
      return { kind: "help" };
    case "Escape":
      return { kind: "close" };
    default:
      return null;
  }
}
