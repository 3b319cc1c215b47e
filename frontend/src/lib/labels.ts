// Where to set a chart's threshold labels: each beside its line at the axis edge, moved apart
// just enough that none overlaps the next. Pure.

/** Label centres (same order as `ys`) at least `gap` apart, within [top, bottom] where room allows. */
export function spreadLabels(ys: readonly number[], gap: number, top: number, bottom: number): number[] {
  const order = ys.map((y, i) => [y, i] as const).sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const placed = order.map(([y]) => Math.min(Math.max(y, top), bottom));
  for (let k = 1; k < placed.length; k += 1) placed[k] = Math.max(placed[k] as number, (placed[k - 1] as number) + gap);
  // Pushed past the bottom: back up from there (the top wins if there is no room at all).
  const last = placed.length - 1;
  if (last >= 0 && (placed[last] as number) > bottom) {
    placed[last] = bottom;
    for (let k = last - 1; k >= 0; k -= 1) placed[k] = Math.min(placed[k] as number, (placed[k + 1] as number) - gap);
    for (let k = 0; k <= last; k += 1) placed[k] = Math.max(placed[k] as number, k === 0 ? top : (placed[k - 1] as number) + gap);
  }
  const out = new Array<number>(ys.length);
  order.forEach(([, i], k) => {
    out[i] = placed[k] as number;
  });
  return out;
}
