// Curves over the whole video, synchronised with the playhead and the timeline's view:
// HS(A_R), HS(A_T) with T and T + dead band (Figure 14); the image rotation rate and downward
// rate with their thresholds (the default 'motion' rules) beside the camera's own spin rate;
// the brightness drift and sway with theirs; matched and kept keypoints (Figure 15).
import { useEffect, useMemo, useRef } from "react";
import type { RecordField } from "../api/client";
import { clipAt, MAX_RATE_DEG_S } from "../lib/clip";
import { gapRuns, whyUnmeasured } from "../lib/gaps";
import type { Plotted } from "../lib/envelope";
import type { Source } from "../lib/playheadStore";
import type { View } from "../lib/timeline-math";
import { CurvesChart, type CurvesSpec } from "./CurvesChart";
import { metrics, record } from "./metrics";

/** The camera's own gyroscope rate per frame from `start` (the file's motion track). */
export interface Gyro {
  readonly start: number;
  readonly rates: readonly (number | null)[];
}

/** Each chart's height: with its legend line below, one chart fills the curves panel's default height. */
const CHART_PX = 124;

/** The charts' series and thresholds from the plotted columns and the analysis params. */
export function curveSpecs(data: Plotted, params: Record<string, unknown>, fps: number, gyro: Gyro | null = null): CurvesSpec[] {
  const p = (name: string): number => Number(params[name] ?? Number.NaN);
  const height = p("process_height");
  // uPlot draws a gap at null (NaN is no gap to it).
  const num = (name: RecordField): (number | null)[] => Array.from(data.values.get(name) ?? new Float32Array(data.x.length).fill(Number.NaN), (v) => (Number.isFinite(v) ? v : null));
  const columns = {
    shift_down_px: num("shift_down_px"),
    rotation_deg_s: num("rotation_deg_s"),
    camera_rate_deg_s: num("camera_rate_deg_s"),
    hs_r: num("hs_r"),
    hs_t: num("hs_t"),
    profile_down_fh_s: num("profile_down_fh_s"),
    profile_sway_fh_s: num("profile_sway_fh_s"),
    flow_down_fh_s: num("flow_down_fh_s"),
    flow_turn_deg_s: num("flow_turn_deg_s"),
    keypoints: num("keypoints"),
    matches: num("matches"),
    kept: num("kept"),
  };
  // Why the keypoint measures are missing where they are: the frame's counts say.
  const nan = new Float32Array(data.x.length).fill(Number.NaN);
  const counts = {
    keypoints: data.values.get("keypoints") ?? nan,
    matches: data.values.get("matches") ?? nan,
    kept: data.values.get("kept") ?? nan,
    medianMotionPx: data.values.get("median_motion_px") ?? nan,
  };
  const why = (i: number): string => whyUnmeasured(data.x[i] as number, counts, i, { minMotionPx: p("min_motion_px") });
  const downRate = columns.shift_down_px.map((v) => (v === null ? null : (v * fps) / height));
  const rate = clipAt(columns.rotation_deg_s.map((v) => (v === null ? null : Math.abs(v))), MAX_RATE_DEG_S);
  const camera = clipAt(columns.camera_rate_deg_s, MAX_RATE_DEG_S);
  const clipped = rate.clipped.map((v, i) => v ?? camera.clipped[i] ?? null);
  const gyroRates = gyro && Array.from(data.x, (x) => gyro.rates[Math.floor(x) - gyro.start] ?? null);
  return [
    {
      axes: [{ scale: "hs", label: "spread HS", side: "left" }],
      series: [
        { label: "HS(A_R)", values: columns.hs_r, colour: "#f97316", scale: "hs" },
        { label: "HS(A_T)", values: columns.hs_t, colour: "#60a5fa", scale: "hs" },
      ],
      thresholds: [
        { value: p("t_r"), label: "T_R", colour: "#f97316", dashed: false, scale: "hs" },
        { value: p("t_r") + p("dead_r"), label: "T_R + Δ_R", colour: "#f97316", dashed: true, scale: "hs" },
        { value: p("t_t"), label: "T_T", colour: "#60a5fa", dashed: false, scale: "hs" },
        { value: p("t_t") + p("dead_t"), label: "T_T + Δ_T", colour: "#60a5fa", dashed: true, scale: "hs" },
      ],
      gaps: gapRuns(data.x, columns.hs_r, why),
    },
    {
      axes: [
        { scale: "rate", label: "rotation °/s", side: "left" },
        { scale: "down", label: "down fh/s", side: "right" },
      ],
      series: [
        { label: "|image rotation| °/s", values: rate.values, colour: "#e4572e", scale: "rate" },
        { label: "spin rate (camera) °/s", values: camera.values, colour: "#fbbf24", scale: "rate" },
        ...(gyroRates ? [{ label: "gyroscope (the camera's own) °/s", values: gyroRates, colour: "#a3e635", scale: "rate" }] : []),
        { label: `clipped: over ${MAX_RATE_DEG_S} °/s (a failed fit)`, values: clipped, colour: "#ef4444", scale: "rate" },
        { label: "downward rate fh/s", values: downRate, colour: "#35b779", scale: "down" },
      ],
      thresholds: [
        { value: p("rot_rate_deg_s"), label: "rotation ≥", colour: "#e4572e", dashed: false, scale: "rate" },
        { value: p("rot_rate_deg_s") - p("dead_rot_deg_s"), label: "dead band", colour: "#e4572e", dashed: true, scale: "rate" },
        { value: p("min_down_rate_fh_s"), label: "recovery ≥", colour: "#35b779", dashed: false, scale: "down" },
        { value: p("min_down_rate_fh_s") - p("dead_down_fh_s"), label: "dead band", colour: "#35b779", dashed: true, scale: "down" },
      ],
      gaps: gapRuns(data.x, rate.values, why),
    },
    {
      // The low-texture cues, read where no ground moves measurably (pipeline/profile.py, flow.py).
      axes: [
        { scale: "drift", label: "drift fh/s", side: "left" },
        { scale: "turn", label: "turn °/s", side: "right" },
      ],
      series: [
        { label: "rows sliding down fh/s", values: columns.profile_down_fh_s, colour: "#2dd4bf", scale: "drift" },
        { label: "columns swaying fh/s", values: columns.profile_sway_fh_s, colour: "#f472b6", scale: "drift" },
        { label: "flow sliding down fh/s", values: columns.flow_down_fh_s, colour: "#38bdf8", scale: "drift" },
        { label: "turn °/s", values: columns.flow_turn_deg_s, colour: "#fb923c", scale: "turn" },
      ],
      thresholds: [
        { value: p("min_profile_down_fh_s"), label: "recovery ≥", colour: "#2dd4bf", dashed: false, scale: "drift" },
        { value: p("sway_rot_fh_s"), label: "rotation ≥", colour: "#f472b6", dashed: false, scale: "drift" },
        { value: p("min_flow_down_fh_s"), label: "recovery ≥", colour: "#38bdf8", dashed: false, scale: "drift" },
        { value: p("min_flow_turn_deg_s"), label: "rotation ≥", colour: "#fb923c", dashed: false, scale: "turn" },
        // Under this turn a sway is the horizon sweeping sideways, not a spin.
        { value: p("sway_min_flow_turn_deg_s"), label: "sway counts ≥", colour: "#f472b6", dashed: true, scale: "turn" },
      ].filter((t) => t.value > 0),
    },
    {
      axes: [{ scale: "count", label: "keypoints", side: "left" }],
      series: [
        { label: "keypoints", values: columns.keypoints, colour: "#a78bfa", scale: "count" },
        { label: "matches", values: columns.matches, colour: "#94a3b8", scale: "count" },
        { label: "kept", values: columns.kept, colour: "#4ade80", scale: "count" },
      ],
      thresholds: [],
    },
  ];
}

