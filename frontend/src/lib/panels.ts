// Sizes of the review page's resizable panels: clamped to what the screen allows and kept in
// the browser between visits. Pure apart from the two storage helpers at the end.

/** A panel's size limits, px. */
export interface PanelLimits {
  readonly min: number;
  readonly max: number;
}

/** `size` kept within the limits (the minimum wins when the screen is too small for both). */
export function clampPanel(size: number, limits: PanelLimits): number {
  if (!Number.isFinite(size)) return limits.min;
  return Math.round(Math.max(limits.min, Math.min(size, Math.max(limits.min, limits.max))));
}

/** The size after a keyboard step on a separator: arrows move `step` px, Page keys four times that. */
export function keyResize(size: number, key: string, limits: PanelLimits, step = 20): number | null {
  const delta: Record<string, number> = { ArrowUp: step, ArrowDown: -step, PageUp: 4 * step, PageDown: -4 * step };
  if (key === "Home") return limits.max;
  if (key === "End") return limits.min;
  const by = delta[key];
  return by === undefined ? null : clampPanel(size + by, limits);
}

/** A remembered size, or `fallback` when none (or garbage) is stored. */
export function parseSize(stored: string | null, fallback: number): number {
  const value = stored === null ? Number.NaN : Number(stored);
  return Number.isFinite(value) && value >= 0 ? value : fallback;
}
