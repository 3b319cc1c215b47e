// Which tiers the agreement panel compares, chosen so that its number cannot mislead: only
// tiers that hold phase labels are offered, the truth defaults to the 'human expert' tier (the
// one the library and the dataset page score against), then to the video's reference tier,
// and a choice is remembered per video.

/** The labels a phase tier holds (anything else is a transcription, a comment tier...). */
export const PHASE_LABELS: ReadonlySet<string> = new Set(["rotation", "diving", "recovery"]);
/** The expert tier the library and the dataset table score against. */
export const TRUTH_TIER = "human expert";
/** An analysis's own tier is named this and its id ('our method #12'); the camera's
 * gyroscope, where the file has one, gives the same analysis a 'gyroscope #12' tier. */
export const METHOD_TIER = "our method";

interface TierLike {
  id: number;
  name: string;
  kind: string;
  segments: readonly { label: string }[];
  analysis_id?: number | null;
  /** The video's reference tier (locked against edits). */
  reference?: boolean;
}

/** Whether a tier has at least one phase label (an empty tier is not a truth to score). */
export function holdsPhases(tier: TierLike): boolean {
  return tier.segments.some((s) => PHASE_LABELS.has(s.label));
}

/** The tiers worth comparing: those with phase labels, in their given order. */
export function phaseTiers<T extends TierLike>(tiers: readonly T[]): T[] {
  return tiers.filter(holdsPhases);
}

/**
 * The truth tier: the one remembered for this video while it still holds phases, else the
 * expert tier named 'human expert', else the reference tier, else the first expert tier with
 * phases; null when none. Never chosen by name order, so adding a tier does not change the
 * score shown.
 */
export function defaultTruth(tiers: readonly TierLike[], remembered: number | null): number | null {
  const offered = phaseTiers(tiers);
  if (remembered !== null && offered.some((t) => t.id === remembered)) return remembered;
  const experts = offered.filter((t) => t.kind === "expert");
  return (experts.find((t) => t.name === TRUTH_TIER) ?? experts.find((t) => t.reference) ?? experts[0] ?? null)?.id ?? null;
}

/**
 * The prediction to score: this analysis's method tier (its vision tier before any other tier
 * it made, such as the gyroscope's), else any of its tiers, else the first method tier; only
 * tiers with phases are offered. Null when none.
 */
export function defaultMethod(tiers: readonly TierLike[], analysisId: number | null): number | null {
  const methods = phaseTiers(tiers).filter((t) => t.kind === "method");
  const own = methods.filter((t) => analysisId !== null && t.analysis_id === analysisId);
  return (own.find((t) => t.name.startsWith(METHOD_TIER)) ?? own[0] ?? methods[0] ?? null)?.id ?? null;
}

/** Where a video's truth choice is kept in the browser. */
export function truthKey(videoId: number): string {
  return `spinphase.truth.${videoId}`;
}

/** A remembered id as stored (null when absent or not a number). */
export function parseRemembered(text: string | null): number | null {
  if (text === null || !/^\d+$/.test(text)) return null;
  return Number(text);
}