export function Curves(props: {
  data: Plotted;
  gyro?: Gyro | null;
  params: Record<string, unknown>;
  fps: number;
  frame: number;
  /** The timeline's window: the charts follow it as it moves, without a render of the page. */
  view: Source<View>;
  onSeek: (frame: number) => void;
}): React.JSX.Element {
  const host = useRef<HTMLDivElement>(null);
  const charts = useRef<CurvesChart[]>([]);
  const onSeek = useRef(props.onSeek);
  onSeek.current = props.onSeek;
  const { data, params, fps } = props;
  const gyro = props.gyro ?? null;
  const specs = useMemo(() => curveSpecs(data, params, fps, gyro), [data, params, fps, gyro]);
  const latest = useRef({ specs, data, view: props.view, frame: props.frame });
  latest.current = { specs, data, view: props.view, frame: props.frame };

  // The charts are built when what they show changes (the params' thresholds, a gyroscope),
  // and given new data in place when the range in view is fetched.
  // biome-ignore lint/correctness/useExhaustiveDependencies: rebuilt on what shapes the charts; data and view come through `latest`
  useEffect(() => {
    const element = host.current;
    if (!element) return;
    const began = performance.now();
    const now = latest.current;
    charts.current = now.specs.map((spec) => {
      const box = document.createElement("div");
      box.className = "curve";
      element.appendChild(box);
      const chart = new CurvesChart(box, now.data.x, spec, CHART_PX, (f) => onSeek.current(f));
      chart.setView(now.view.get());
      chart.setPlayhead(now.frame);
      return chart;
    });
    record(metrics.curvesMs, performance.now() - began);
    metrics.chartsAt = performance.now();
    return () => {
      for (const chart of charts.current) chart.dispose();
      charts.current = [];
      element.replaceChildren();
    };
  }, [params, fps, gyro]);

  useEffect(() => {
    specs.forEach((spec, i) => {
      charts.current[i]?.setData(data.x, spec);
    });
  }, [specs, data]);

  useEffect(() => {
    const source = props.view;
    const follow = (): void => {
      for (const chart of charts.current) chart.setView(source.get());
    };
    follow();
    return source.subscribe(follow);
  }, [props.view]);

  useEffect(() => {
    for (const chart of charts.current) chart.setPlayhead(props.frame);
  }, [props.frame]);

  return <div className="curves" ref={host} data-testid="curves" data-per-frame={data.perFrame ? "1" : "0"} data-points={data.x.length} />;
}
