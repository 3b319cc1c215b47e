// Colours: the inferno map for accumulators, and the phase palette. Pure.

// Inferno at 9 evenly spaced stops (matplotlib's values), interpolated linearly.
const INFERNO: readonly (readonly [number, number, number])[] = [
  [0, 0, 4],
  [31, 12, 72],
  [85, 15, 109],
  [136, 34, 106],
  [186, 54, 85],
  [227, 89, 51],
  [249, 140, 10],
  [249, 201, 50],
  [252, 255, 164],
];

/** Inferno at t in [0, 1] (clamped), as [r, g, b] 0..255. */
export function inferno(t: number): [number, number, number] {
  const x = Math.min(Math.max(Number.isFinite(t) ? t : 0, 0), 1) * (INFERNO.length - 1);
  const i = Math.min(Math.floor(x), INFERNO.length - 2);
  const f = x - i;
  const a = INFERNO[i] as readonly [number, number, number];
  const b = INFERNO[i + 1] as readonly [number, number, number];
  return [0, 1, 2].map((c) => Math.round((a[c] as number) + ((b[c] as number) - (a[c] as number)) * f)) as [
    number,
    number,
    number,
  ];
}

/** A rows x cols grid of counts as RGBA pixels: 0 is black, the largest count the brightest. */
export function heatmapPixels(values: readonly (readonly number[])[], cols: number): Uint8ClampedArray<ArrayBuffer> {
  const rows = values.length;
  const out = new Uint8ClampedArray(rows * cols * 4);
  let top = 0;
  for (const row of values) for (const v of row) if (v > top) top = v;
  const lut = new Uint8ClampedArray(256 * 3);
  for (let k = 0; k < 256; k += 1) lut.set(inferno(k / 255), k * 3);
  for (let r = 0; r < rows; r += 1) {
    const row = values[r] as readonly number[];
    for (let c = 0; c < cols; c += 1) {
      const k = top > 0 ? Math.round(((row[c] ?? 0) / top) * 255) : 0;
      const o = (r * cols + c) * 4;
      out[o] = lut[k * 3] as number;
      out[o + 1] = lut[k * 3 + 1] as number;
      out[o + 2] = lut[k * 3 + 2] as number;
      out[o + 3] = 255;
    }
  }
  return out;
}

/** Phase colours, the same in every lane, legend and curve. */
export const PHASE_COLOURS: Readonly<Record<string, string>> = {
  rotation: "#e4572e",
  diving: "#4c8bf5",
  recovery: "#35b779",
};

/** The colour of a label: a phase's own, or a stable hue derived from the text. */
export function labelColour(label: string): string {
  const known = PHASE_COLOURS[label];
  if (known) return known;
  let hash = 0;
  for (let i = 0; i < label.length; i += 1) hash = (hash * 31 + label.charCodeAt(i)) >>> 0;
  return `hsl(${hash % 360} 45% 55%)`;
}
