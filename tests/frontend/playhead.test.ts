import fc from "fast-check";
import { describe, expect, it } from "vitest";
import { clampFrame, initialPlayhead, type Playhead, playheadReducer } from "../../frontend/src/lib/playhead";
import { fullView } from "../../frontend/src/lib/timeline-math";

const loaded = (total: number, frame = 0): Playhead => playheadReducer(initialPlayhead(frame), { kind: "loaded", total });

describe("playheadReducer", () => {
  it("keeps an address's frame past the end inside the video once its length is known", () => {
    const s = loaded(100, 250);
    expect(s.frame).toBe(99);
    expect(s.view).toEqual(fullView(100));
  });

  it("steps back and forth with the direction of the last move", () => {
    let s = loaded(100, 10);
    s = playheadReducer(s, { kind: "seek", target: 12, total: 100, user: true });
    expect([s.frame, s.direction]).toEqual([12, 1]);
    s = playheadReducer(s, { kind: "seek", target: 11, total: 100, user: true });
    expect([s.frame, s.direction]).toEqual([11, -1]);
    s = playheadReducer(s, { kind: "seek", target: 11, total: 100, user: true });
    expect(s.direction).toBe(-1); // staying put keeps the last direction
  });

  it("stops playback on a user's seek, not on playback's own steps", () => {
    let s = playheadReducer(loaded(100), { kind: "play", playing: "toggle" });
    expect(s.playing).toBe(true);
    s = playheadReducer(s, { kind: "seek", target: 1, total: 100, user: false });
    expect(s.playing).toBe(true);
    s = playheadReducer(s, { kind: "seek", target: 50, total: 100, user: true });
    expect(s.playing).toBe(false);
  });

  it("zooms about the playhead, which stays in the window", () => {
    let s = playheadReducer(loaded(1000), { kind: "seek", target: 700, total: 1000, user: true });
    s = playheadReducer(s, { kind: "zoom", factor: 4, total: 1000 });
    expect(s.view.end - s.view.start).toBeCloseTo(250);
    expect(s.view.start).toBeLessThanOrEqual(700);
    expect(s.view.end).toBeGreaterThan(700);
  });

  it("never leaves the video, and the window follows the playhead, whatever the seeks", () => {
    fc.assert(
      fc.property(fc.integer({ min: 1, max: 5000 }), fc.array(fc.double({ min: -1e6, max: 1e6, noNaN: true }), { maxLength: 20 }), fc.double({ min: 1.5, max: 64, noNaN: true }), (total, targets, factor) => {
        let s = playheadReducer(loaded(total), { kind: "zoom", factor, total });
        for (const t of targets) {
          s = playheadReducer(s, { kind: "seek", target: t, total, user: true });
          expect(s.frame).toBe(clampFrame(t, total));
          expect(s.view.start).toBeLessThanOrEqual(s.frame + 1e-9);
          expect(s.view.end).toBeGreaterThanOrEqual(s.frame + 1 - 1e-9);
        }
      }),
    );
  });
});
