// The review page's playhead as state and actions: which frame is shown, which way the last
// step went, the timeline's window and whether it plays. Pure: the page dispatches, the
// reducer answers, and every rule (clamping, following, a user's seek stopping playback)
// lives here and is tested without a browser.
import { follow, fullView, type View, zoom } from "./timeline-math";

export interface Playhead {
  /** The frame on screen (0-based, inside the video). */
  readonly frame: number;
  /** Which way the last move went (the frame store reads ahead that way). */
  readonly direction: 1 | -1;
  /** The timeline's and the curves' window, in frames. */
  readonly view: View;
  readonly playing: boolean;
}

export type PlayheadAction =
  /** Go to a frame: a user's seek stops playback, playback's own steps do not. */
  | { readonly kind: "seek"; readonly target: number; readonly total: number; readonly user: boolean }
  /** The video is known: its length bounds the frame and the window shows all of it. */
  | { readonly kind: "loaded"; readonly total: number }
  | { readonly kind: "view"; readonly view: View }
  /** Zoom about the playhead (factor > 1 zooms in). */
  | { readonly kind: "zoom"; readonly factor: number; readonly total: number }
  | { readonly kind: "play"; readonly playing: boolean | "toggle" };

export function initialPlayhead(frame: number | null): Playhead {
  return { frame: Math.max(frame ?? 0, 0), direction: 1, view: { start: 0, end: 1 }, playing: false };
}

/** The frame a seek lands on: rounded and kept inside the video. */
export function clampFrame(target: number, total: number): number {
  return Math.min(Math.max(Math.round(target), 0), Math.max(total - 1, 0));
}

export function playheadReducer(state: Playhead, action: PlayheadAction): Playhead {
  switch (action.kind) {
    case "seek": {
      const frame = clampFrame(action.target, action.total);
      const direction = frame === state.frame ? state.direction : frame > state.frame ? 1 : -1;
      const view = follow(state.view, frame, action.total);
      return { frame, direction, view, playing: action.user ? false : state.playing };
    }
    case "loaded":
      return { ...state, frame: clampFrame(state.frame, action.total), view: fullView(action.total) };
    case "view":
      return { ...state, view: action.view };
    case "zoom":
      return { ...state, view: zoom(state.view, action.factor, state.frame + 0.5, action.total) };
    case "play":
      return { ...state, playing: action.playing === "toggle" ? !state.playing : action.playing };
  }
}
