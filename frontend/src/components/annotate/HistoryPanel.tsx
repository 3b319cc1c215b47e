// A tier's history: every version with who and when, drawn small; any one can be restored
// (which makes it the newest version: nothing in between is lost).
import { useEffect, useState } from "react";
import { api, must, type Schemas, type Tier } from "../../api/client";
import type { Seg } from "../../lib/segments";
import { MiniTier } from "./MiniTier";

type Version = Schemas["HistoryOut"];

function segmentsOf(state: Record<string, unknown>): Seg[] {
  const raw = state.segments as [number, number, string][] | undefined;
  return (raw ?? []).map(([start_frame, end_frame, label]) => ({ start_frame, end_frame, label }));
}

export function HistoryPanel(props: { tier: Tier; total: number; onRestored: (tier: Tier) => void; onClose: () => void }): React.JSX.Element {
  const { tier } = props;
  const [versions, setVersions] = useState<Version[] | null>(null);
  const [error, setError] = useState<string | null>(null);
  // biome-ignore lint/correctness/useExhaustiveDependencies: a new version of the tier is a new history to fetch
  useEffect(() => {
    let live = true;
    must(api.GET("/api/tiers/{tier_id}/history", { params: { path: { tier_id: tier.id } } })).then(
      (v) => live && setVersions([...v].reverse()),
      (e: Error) => live && setError(e.message),
    );
    return () => {
      live = false;
    };
  }, [tier.id, tier.version]);
  const restore = (to: number): void => {
    must(api.POST("/api/tiers/{tier_id}/restore", { params: { path: { tier_id: tier.id } }, body: { to_version: to, version: tier.version } })).then(
      props.onRestored,
      (e: Error) => setError(e.message),
    );
  };
  return (
    <div className="modal" role="dialog" aria-label="tier history" onClick={props.onClose}>
      <div className="panel history" onClick={(e) => e.stopPropagation()}>
        <h2>History of “{tier.name}”</h2>
        {error && (
          <p className="error" role="alert">
            {error}
          </p>
        )}
        {versions === null ? (
          <p className="muted">Loading…</p>
        ) : (
          <ol className="versions">
            {versions.map((v) => (
              <li key={v.id} data-testid={`version-${v.version}`}>
                <span className="who">
                  v{v.version} · {v.action} · {v.author} · {v.at.slice(0, 19).replace("T", " ")}
                </span>
                <MiniTier segments={segmentsOf(v.after)} total={props.total} label={`version ${v.version}`} />
                {v.version === tier.version ? (
                  <span className="muted small">current</span>
                ) : (
                  <button type="button" onClick={() => restore(v.version)}>
                    Restore v{v.version}
                  </button>
                )}
              </li>
            ))}
          </ol>
        )}
        <div className="buttons">
          <button type="button" onClick={props.onClose} autoFocus>
            Close
          </button>
        </div>
      </div>
    </div>
  );
}
