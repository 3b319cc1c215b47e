// The video's tiers, managed: hide or show a lane (kept in the browser), rename an expert tier,
// and delete one after a confirmation, with an undo (a deleted tier keeps its history, and
// restoring its last version brings it back). Method tiers belong to their analyses.
import { useState } from "react";
import { api, errorText, type Tier } from "../api/client";

export function TiersPanel(props: {
  tiers: readonly Tier[];
  hidden: ReadonlySet<number>;
  mayEdit: boolean;
  onHide: (id: number, hidden: boolean) => void;
  onChanged: () => void;
}): React.JSX.Element {
  const [renaming, setRenaming] = useState<{ id: number; name: string } | null>(null);
  const [confirming, setConfirming] = useState<number | null>(null);
  const [notice, setNotice] = useState<{ text: string; undo?: () => void } | null>(null);
  const say = (text: string, undo?: () => void): void => setNotice({ text, undo });

  const rename = async (tier: Tier, name: string): Promise<void> => {
    const trimmed = name.trim();
    setRenaming(null);
    if (!trimmed || trimmed === tier.name) return;
    const { error } = await api.PUT("/api/tiers/{tier_id}", {
      params: { path: { tier_id: tier.id } },
      body: { version: tier.version, segments: tier.segments.map(({ start_frame, end_frame, label }) => ({ start_frame, end_frame, label })), name: trimmed },
    });
    if (error) say(`Renaming ${tier.name}: ${errorText(error)}`);
    props.onChanged();
  };

  const remove = async (tier: Tier): Promise<void> => {
    setConfirming(null);
    const { error } = await api.DELETE("/api/tiers/{tier_id}", { params: { path: { tier_id: tier.id }, query: { version: tier.version } } });
    if (error) {
      say(`Deleting ${tier.name}: ${errorText(error)}`);
      return;
    }
    props.onChanged();
    say(`Deleted ${tier.name}.`, () => {
      // Its last version again: the delete made version + 1.
      void api
        .POST("/api/tiers/{tier_id}/restore", { params: { path: { tier_id: tier.id } }, body: { to_version: tier.version, version: tier.version + 1 } })
        .then(({ error: refused }) => {
          say(refused ? `Restoring ${tier.name}: ${errorText(refused)}` : `Restored ${tier.name}.`);
          props.onChanged();
        });
    });
  };

  return (
    // Folded by default: open, it would push the timeline below the frame.
    <details className="tiers panel" data-testid="tiers">
      <summary>Tiers ({props.tiers.length})</summary>
      <ul>
        {props.tiers.map((t) => (
          <li key={t.id} data-testid="tier-row">
            <label className="small" title="show or hide its lane">
              <input type="checkbox" checked={!props.hidden.has(t.id)} onChange={(e) => props.onHide(t.id, !e.target.checked)} aria-label={`show ${t.name}`} />
            </label>
            {renaming?.id === t.id ? (
              <form
                onSubmit={(e) => {
                  e.preventDefault();
                  void rename(t, renaming.name);
                }}
              >
                <input
                  value={renaming.name}
                  onChange={(e) => setRenaming({ id: t.id, name: e.target.value })}
                  onBlur={() => setRenaming(null)}
                  onKeyDown={(e) => e.key === "Escape" && setRenaming(null)}
                  aria-label={`new name for ${t.name}`}
                  maxLength={200}
                  autoFocus
                />
              </form>
            ) : (
              <span className={`name ${t.kind}`}>{t.name}</span>
            )}
            <span className="muted small">
              {t.kind} · {t.segments.length} segment{t.segments.length === 1 ? "" : "s"}
            </span>
            {t.kind === "expert" && props.mayEdit && confirming !== t.id && (
              <>
                <button type="button" className="link small" onClick={() => setRenaming({ id: t.id, name: t.name })} aria-label={`rename ${t.name}`}>
                  rename
                </button>
                <button type="button" className="link small" onClick={() => setConfirming(t.id)} aria-label={`delete ${t.name}`}>
                  delete
                </button>
              </>
            )}
            {confirming === t.id && (
              <span className="confirm small" role="alert">
                Delete {t.name}?{" "}
                <button type="button" onClick={() => void remove(t)}>
                  Delete
                </button>{" "}
                <button type="button" onClick={() => setConfirming(null)}>
                  Keep
                </button>
              </span>
            )}
          </li>
        ))}
      </ul>
      {notice && (
        <p className="small" role="status" data-testid="tiers-notice">
          {notice.text}{" "}
          {notice.undo && (
            <button
              type="button"
              onClick={() => {
                const undo = notice.undo;
                setNotice(null);
                undo?.();
              }}
            >
              Undo
            </button>
          )}
        </p>
      )}
    </details>
  );
}
