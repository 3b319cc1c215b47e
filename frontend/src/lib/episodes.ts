// The spins of a flight on the review page: which one holds a frame, the next and previous,
// the view that shows one, and the line that describes it. Pure, so it is tested.
import type { View } from "./timeline-math";

/** The part of an episode these functions read (frames half-open). */
export interface Span {
  readonly start_frame: number;
  readonly end_frame: number;
}

/** The index of the episode holding `frame`, or null. */
export function episodeAt(episodes: readonly Span[], frame: number): number | null {
  const i = episodes.findIndex((e) => e.start_frame <= frame && frame < e.end_frame);
  return i < 0 ? null : i;
}

/** The episode to jump to from `frame`: the next one starting after it (direction 1) or the
 * one before the episode it is in (direction -1); null when there is none that way. */
export function stepEpisode(episodes: readonly Span[], frame: number, direction: -1 | 1): number | null {
  if (direction > 0) {
    const i = episodes.findIndex((e) => e.start_frame > frame);
    return i < 0 ? null : i;
  }
  // Inside an episode past its start: back to its start first, as a media player does.
  for (let i = episodes.length - 1; i >= 0; i -= 1) if ((episodes[i] as Span).start_frame < frame) return i;
  return null;
}

/** A view showing the episode with a tenth of its length (at least a second) either side. */
export function episodeView(episode: Span, total: number, framesPerSecond: number): View {
  const pad = Math.max(Math.round((episode.end_frame - episode.start_frame) / 10), Math.round(framesPerSecond));
  const start = Math.max(episode.start_frame - pad, 0);
  const end = Math.min(episode.end_frame + pad, total);
  return { start, end: Math.max(end, start + 1) };
}

/** "2.3 turns left at 180 °/s", or what is known of it: "left, rate unknown (measured in 1 of 135 frames)". */
export function describeSpin(e: {
  direction?: string | null;
  turns?: number | null;
  rotation_rate_deg_s?: number | null;
  rate_frames?: number | null;
  rotation_frames?: number | null;
}): string {
  if ((e.turns === null || e.turns === undefined) && e.rotation_frames !== null && e.rotation_frames !== undefined) {
    const way = e.direction ? `${e.direction}, ` : "";
    return `${way}rate unknown (measured in ${e.rate_frames ?? 0} of ${e.rotation_frames} frames)`;
  }
  const turns = e.turns === null || e.turns === undefined ? "? turns" : `${e.turns.toFixed(1)} turns`;
  const way = e.direction ? ` ${e.direction}` : "";
  const rate = e.rotation_rate_deg_s === null || e.rotation_rate_deg_s === undefined ? "" : ` at ${Math.round(e.rotation_rate_deg_s)} °/s`;
  return `${turns}${way}${rate}`;
}

/** How a spin's turns were read, for a tooltip: the lens the view chose, or why there is none. */
export function howTurnsWereRead(e: { turns_by?: string | null; turns_lens?: string | null }): string {
  switch (e.turns_by) {
    case null:
    case undefined:
      return "turns not read";
    case "camera rate":
      return "turns from the camera rate through the lens in the parameters";
    case "view":
      return "turns from the view coming back after each turn (no camera rate was measured)";
    default:
      return e.turns_lens ? `turns read through a ${e.turns_lens} lens, chosen by the view coming back after each turn` : `turns by ${e.turns_by}`;
  }
}

/** The library's line for a flight: "no spin found", "1 spin: …" or "3 spins". */
export function describeSpins(spins: readonly Parameters<typeof describeSpin>[0][]): string {
  if (spins.length === 0) return "no spin found";
  if (spins.length === 1) return `1 spin: ${describeSpin(spins[0] as Parameters<typeof describeSpin>[0])}`;
  return `${spins.length} spins`;
}
