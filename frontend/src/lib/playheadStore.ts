// The playhead's state held outside React, so the parts that change 60 times a second (the
// timeline's view while a wheel zooms) reach the canvases that draw them without re-rendering
// the page: React subscribes to the slices it shows (the frame, playback), the timeline and
// the curves to the view. The rules stay in the pure reducer (lib/playhead).
import { type Playhead, type PlayheadAction, playheadReducer } from "./playhead";
import type { View } from "./timeline-math";

/** A value that changes, and says when: what a canvas subscribes to. */
export interface Source<T> {
  get(): T;
  /** Calls `listener` after each change; returns the unsubscribe. */
  subscribe(listener: () => void): () => void;
}

export class PlayheadStore implements Source<Playhead> {
  private state: Playhead;
  private readonly listeners = new Set<() => void>();
  /** The view alone, for subscribers that draw it (notified only when it moves). */
  readonly view: Source<View>;
  private readonly viewListeners = new Set<() => void>();

  constructor(initial: Playhead) {
    this.state = initial;
    this.view = {
      get: () => this.state.view,
      subscribe: (listener) => add(this.viewListeners, listener),
    };
  }

  get = (): Playhead => this.state;

  subscribe = (listener: () => void): (() => void) => add(this.listeners, listener);

  dispatch = (action: PlayheadAction): void => {
    const before = this.state;
    const next = playheadReducer(before, action);
    if (next === before) return;
    this.state = sameView(next.view, before.view) ? { ...next, view: before.view } : next;
    if (this.state.view !== before.view) for (const listener of [...this.viewListeners]) listener();
    for (const listener of [...this.listeners]) listener();
  };
}

function add(set: Set<() => void>, listener: () => void): () => void {
  set.add(listener);
  return () => set.delete(listener);
}

/** Views equal in value (a seek that did not move the window keeps the same object). */
export function sameView(a: View, b: View): boolean {
  return a.start === b.start && a.end === b.end;
}
