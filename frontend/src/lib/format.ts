// Frame <-> time and the text shown for them. Frames are the truth; ms follow the server's one
// rounding rule (round half up of frame * 1000 * den / num), so both sides always agree.

/** A frame rate as the exact fraction the container declares (30000/1001, not 29.97). */
export interface Rate {
  readonly num: number;
  readonly den: number;
}

/** Start time of `frame` in whole milliseconds (the server's `frame_to_ms`). */
export function frameToMs(frame: number, rate: Rate): number {
  return Math.floor((2 * frame * 1000 * rate.den + rate.num) / (2 * rate.num));
}

/** The frame whose start is nearest to `ms` (the server's `ms_to_frame`). */
export function msToFrame(ms: number, rate: Rate): number {
  return Math.floor((2 * ms * rate.num + 1000 * rate.den) / (2000 * rate.den));
}

/** Frames in `seconds` of video, rounded to whole frames. */
export function framesIn(seconds: number, rate: Rate): number {
  return Math.max(1, Math.round((seconds * rate.num) / rate.den));
}

const pad = (value: number, width: number): string => String(value).padStart(width, "0");

/** `mm:ss.cc` (or `h:mm:ss.cc` from an hour), hundredths truncated as ELAN shows them. */
export function formatClock(ms: number): string {
  const sign = ms < 0 ? "-" : "";
  const total = Math.abs(Math.trunc(ms));
  const hundredths = Math.floor((total % 1000) / 10);
  const seconds = Math.floor(total / 1000) % 60;
  const minutes = Math.floor(total / 60000) % 60;
  const hours = Math.floor(total / 3600000);
  const head = hours > 0 ? `${hours}:${pad(minutes, 2)}` : pad(minutes, 2);
  return `${sign}${head}:${pad(seconds, 2)}.${pad(hundredths, 2)}`;
}

/** `f 1234 · 00:41.13`: frame number and time together, everywhere a position is shown. */
export function frameLabel(frame: number, rate: Rate): string {
  return `f ${frame} · ${formatClock(frameToMs(frame, rate))}`;
}

/**
 * A position typed into the go-to box, as a frame inside the video: a frame number (`1234`,
 * `f 1234`), a clock time (`41.13`, `0:41.13`, `1:02:03.5`) or seconds (`41.1 s`). Null when
 * the text is none of these or lies outside the video.
 */
export function parsePosition(text: string, rate: Rate, total: number): number | null {
  const t = text.trim().toLowerCase();
  let frame: number | null = null;
  const asFrame = /^f?\s*(\d+)$/.exec(t);
  const asSeconds = /^(\d+(?:\.\d+)?)\s*s$/.exec(t);
  const asClock = /^(?:(\d+):)?(?:(\d+):)?(\d+(?:\.\d+)?)$/.exec(t);
  if (asFrame && !t.includes(".")) frame = Number(asFrame[1]);
  else if (asSeconds) frame = msToFrame(Math.round(Number(asSeconds[1]) * 1000), rate);
  else if (asClock && t.includes(":")) {
    const parts = t.split(":").map(Number);
    const seconds = parts.reduce((acc, v) => acc * 60 + v, 0);
    frame = msToFrame(Math.round(seconds * 1000), rate);
  } else if (asClock) frame = msToFrame(Math.round(Number(t) * 1000), rate); // 41.13: seconds
  if (frame === null || !Number.isFinite(frame) || frame < 0 || frame >= total) return null;
  return frame;
}

/** A duration in seconds for tables: `12.3 s`, `4 min 05 s`. */
export function formatDuration(seconds: number | null | undefined): string {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "–";
  if (seconds < 60) return `${seconds.toFixed(1)} s`;
  const minutes = Math.floor(seconds / 60);
  return `${minutes} min ${pad(Math.round(seconds - minutes * 60), 2)} s`;
}

/** A Jaccard index with three decimals, or a dash when there is none. */
export function formatScore(value: number | null | undefined): string {
  return value === null || value === undefined || !Number.isFinite(value) ? "–" : value.toFixed(3);
}

/** A signed offset in frames and ms: `+7 frames / +233 ms` (+ is late). */
export function formatOffset(frames: number, ms: number): string {
  const sign = (v: number): string => (v > 0 ? `+${v}` : `${v}`);
  const unit = Math.abs(frames) === 1 ? "frame" : "frames";
  return `${sign(frames)} ${unit} / ${sign(ms)} ms`;
}

/** Bytes as `12.4 MB`. */
export function formatBytes(bytes: number): string {
  const units = ["B", "kB", "MB", "GB", "TB"];
  let value = bytes;
  let unit = 0;
  while (value >= 1000 && unit < units.length - 1) {
    value /= 1000;
    unit += 1;
  }
  return `${unit === 0 ? value : value.toFixed(1)} ${units[unit]}`;
}
