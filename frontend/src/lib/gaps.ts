// Why a curve has a gap: where a keypoint measure (the spreads, the image's rotation) is
// missing, the frame's counts say why, so a gap reads as "no keypoints" or "ground still"
// rather than as a fault. Pure: the chart draws the runs' labels.

/** A run of points with nothing measured, in frames along x: where the line stops and resumes. */
export interface Gap {
  readonly from: number;
  readonly to: number;
  readonly reason: string;
}

/** What a frame's counts were (NaN where unknown), and the thresholds they are read against. */
export interface Counts {
  readonly keypoints: ArrayLike<number>;
  readonly matches: ArrayLike<number>;
  readonly kept: ArrayLike<number>;
  readonly medianMotionPx: ArrayLike<number>;
}

export interface GapParams {
  /** The voting's motion gate, px a frame (`min_motion_px`). */
  readonly minMotionPx: number;
}

export const FIRST_FRAME = "first frame: nothing before it to compare";
export const NO_KEYPOINTS = "no keypoints: no texture in view";
export const NO_MATCHES = "no keypoint matched the frame before";
export const NONE_KEPT = "every match rejected as faulty";
export const GROUND_STILL = "ground still: under the motion gate";
export const NO_FIT = "the pairs agree on no motion";

/** Why point `i` (at frame position `x`) has nothing measured. */
export function whyUnmeasured(x: number, counts: Counts, i: number, params: GapParams): string {
  if (x < 1) return FIRST_FRAME;
  const at = (column: ArrayLike<number>): number => column[i] ?? Number.NaN;
  if (at(counts.keypoints) === 0) return NO_KEYPOINTS;
  if (at(counts.matches) === 0) return NO_MATCHES;
  if (at(counts.kept) === 0) return NONE_KEPT;
  if (at(counts.medianMotionPx) < params.minMotionPx) return GROUND_STILL;
  return NO_FIT;
}

/** The runs of null in `values`, each with the reason of its points (a run splits where the
 * reason changes). */
export function gapRuns(x: ArrayLike<number>, values: readonly (number | null)[], reasonAt: (i: number) => string): Gap[] {
  const gaps: Gap[] = [];
  let i = 0;
  while (i < values.length) {
    if (values[i] !== null) {
      i += 1;
      continue;
    }
    const reason = reasonAt(i);
    let j = i;
    while (j + 1 < values.length && values[j + 1] === null && reasonAt(j + 1) === reason) j += 1;
    // From where the line stops to where it resumes (the run's own points when it has no neighbour).
    const from = (i > 0 ? x[i - 1] : x[i]) as number;
    const to = (j + 1 < values.length ? x[j + 1] : x[j]) as number;
    gaps.push({ from, to, reason });
    i = j + 1;
  }
  return gaps;
}
