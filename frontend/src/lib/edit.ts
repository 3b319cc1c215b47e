// Editing a phase tier: pure operations on sorted, non-overlapping, non-empty segments inside
// [0, total). Each returns a new array (the input is never changed), so every state can sit in
// the undo history as it is. Touching neighbours with the same label are joined where an edit
// makes them meet, so a tier never holds two runs of one phase side by side.
import { type Seg, segmentIndexAt } from "./segments";

const seg = (start_frame: number, end_frame: number, label: string): Seg => ({ start_frame, end_frame, label });

/** Join the segments at `i` and `i + 1` when they touch and share a label. */
function joinAt(segs: Seg[], i: number): void {
  const a = segs[i];
  const b = segs[i + 1];
  if (a && b && a.end_frame === b.start_frame && a.label === b.label) segs.splice(i, 2, seg(a.start_frame, b.end_frame, a.label));
}

/** Index of the first segment starting after `frame` (segments.length when none). */
function nextAfter(segs: readonly Seg[], frame: number): number {
  let lo = 0;
  let hi = segs.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if ((segs[mid] as Seg).start_frame <= frame) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/**
 * Label the frames from `frame` on with `label` (keys 1, 2, 3): the segment under the playhead is
 * split there and its right part relabelled; in a gap, a segment fills it up to the next one.
 */
export function setFrom(segs: readonly Seg[], frame: number, label: string, total: number): Seg[] {
  if (frame < 0 || frame >= total) return [...segs];
  const out = [...segs];
  const i = segmentIndexAt(out, frame);
  if (i < 0) {
    const j = nextAfter(out, frame);
    const end = j < out.length ? (out[j] as Seg).start_frame : total;
    out.splice(j, 0, seg(frame, end, label));
    joinAt(out, j);
    joinAt(out, j - 1);
    return out;
  }
  const cur = out[i] as Seg;
  if (cur.label === label) return out;
  if (frame === cur.start_frame) {
    out[i] = seg(cur.start_frame, cur.end_frame, label);
    joinAt(out, i);
    joinAt(out, i - 1);
    return out;
  }
  out.splice(i, 1, seg(cur.start_frame, frame, cur.label), seg(frame, cur.end_frame, label));
  joinAt(out, i + 1);
  return out;
}

/** Split the segment under `frame` there (Enter); both parts keep its label. */
export function splitAt(segs: readonly Seg[], frame: number): Seg[] {
  const out = [...segs];
  const i = segmentIndexAt(out, frame);
  const cur = out[i];
  if (!cur || frame === cur.start_frame) return out;
  out.splice(i, 1, seg(cur.start_frame, frame, cur.label), seg(frame, cur.end_frame, cur.label));
  return out;
}

/** Unlabel the frames from `frame` to the end of the segment under it (key 0: the spin ends here). */
export function clearFrom(segs: readonly Seg[], frame: number): Seg[] {
  const out = [...segs];
  const i = segmentIndexAt(out, frame);
  const cur = out[i];
  if (!cur) return out;
  if (frame === cur.start_frame) out.splice(i, 1);
  else out[i] = seg(cur.start_frame, frame, cur.label);
  return out;
}

/** Every frame where a segment of the tier starts or ends, sorted, each once. */
export function boundariesOf(segs: readonly Seg[]): number[] {
  const out: number[] = [];
  for (const s of segs) {
    if (out[out.length - 1] !== s.start_frame) out.push(s.start_frame);
    out.push(s.end_frame);
  }
  return out;
}

/** The range [lo, hi] a boundary may move to without emptying or crossing a segment; null if no boundary is there. */
export function boundaryRange(segs: readonly Seg[], boundary: number, total: number): [number, number] | null {
  const left = segs.findIndex((s) => s.end_frame === boundary);
  const right = segs.findIndex((s) => s.start_frame === boundary);
  if (left < 0 && right < 0) return null;
  const lo = left >= 0 ? (segs[left] as Seg).start_frame + 1 : right > 0 ? (segs[right - 1] as Seg).end_frame : 0;
  const hi = right >= 0 ? (segs[right] as Seg).end_frame - 1 : left + 1 < segs.length ? (segs[left + 1] as Seg).start_frame : total;
  return [lo, hi];
}

/**
 * Move the boundary at frame `boundary` to `to` (drag, Alt+Shift+arrows): the segments on both
 * sides follow, so nothing opens or overlaps; it stops one frame short of emptying a segment.
 * Returns the new segments and where the boundary landed.
 */
export function moveBoundary(segs: readonly Seg[], boundary: number, to: number, total: number): { segments: Seg[]; at: number } {
  const range = boundaryRange(segs, boundary, total);
  if (range === null) return { segments: [...segs], at: boundary };
  const at = Math.min(Math.max(Math.round(to), range[0]), range[1]);
  const out = segs.map((s) => {
    if (s.end_frame === boundary) return seg(s.start_frame, at, s.label);
    if (s.start_frame === boundary) return seg(at, s.end_frame, s.label);
    return s;
  });
  const i = out.findIndex((s) => s.end_frame === at);
  if (i >= 0) joinAt(out, i);
  return { segments: out, at };
}

/**
 * Merge the segment under `frame` into its neighbour (Delete): the left one when it touches,
 * else the right one; a segment with no touching neighbour is removed.
 */
export function mergeAt(segs: readonly Seg[], frame: number): Seg[] {
  const out = [...segs];
  const i = segmentIndexAt(out, frame);
  const cur = out[i];
  if (!cur) return out;
  const left = out[i - 1];
  const right = out[i + 1];
  if (left && left.end_frame === cur.start_frame) {
    out.splice(i - 1, 2, seg(left.start_frame, cur.end_frame, left.label));
    joinAt(out, i - 1);
  } else if (right && right.start_frame === cur.end_frame) {
    out.splice(i, 2, seg(cur.start_frame, right.end_frame, right.label));
    joinAt(out, i - 1);
  } else {
    out.splice(i, 1);
  }
  return out;
}

/** Whether two segment lists are the same. */
export function sameSegments(a: readonly Seg[], b: readonly Seg[]): boolean {
  return a.length === b.length && a.every((s, i) => {
    const t = b[i] as Seg;
    return s.start_frame === t.start_frame && s.end_frame === t.end_frame && s.label === t.label;
  });
}

/** Sorted, inside [0, total), non-empty and not overlapping: what the server accepts. */
export function isValidTier(segs: readonly Seg[], total: number): boolean {
  return segs.every((s, i) => {
    const prev = segs[i - 1];
    return s.start_frame >= 0 && s.end_frame <= total && s.start_frame < s.end_frame && (!prev || prev.end_frame <= s.start_frame);
  });
}
