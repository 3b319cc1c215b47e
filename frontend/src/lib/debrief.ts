// The debrief's numbers in words, and the progress chart's scales. Pure.

export interface CheckLike {
  readonly measure: string;
  readonly briefed: string | number | null;
  readonly flown: string | number | null;
  readonly ok: boolean | null;
  readonly note: string;
}

/** A briefed or flown value as the table shows it: numbers to a tenth, nothing as a dash. */
export function shown(value: string | number | null | undefined): string {
  if (value === null || value === undefined) return "–";
  if (typeof value === "number") return value.toFixed(1);
  return value;
}

/** A check's verdict: within or outside its limit, or nothing to judge. */
export function verdict(check: CheckLike): "within" | "outside" | "" {
  if (check.ok === null) return "";
  return check.ok ? "within" : "outside";
}

/** Seconds as m:ss.s. */
export function clock(seconds: number): string {
  const s = Math.max(0, seconds);
  const m = Math.floor(s / 60);
  return `${m}:${(s - m * 60).toFixed(1).padStart(4, "0")}`;
}

export interface Scale {
  readonly lo: number;
  readonly hi: number;
  /** A value's y in pixels (top is `hi`), or null for no value. */
  y(value: number | null): number | null;
}

/** A vertical scale over the values (and 0), `height` px tall with `pad` px kept at each end. */
export function scaleFor(values: readonly (number | null)[], height: number, pad = 8): Scale {
  const known = values.filter((v): v is number => v !== null && Number.isFinite(v));
  const hi = Math.max(1, ...known) * 1.1;
  const lo = Math.min(0, ...known);
  const span = hi - lo || 1;
  return {
    lo,
    hi,
    y: (v) => (v === null || !Number.isFinite(v) ? null : pad + (height - 2 * pad) * (1 - (v - lo) / span)),
  };
}

/** x of the i-th of n points across `width` px (centred in equal slots). */
export function slotX(i: number, n: number, width: number): number {
  return ((i + 0.5) * width) / Math.max(n, 1);
}
