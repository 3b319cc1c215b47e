// Segments of a tier (half-open frame runs) and what the review needs of them. Pure.

/** One labelled run of frames, [start_frame, end_frame). */
export interface Seg {
  readonly start_frame: number;
  readonly end_frame: number;
  readonly label: string;
}

/** The index of the segment holding `frame` (segments sorted, non-overlapping), or -1. */
export function segmentIndexAt(segments: readonly Seg[], frame: number): number {
  let lo = 0;
  let hi = segments.length - 1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    const seg = segments[mid] as Seg;
    if (frame < seg.start_frame) hi = mid - 1;
    else if (frame >= seg.end_frame) lo = mid + 1;
    else return mid;
  }
  return -1;
}

/** Every frame where a segment of any of these tiers starts or ends, sorted, each once. */
export function boundaryFrames(tiers: readonly (readonly Seg[])[]): number[] {
  const frames = new Set<number>();
  for (const segments of tiers) {
    for (const seg of segments) {
      frames.add(seg.start_frame);
      frames.add(seg.end_frame);
    }
  }
  return [...frames].sort((a, b) => a - b);
}

/** The last boundary before `frame`, or null. */
export function previousBoundary(boundaries: readonly number[], frame: number): number | null {
  let found: number | null = null;
  for (const b of boundaries) {
    if (b < frame) found = b;
    else break;
  }
  return found;
}

/** The first boundary after `frame`, or null. */
export function nextBoundary(boundaries: readonly number[], frame: number): number | null {
  for (const b of boundaries) if (b > frame) return b;
  return null;
}

/** Runs of frames in [0, total) where two tiers give different labels (or one gives none). */
export function disagreement(a: readonly Seg[], b: readonly Seg[], total: number): { start_frame: number; end_frame: number }[] {
  const cuts = boundaryFrames([a, b]).filter((f) => f > 0 && f < total);
  const edges = [0, ...cuts, total];
  const runs: { start_frame: number; end_frame: number }[] = [];
  let i = 0;
  let j = 0;
  for (let k = 0; k + 1 < edges.length; k += 1) {
    const start = edges[k] as number;
    const end = edges[k + 1] as number;
    while (i < a.length && (a[i] as Seg).end_frame <= start) i += 1;
    while (j < b.length && (b[j] as Seg).end_frame <= start) j += 1;
    const la = i < a.length && (a[i] as Seg).start_frame <= start ? (a[i] as Seg).label : null;
    const lb = j < b.length && (b[j] as Seg).start_frame <= start ? (b[j] as Seg).label : null;
    if (la === lb) continue;
    const last = runs[runs.length - 1];
    if (last && last.end_frame === start) runs[runs.length - 1] = { start_frame: last.start_frame, end_frame: end };
    else runs.push({ start_frame: start, end_frame: end });
  }
  return runs;
}

/** Frames per label (for durations). */
export function framesPerLabel(segments: readonly Seg[]): Map<string, number> {
  const out = new Map<string, number>();
  for (const seg of segments) out.set(seg.label, (out.get(seg.label) ?? 0) + seg.end_frame - seg.start_frame);
  return out;
}
