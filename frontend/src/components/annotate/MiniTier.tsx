// A tier drawn small: its segments as coloured runs across the whole video (for history and conflicts).
import { labelColour } from "../../lib/colormap";
import type { Seg } from "../../lib/segments";

export function MiniTier(props: { segments: readonly Seg[]; total: number; label?: string }): React.JSX.Element {
  const total = Math.max(props.total, 1);
  return (
    <div className="mini-tier" role="img" aria-label={props.label ?? `${props.segments.length} segments`}>
      {props.segments.map((s) => (
        <span
          key={`${s.start_frame}-${s.label}`}
          title={`${s.label}: f ${s.start_frame}–${s.end_frame}`}
          style={{ left: `${(100 * s.start_frame) / total}%`, width: `${(100 * (s.end_frame - s.start_frame)) / total}%`, background: labelColour(s.label) }}
        />
      ))}
    </div>
  );
}

/** Segments as text: "rotation f 0–90 · diving f 90–150". */
export function segmentText(segments: readonly Seg[]): string {
  if (segments.length === 0) return "no segments";
  return segments.map((s) => `${s.label} f ${s.start_frame}–${s.end_frame}`).join(" · ");
}
