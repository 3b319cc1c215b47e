// Read-only links to this flight's debrief: made for a number of days, shown once, listed with
// who made them and when they were last opened, revocable.
import { useCallback, useEffect, useState } from "react";
import { api, errorText, must, type Share } from "../../api/client";
import { ShownOnce } from "../account/TokenList";

export function SharePanel(props: { videoId: number }): React.JSX.Element {
  const [shares, setShares] = useState<Share[]>([]);
  const [days, setDays] = useState(7);
  const [made, setMade] = useState<string | null>(null);
  const [error, setError] = useState<string | null>(null);
  const path = { params: { path: { video_id: props.videoId } } };
  const load = useCallback(() => {
    must(api.GET("/api/videos/{video_id}/shares", { params: { path: { video_id: props.videoId } } })).then(setShares, (e: Error) =>
      setError(e.message),
    );
  }, [props.videoId]);
  useEffect(load, [load]);
  const create = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    const { data, error: refused } = await api.POST("/api/videos/{video_id}/shares", { ...path, body: { days } });
    if (!data) return setError(errorText(refused));
    setMade(data.url);
    load();
  };
  const revoke = async (share: Share): Promise<void> => {
    const { error: refused } = await api.DELETE("/api/shares/{share_id}", { params: { path: { share_id: share.id } } });
    if (refused !== undefined) setError(errorText(refused));
    load();
  };
  const now = new Date().toISOString();
  return (
    <section className="panel shares" aria-label="share links">
      <h2>Share with the student</h2>
      <p className="muted">A link opens this debrief and its review page without an account, reads nothing else and changes nothing.</p>
      <form className="toolbar" onSubmit={(e) => void create(e)} aria-label="new share link">
        <label>
          valid for
          <input type="number" min={1} max={90} value={days} onChange={(e) => setDays(Number(e.target.value))} aria-label="days valid" /> days
        </label>
        <button type="submit">Make a link</button>
      </form>
      {made && <ShownOnce label="The link" secret={made} onDone={() => setMade(null)} />}
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      <ul className="share-list">
        {shares.map((s) => {
          const state = s.revoked_at ? "revoked" : s.expires_at < now ? "expired" : "open";
          return (
            <li key={s.id} data-testid={`share-${s.id}`}>
              <code>{s.prefix}…</code> by {s.created_by} on {s.created_at.slice(0, 10)}, until {s.expires_at.slice(0, 16).replace("T", " ")}:{" "}
              <strong>{state}</strong>, opened {s.uses} time{s.uses === 1 ? "" : "s"}
              {s.last_used_at ? ` (last ${s.last_used_at.slice(0, 16).replace("T", " ")})` : ""}
              {state === "open" && (
                <button type="button" onClick={() => void revoke(s)}>
                  Revoke
                </button>
              )}
            </li>
          );
        })}
      </ul>
    </section>
  );
}
