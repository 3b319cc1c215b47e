// Timings the app measures about itself, read by the browser speed benchmark
// (window.spinphaseMetrics): frame step latency, timeline and curve draw times.

export interface Metrics {
  /** performance.now() when the playhead last moved by user action. */
  requestedAt: number;
  /** The frame that was asked for at requestedAt. */
  requestedFrame: number;
  /** Milliseconds from a playhead move to its frame drawn with overlays. */
  readonly stepMs: number[];
  /** Milliseconds of each timeline draw. */
  readonly timelineMs: number[];
  /** Milliseconds from data in to curves drawn. */
  readonly curvesMs: number[];
  /** performance.now() when the curves' whole-video columns arrived, and when charts were built. */
  overviewAt: number;
  chartsAt: number;
}

export const metrics: Metrics = { requestedAt: 0, requestedFrame: -1, stepMs: [], timelineMs: [], curvesMs: [], overviewAt: 0, chartsAt: 0 };

(window as unknown as { spinphaseMetrics: Metrics }).spinphaseMetrics = metrics;

/** Keep the last 1,000 of a series. */
export function record(series: number[], value: number): void {
  series.push(value);
  if (series.length > 1000) series.splice(0, series.length - 1000);
}
