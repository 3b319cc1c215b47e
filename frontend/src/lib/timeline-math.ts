// The timeline's visible window and the mapping between frames and pixels. Pure: no DOM.

/** The visible part of the video in frames (floats, so zoom and pan are smooth): [start, end). */
export interface View {
  readonly start: number;
  readonly end: number;
}

/** Fewest frames a view may show: zooming stops where one frame is wide. */
export const MIN_SPAN_FRAMES = 8;

/** The view kept inside [0, total] and at least `MIN_SPAN_FRAMES` wide (or the whole video). */
export function clampView(view: View, total: number): View {
  const span = Math.min(Math.max(view.end - view.start, Math.min(MIN_SPAN_FRAMES, total)), total);
  const start = Math.min(Math.max(view.start, 0), total - span);
  return { start, end: start + span };
}

/** The whole video. */
export function fullView(total: number): View {
  return { start: 0, end: Math.max(total, 1) };
}

/** The x (px from the lane's left edge) where frame `frame` starts. */
export function frameToX(frame: number, view: View, width: number): number {
  return ((frame - view.start) / (view.end - view.start)) * width;
}

/** The frame position (float) under x. */
export function xToFrame(x: number, view: View, width: number): number {
  return view.start + (x / width) * (view.end - view.start);
}

/** The frame index under x, clamped to the video. */
export function xToFrameIndex(x: number, view: View, width: number, total: number): number {
  return Math.min(Math.max(Math.floor(xToFrame(x, view, width)), 0), Math.max(total - 1, 0));
}

/** Zoom by `factor` (> 1 zooms in) keeping frame `anchor` under the same pixel. */
export function zoom(view: View, factor: number, anchor: number, total: number): View {
  const span = (view.end - view.start) / factor;
  const fraction = (anchor - view.start) / (view.end - view.start);
  const start = anchor - fraction * span;
  return clampView({ start, end: start + span }, total);
}

/** Fingers closer than this (px) pinch as if this far apart: no division by a vanishing gap. */
export const MIN_PINCH_PX = 16;

/**
 * A pinch: the view in which the frames that were under two fingers at the pinch's start
 * (`fromA`, `fromB`, px, in view `start`) are under them again at `toA`, `toB`. Spreading the
 * fingers zooms in about them, moving both pans, as on a phone's map.
 */
export function pinch(start: View, fromA: number, fromB: number, toA: number, toB: number, width: number, total: number): View {
  const gap = (a: number, b: number): number => Math.sign(b - a || 1) * Math.max(Math.abs(b - a), MIN_PINCH_PX);
  const frameA = xToFrame(fromA, start, width);
  const frameB = frameA + (gap(fromA, fromB) / width) * (start.end - start.start);
  const span = Math.abs(((frameB - frameA) * width) / gap(toA, toB));
  const begin = frameA - (toA / width) * span;
  return clampView({ start: begin, end: begin + span }, total);
}

/** Move the view by `deltaFrames` (its width unchanged). */
export function pan(view: View, deltaFrames: number, total: number): View {
  return clampView({ start: view.start + deltaFrames, end: view.end + deltaFrames }, total);
}

/** The view moved, a page at a time, so that `frame` is visible (unchanged if it already is). */
export function follow(view: View, frame: number, total: number): View {
  const span = view.end - view.start;
  if (frame >= view.start && frame + 1 <= view.end) return view;
  const start = frame < view.start ? frame + 1 - span * 0.9 : frame - span * 0.1;
  return clampView({ start, end: start + span }, total);
}

/** Indices [first, last) of the segments (sorted, non-overlapping) that overlap the view. */
export function visibleRange(
  segments: readonly { start_frame: number; end_frame: number }[],
  view: View,
): [number, number] {
  let lo = 0;
  let hi = segments.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if ((segments[mid] as { end_frame: number }).end_frame <= view.start) lo = mid + 1;
    else hi = mid;
  }
  let last = lo;
  while (last < segments.length && (segments[last] as { start_frame: number }).start_frame < view.end) last += 1;
  return [lo, last];
}

/** The boundary (a frame) within `tolerancePx` of x, nearest first; null when none is. */
export function hitBoundary(
  boundaries: readonly number[],
  x: number,
  view: View,
  width: number,
  tolerancePx: number,
): number | null {
  let best: number | null = null;
  let bestDistance = tolerancePx;
  for (const frame of boundaries) {
    const distance = Math.abs(frameToX(frame, view, width) - x);
    if (distance <= bestDistance) {
      best = frame;
      bestDistance = distance;
    }
  }
  return best;
}

/** A tick step (in frames) from a 1-2-5 series of seconds, leaving at least `minPx` between ticks. */
export function tickStep(view: View, width: number, fps: number, minPx = 80): number {
  const framesPerPx = (view.end - view.start) / Math.max(width, 1);
  const steps = [1, 2, 5, 10, 25].map((frames) => frames);
  for (const frames of steps) if (frames / framesPerPx >= minPx && frames < fps) return frames;
  for (const seconds of [1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1800, 3600]) {
    const frames = seconds * fps;
    if (frames / framesPerPx >= minPx) return frames;
  }
  return 7200 * fps;
}
