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
  | { kind: "help" }
  | { kind: "close" };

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
  ["← / →", "one frame back / forward"],
  ["Shift + ← / →", "one second back / forward"],
  ["[ / ]", "previous / next phase boundary (any lane)"],
  ["+ / −", "zoom the timeline in / out (or the mouse wheel)"],
  ["Home / End", "first / last frame"],
  ["?", "this help"],
  ["Esc", "close help or panels"],
];

/** The action for a key press, or null when the key is not the review page's. */
export function actionFor(press: KeyPress): Action | null {
  if (press.ctrlKey || press.metaKey || press.altKey) return null;
  switch (press.key) {
    case " ":
      return { kind: "togglePlay" };
    case "ArrowLeft":
      return press.shiftKey ? { kind: "stepSeconds", seconds: -1 } : { kind: "step", frames: -1 };
    case "ArrowRight":
      return press.shiftKey ? { kind: "stepSeconds", seconds: 1 } : { kind: "step", frames: 1 };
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
