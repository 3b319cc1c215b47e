// The spins of the flight under review: one row per episode with its summary; a click jumps
// to it and zooms the timeline to it (the same as `,` `.` and `z`).
import { useEffect, useState } from "react";
import { api, type Episode, type Summary } from "../api/client";
import { PHASE_COLOURS } from "../lib/colormap";
import { describeSpin, episodeAt, howTurnsWereRead } from "../lib/episodes";

/** The summary of a finished analysis (null while it loads or without one). */
export function useSummary(analysisId: number | null, done: boolean): Summary | null {
  const [summary, setSummary] = useState<Summary | null>(null);
  useEffect(() => {
    setSummary(null);
    if (analysisId === null || !done) return;
    let live = true;
    void api.GET("/api/analyses/{analysis_id}/summary", { params: { path: { analysis_id: analysisId } } }).then(({ data }) => {
      if (live && data) setSummary(data);
    });
    return () => {
      live = false;
    };
  }, [analysisId, done]);
  return summary;
}

function clock(seconds: number): string {
  const m = Math.floor(seconds / 60);
  return `${m}:${(seconds - m * 60).toFixed(1).padStart(4, "0")}`;
}

export function EpisodesPanel(props: { summary: Summary | null; playhead: number; onJump: (episode: Episode) => void }): React.JSX.Element | null {
  const { summary } = props;
  if (summary === null) return null;
  const current = episodeAt(summary.episodes, props.playhead);
  return (
    <section className="panel episodes" data-testid="episodes">
      <h3>
        Spins <span className="muted small">{summary.spins === 0 ? "none found" : `${summary.spins} in this flight · , . to step, z to zoom`}</span>
      </h3>
      {summary.spins === 0 ? (
        <p className="muted" data-testid="no-spin">
          No spin found: the method labels no phase in this video.
        </p>
      ) : (
        <ol>
          {summary.episodes.map((e, i) => (
            <li key={e.start_frame} className={i === current ? "current" : undefined}>
              <button type="button" data-testid="episode" onClick={() => props.onJump(e)} aria-current={i === current ? "true" : undefined}>
                <b>Spin {i + 1}</b> {clock(e.start_s)}–{clock(e.end_s)} ·{" "}
                <span title={howTurnsWereRead(e)} data-testid="episode-turns">
                  {describeSpin(e)}
                </span>
                <span className="phase-times">
                  {Object.entries(e.phase_durations_s).map(([phase, s]) => (
                    <span key={phase} className="phase-chip" style={{ borderColor: PHASE_COLOURS[phase] ?? "#888" }}>
                      {phase} {s.toFixed(1)} s
                    </span>
                  ))}
                </span>
              </button>
            </li>
          ))}
        </ol>
      )}
    </section>
  );
}
