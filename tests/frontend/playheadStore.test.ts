import { describe, expect, it } from "vitest";
import { initialPlayhead } from "../../frontend/src/lib/playhead";
import { PlayheadStore } from "../../frontend/src/lib/playheadStore";

const loaded = (total: number, frame = 0): PlayheadStore => {
  const store = new PlayheadStore(initialPlayhead(frame));
  store.dispatch({ kind: "loaded", total });
  return store;
};

describe("PlayheadStore", () => {
  it("tells the view's subscribers of a zoom, and not of a step inside the window", () => {
    const store = loaded(1000, 500);
    store.dispatch({ kind: "zoom", factor: 4, total: 1000 });
    const before = store.view.get();
    let moved = 0;
    let changed = 0;
    store.view.subscribe(() => moved++);
    store.subscribe(() => changed++);
    store.dispatch({ kind: "seek", target: 501, total: 1000, user: true });
    expect(store.get().frame).toBe(501);
    expect(store.view.get()).toBe(before); // the same object: nothing to redraw
    expect([moved, changed]).toEqual([0, 1]);
    store.dispatch({ kind: "zoom", factor: 2, total: 1000 });
    expect(moved).toBe(1);
    expect(store.view.get().end - store.view.get().start).toBeCloseTo(125);
  });

  it("moves the window with a seek outside it, and says so", () => {
    const store = loaded(1000, 0);
    store.dispatch({ kind: "view", view: { start: 0, end: 100 } });
    let moved = 0;
    store.view.subscribe(() => moved++);
    store.dispatch({ kind: "seek", target: 800, total: 1000, user: true });
    const view = store.view.get();
    expect(moved).toBe(1);
    expect(view.start).toBeLessThanOrEqual(800);
    expect(view.end).toBeGreaterThan(800);
  });

  it("keeps the view's object when a view of equal value is set, and stops calling after unsubscribe", () => {
    const store = loaded(100);
    const before = store.view.get();
    let moved = 0;
    const off = store.view.subscribe(() => moved++);
    store.dispatch({ kind: "view", view: { ...before } });
    expect(store.view.get()).toBe(before);
    expect(moved).toBe(0);
    store.dispatch({ kind: "view", view: { start: 10, end: 20 } });
    off();
    store.dispatch({ kind: "view", view: { start: 30, end: 40 } });
    expect(moved).toBe(1);
  });
});
