// The video's tiers, managed: hide or show a lane and move it up or down (both kept in the
// browser), rename an expert tier, mark one as the video's reference (locked against edits
// until unmarked), and delete one after a confirmation, with an undo (a deleted tier keeps its
// history, and restoring its last version brings it back). Method tiers belong to their
// analyses and stay first.
import { useState } from "react";
import { api, errorText, type Tier } from "../api/client";

export function TiersPanel(props: {
  /** In lane order. */
  tiers: readonly Tier[];
  hidden: ReadonlySet<number>;
  mayEdit: boolean;
  onHide: (id: number, hidden: boolean) => void;
  /** Move an expert tier's lane `delta` places among the expert tiers. */
  onMove: (id: number, delta: number) => void;
  onChanged: () => void;
}): React.JSX.Element {
  const [renaming, setRenaming] = useState<{ id: number; name: string } | null>(null);
  const [confirming, setConfirming] = useState<number | null>(null);
  const [notice, setNotice] = useState<{ text: string; undo?: () => void } | null>(null);
  const say = (text: string, undo?: () => void): void => setNotice({ text, undo });
  const firstExpert = props.tiers.findIndex((t) => t.kind === "expert");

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

  const markReference = async (tier: Tier, reference: boolean): Promise<void> => {
    const { error } = await api.PUT("/api/tiers/{tier_id}/reference", {
      params: { path: { tier_id: tier.id } },
      body: { version: tier.version, reference },
    });
    say(error ? `Marking ${tier.name}: ${errorText(error)}` : reference ? `${tier.name} is the reference, locked against edits.` : `${tier.name} can be edited again.`);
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
        {props.tiers.map((t, i) => (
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
              {t.reference && " · reference, locked"}
            </span>
            {t.kind === "expert" && (
              <span className="order">
                <button type="button" className="link small" onClick={() => props.onMove(t.id, -1)} disabled={i === firstExpert} aria-label={`move ${t.name} up`} title="move the lane up">
                  ↑
                </button>
                <button type="button" className="link small" onClick={() => props.onMove(t.id, 1)} disabled={i === props.tiers.length - 1} aria-label={`move ${t.name} down`} title="move the lane down">
                  ↓
                </button>
              </span>
            )}
            {t.kind === "expert" && props.mayEdit && confirming !== t.id && (
              <>
                <label className="small" title="the video's reference: the truth agreement falls back to, locked against edits">
                  <input type="checkbox" checked={t.reference} onChange={(e) => void markReference(t, e.target.checked)} aria-label={`${t.name} is the reference`} /> reference
                </label>
                {!t.reference && (
                  <>
                    <button type="button" className="link small" onClick={() => setRenaming({ id: t.id, name: t.name })} aria-label={`rename ${t.name}`}>
                      rename
                    </button>
                    <button type="button" className="link small" onClick={() => setConfirming(t.id)} aria-label={`delete ${t.name}`}>
                      delete
                    </button>
                  </>
                )}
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
