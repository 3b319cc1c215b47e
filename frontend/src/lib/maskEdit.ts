// The aircraft mask on the frame: read from an analysis's params, and edited by hand (a drag
// adds a region, a click erases the region under it). Regions are [x0, y0, x1, y1] as
// fractions of the frame, as the analysis's `static_mask` holds them. Pure.

/** A rectangle of the frame (x0, y0, x1, y1), fractions of its width and height. */
export type MaskRect = readonly [number, number, number, number];

/** An analysis's static_mask from its parameters; anything that is not rectangles is none. */
export function maskRects(params: { readonly [key: string]: unknown } | null | undefined): readonly MaskRect[] {
  const raw = params?.static_mask;
  if (!Array.isArray(raw)) return [];
  return raw.filter(
    (r): r is MaskRect => Array.isArray(r) && r.length === 4 && r.every((v) => typeof v === "number" && v >= 0 && v <= 1),
  );
}
export interface FramePoint {
  readonly x: number;
  readonly y: number;
}

/** A region smaller than this fraction of the frame on a side is a click, not a drag. */
export const MIN_SIDE = 0.01;

const clamp01 = (v: number): number => Math.min(Math.max(v, 0), 1);

/** The region a drag from `a` to `b` spans (clamped to the frame), or null when too small. */
export function regionFrom(a: FramePoint, b: FramePoint): MaskRect | null {
  const x0 = clamp01(Math.min(a.x, b.x));
  const x1 = clamp01(Math.max(a.x, b.x));
  const y0 = clamp01(Math.min(a.y, b.y));
  const y1 = clamp01(Math.max(a.y, b.y));
  return x1 - x0 < MIN_SIDE || y1 - y0 < MIN_SIDE ? null : [x0, y0, x1, y1];
}

/** The mask without the last-drawn region under `p` (the one on top); the same mask if none is. */
export function eraseAt(mask: readonly MaskRect[], p: FramePoint): readonly MaskRect[] {
  for (let i = mask.length - 1; i >= 0; i -= 1) {
    const [x0, y0, x1, y1] = mask[i] as MaskRect;
    if (p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1) return [...mask.slice(0, i), ...mask.slice(i + 1)];
  }
  return mask;
}

/** The params of an analysis run with `mask` as drawn: an empty mask means none at all (the
 * finder is switched off, or it would put its own back). */
export function paramsWithMask(params: Readonly<Record<string, unknown>>, mask: readonly MaskRect[]): Record<string, unknown> {
  return {
    ...params,
    static_mask: mask.map((r) => [...r]),
    aircraft_mask: mask.length ? params.aircraft_mask : "off",
  };
}

/** Where a pointer at (`x`, `y`) px in the canvas falls on the drawn frame, as fractions:
 * null outside it, or with `clamp` the nearest point of its edge (a drag run past it). */
export function onFrame(x: number, y: number, fit: { dx: number; dy: number; width: number; height: number }, clamp = false): FramePoint | null {
  const fx = (x - fit.dx) / fit.width;
  const fy = (y - fit.dy) / fit.height;
  if (!Number.isFinite(fx) || !Number.isFinite(fy)) return null;
  if (clamp) return { x: clamp01(fx), y: clamp01(fy) };
  return fx < 0 || fx > 1 || fy < 0 || fy > 1 ? null : { x: fx, y: fy };
}
