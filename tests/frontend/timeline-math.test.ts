import { describe, expect, test } from "vitest";
import { clampView, follow, frameToX, fullView, hitBoundary, MIN_SPAN_FRAMES, pan, pinch, tickStep, visibleRange, xToFrame, xToFrameIndex, zoom } from "../../frontend/src/lib/timeline-math";

describe("frames and pixels", () => {
  test("x and frame are inverse", () => {
    const view = { start: 100, end: 400 };
    for (const frame of [100, 150.5, 399]) expect(xToFrame(frameToX(frame, view, 600), view, 600)).toBeCloseTo(frame, 9);
    expect(frameToX(100, view, 600)).toBe(0);
    expect(frameToX(400, view, 600)).toBe(600);
  });

  test("frame index under x is clamped to the video", () => {
    const view = { start: 0, end: 100 };
    expect(xToFrameIndex(-50, view, 1000, 100)).toBe(0);
    expect(xToFrameIndex(1e6, view, 1000, 100)).toBe(99);
    expect(xToFrameIndex(15, view, 1000, 100)).toBe(1);
  });
});

describe("zoom and pan", () => {
  test("zoom keeps the anchor frame under the same pixel", () => {
    const view = { start: 0, end: 1000 };
    const zoomed = zoom(view, 4, 600, 1000);
    expect(zoomed.end - zoomed.start).toBeCloseTo(250, 9);
    expect(frameToX(600, zoomed, 800)).toBeCloseTo(frameToX(600, view, 800), 9);
  });

  test("zoom in stops at the minimum span, zoom out at the whole video", () => {
    let view = fullView(10_000);
    for (let i = 0; i < 100; i += 1) view = zoom(view, 2, 5000, 10_000);
    expect(view.end - view.start).toBeCloseTo(MIN_SPAN_FRAMES, 9);
    for (let i = 0; i < 100; i += 1) view = zoom(view, 0.5, 5000, 10_000);
    expect(view).toEqual({ start: 0, end: 10_000 });
  });

  test("pan never leaves the video and keeps the width", () => {
    const view = { start: 100, end: 200 };
    expect(pan(view, -500, 1000)).toEqual({ start: 0, end: 100 });
    expect(pan(view, 5000, 1000)).toEqual({ start: 900, end: 1000 });
    expect(pan(view, 50, 1000)).toEqual({ start: 150, end: 250 });
  });

  test("clamp handles videos shorter than the minimum span", () => {
    expect(clampView({ start: -3, end: 2 }, 3)).toEqual({ start: 0, end: 3 });
  });

  test("follow pages the view to the playhead and leaves it when visible", () => {
    const view = { start: 0, end: 100 };
    expect(follow(view, 50, 1000)).toBe(view);
    const moved = follow(view, 150, 1000);
    expect(150).toBeGreaterThanOrEqual(moved.start);
    expect(151).toBeLessThanOrEqual(moved.end);
    expect(moved.end - moved.start).toBe(100);
    const back = follow({ start: 500, end: 600 }, 10, 1000);
    expect(back.start).toBeLessThanOrEqual(10);
  });
});

describe("hit-testing and visible segments", () => {
  const segments = [
    { start_frame: 0, end_frame: 100 },
    { start_frame: 100, end_frame: 250 },
    { start_frame: 250, end_frame: 400 },
    { start_frame: 400, end_frame: 1000 },
  ];

  test("only the segments overlapping the view", () => {
    expect(visibleRange(segments, { start: 120, end: 260 })).toEqual([1, 3]);
    expect(visibleRange(segments, { start: 0, end: 1000 })).toEqual([0, 4]);
    expect(visibleRange(segments, { start: 100, end: 100.5 })).toEqual([1, 2]);
    expect(visibleRange([], { start: 0, end: 10 })).toEqual([0, 0]);
  });

  test("the nearest boundary within the tolerance", () => {
    const view = { start: 0, end: 1000 };
    expect(hitBoundary([100, 250, 400], 26, view, 250, 4)).toBe(100);
    expect(hitBoundary([100, 250, 400], 40, view, 250, 4)).toBeNull();
    expect(hitBoundary([100, 102], 25.4, view, 250, 4)).toBe(102);
  });

  test("ticks are at least the minimum spacing apart", () => {
    for (const span of [20, 300, 3000, 36_000, 500_000]) {
      const view = { start: 0, end: span };
      const step = tickStep(view, 1000, 30);
      expect(frameToX(step, view, 1000)).toBeGreaterThanOrEqual(80);
    }
  });
});

describe("pinch", () => {
  const whole = { start: 0, end: 1000 };

  test("spreading two fingers keeps the frames under them under them: a zoom in about them", () => {
    const v = pinch(whole, 100, 200, 50, 250, 1000, 1000);
    expect(v.start).toBeCloseTo(75);
    expect(v.end).toBeCloseTo(575);
    expect(xToFrame(50, v, 1000)).toBeCloseTo(100);
    expect(xToFrame(250, v, 1000)).toBeCloseTo(200);
  });

  test("moving both fingers pans, closing them zooms out, and the view stays in the video", () => {
    const zoomed = { start: 200, end: 400 };
    const moved = pinch(zoomed, 300, 600, 400, 700, 1000, 1000);
    expect(moved.start).toBeCloseTo(180);
    expect(moved.end - moved.start).toBeCloseTo(200);
    const out = pinch(zoomed, 300, 600, 400, 500, 1000, 1000);
    expect(out.end - out.start).toBeCloseTo(600);
    expect(pinch(whole, 100, 900, 450, 550, 1000, 1000)).toEqual(whole); // no wider than the video
    const tight = pinch(whole, 0, 1000, -100_000, 100_000, 1000, 1000);
    expect(tight.end - tight.start).toBeCloseTo(MIN_SPAN_FRAMES); // no narrower than a frame's width
  });

  test("fingers that meet or cross give a finite view", () => {
    const met = pinch(whole, 100, 200, 150, 150, 1000, 1000);
    expect(Number.isFinite(met.start) && Number.isFinite(met.end) && met.end > met.start).toBe(true);
    const crossed = pinch(whole, 100, 200, 200, 100, 1000, 1000);
    expect(crossed.end - crossed.start).toBeCloseTo(1000);
  });
});
