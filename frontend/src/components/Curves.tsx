// Curves over the whole video, synchronised with the playhead and the timeline's view:
// HS(A_R), HS(A_T) with T and T + dead band (Figure 14); the image rotation rate and downward
// rate with their thresholds (the default 'motion' rules) beside the camera's own spin rate;
// the brightness drift and sway with theirs; matched and kept keypoints (Figure 15).
import { useEffect, useRef } from "react";
import type { RecordField } from "../api/client";
import { clipAt, MAX_RATE_DEG_S } from "../lib/clip";
import type { View } from "../lib/timeline-math";
import { CurvesChart, type CurvesSpec } from "./CurvesChart";
import { metrics, record } from "./metrics";

export type Columns = Partial<Record<RecordField, (number | boolean | string | null)[]>>;
/** The camera's own gyroscope rate per frame from `start` (the file's motion track). */
export interface Gyro {
  readonly start: number;
  readonly rates: readonly (number | null)[];
}

/** Each chart's height: with its legend line below, one chart fills the curves panel's default height. */
const CHART_PX = 124;

const num = (values: Columns[RecordField] | undefined): (number | null)[] =>
  (values ?? []).map((v) => (typeof v === "number" && Number.isFinite(v) ? v : null));

/** The three charts' series and thresholds from the per-frame columns and the analysis params. */
export function curveSpecs(columns: Columns, params: Record<string, unknown>, fps: number, gyro: Gyro | null = null): CurvesSpec[] {
  const p = (name: string): number => Number(params[name] ?? Number.NaN);
  const height = p("process_height");
  const downRate = num(columns.shift_down_px).map((v) => (v === null ? null : (v * fps) / height));
  const rate = clipAt(num(columns.rotation_deg_s).map((v) => (v === null ? null : Math.abs(v))), MAX_RATE_DEG_S);
  const camera = clipAt(num(columns.camera_rate_deg_s), MAX_RATE_DEG_S);
  const clipped = rate.clipped.map((v, i) => v ?? camera.clipped[i] ?? null);
  const gyroRates = gyro && num(columns.frame).map((f) => (f === null ? null : (gyro.rates[f - gyro.start] ?? null)));
  return [
    {
      axes: [{ scale: "hs", label: "spread HS", side: "left" }],
      series: [
        { label: "HS(A_R)", values: num(columns.hs_r), colour: "#f97316", scale: "hs" },
        { label: "HS(A_T)", values: num(columns.hs_t), colour: "#60a5fa", scale: "hs" },
      ],
      thresholds: [
        { value: p("t_r"), label: "T_R", colour: "#f97316", dashed: false, scale: "hs" },
        { value: p("t_r") + p("dead_r"), label: "T_R + Δ_R", colour: "#f97316", dashed: true, scale: "hs" },
        { value: p("t_t"), label: "T_T", colour: "#60a5fa", dashed: false, scale: "hs" },
        { value: p("t_t") + p("dead_t"), label: "T_T + Δ_T", colour: "#60a5fa", dashed: true, scale: "hs" },
      ],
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
    },
    {
      // The low-texture cues, read where no ground moves measurably (pipeline/profile.py, flow.py).
      axes: [
        { scale: "drift", label: "drift fh/s", side: "left" },
        { scale: "turn", label: "turn °/s", side: "right" },
      ],
      series: [
        { label: "rows sliding down fh/s", values: num(columns.profile_down_fh_s), colour: "#2dd4bf", scale: "drift" },
        { label: "columns swaying fh/s", values: num(columns.profile_sway_fh_s), colour: "#f472b6", scale: "drift" },
        { label: "flow sliding down fh/s", values: num(columns.flow_down_fh_s), colour: "#38bdf8", scale: "drift" },
        { label: "turn °/s", values: num(columns.flow_turn_deg_s), colour: "#fb923c", scale: "turn" },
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
        { label: "keypoints", values: num(columns.keypoints), colour: "#a78bfa", scale: "count" },
        { label: "matches", values: num(columns.matches), colour: "#94a3b8", scale: "count" },
        { label: "kept", values: num(columns.kept), colour: "#4ade80", scale: "count" },
      ],
      thresholds: [],
    },
  ];
}

export function Curves(props: {
  columns: Columns;
  gyro?: Gyro | null;
  params: Record<string, unknown>;
  fps: number;
  frame: number;
  view: View;
  onSeek: (frame: number) => void;
}): React.JSX.Element {
  const host = useRef<HTMLDivElement>(null);
  const charts = useRef<CurvesChart[]>([]);
  const onSeek = useRef(props.onSeek);
  onSeek.current = props.onSeek;
  const { columns, params, fps } = props;
  const gyro = props.gyro ?? null;

  useEffect(() => {
    const element = host.current;
    if (!element) return;
    const began = performance.now();
    const frames = num(columns.frame).map((v) => v ?? 0);
    charts.current = curveSpecs(columns, params, fps, gyro).map((spec) => {
      const box = document.createElement("div");
      box.className = "curve";
      element.appendChild(box);
      return new CurvesChart(box, frames, spec, CHART_PX, (f) => onSeek.current(f));
    });
    record(metrics.curvesMs, performance.now() - began);
    return () => {
      for (const chart of charts.current) chart.dispose();
      charts.current = [];
      element.replaceChildren();
    };
  }, [columns, params, fps, gyro]);

  // biome-ignore lint/correctness/useExhaustiveDependencies: new charts (new columns) take the view too
  useEffect(() => {
    for (const chart of charts.current) chart.setView(props.view);
  }, [props.view, columns]);

  // biome-ignore lint/correctness/useExhaustiveDependencies: new charts (new columns) take the playhead too
  useEffect(() => {
    for (const chart of charts.current) chart.setPlayhead(props.frame);
  }, [props.frame, columns]);

  return <div className="curves" ref={host} data-testid="curves" />;
}
