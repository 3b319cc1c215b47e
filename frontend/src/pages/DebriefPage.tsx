// The instructor's debrief of one flight: the brief against what was flown, spin by spin,
// with the key moments, the comments and marks, the sign-off, the report and share links.
// A student (or a share link's guest) sees the same, read only.
import { useCallback, useEffect, useState } from "react";
import { api, type Debrief, errorText, must } from "../api/client";
import { useMe } from "../components/account/SessionContext";
import { FlightForm } from "../components/debrief/FlightForm";
import { SharePanel } from "../components/debrief/SharePanel";
import { SpinCard } from "../components/debrief/SpinCard";
import { clock } from "../lib/debrief";
import { can } from "../lib/perms";
import { reviewHref } from "../lib/route";

export function DebriefPage(props: { videoId: number }): React.JSX.Element {
  const me = useMe();
  const [debrief, setDebrief] = useState<Debrief | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [mark, setMark] = useState<{ frame: number; name: string; text: string } | null>(null);
  const [busy, setBusy] = useState(false);
  const teaches = can(me, "teach");
  const load = useCallback(() => {
    must(api.GET("/api/videos/{video_id}/debrief", { params: { path: { video_id: props.videoId } } })).then(setDebrief, (e: Error) =>
      setError(e.message),
    );
  }, [props.videoId]);
  useEffect(load, [load]);
  const sign = async (): Promise<void> => {
    setBusy(true);
    const { error: refused } = await api.POST("/api/videos/{video_id}/signoff", { params: { path: { video_id: props.videoId } } });
    setBusy(false);
    if (refused !== undefined) return setError(errorText(refused));
    load();
  };
  const saveMark = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    if (!mark) return;
    const { error: refused } = await api.POST("/api/videos/{video_id}/comments", {
      params: { path: { video_id: props.videoId } },
      body: { frame: mark.frame, mark: mark.name.trim() || null, text: mark.text.trim() || mark.name.trim() },
    });
    if (refused !== undefined) return setError(errorText(refused)); // the mark stays in the form
    setMark(null);
    load();
  };
  if (!debrief) return <section className="debrief">{error ? <p className="error">{error}</p> : <p className="muted">Loading…</p>}</section>;
  const { flight, signoff } = debrief;
  return (
    <section className="debrief" aria-label="debrief">
      <header className="debrief-head">
        <h1>Debrief: {debrief.title}</h1>
        <nav className="buttons">
          <a href={reviewHref(debrief.video_id)}>Review</a>
          <a href={`/api/flights/${debrief.video_id}/report.pdf`} download>
            Report (PDF)
          </a>
          <a href={`/api/flights/${debrief.video_id}/report.html`} target="_blank" rel="noreferrer">
            Report (page)
          </a>
        </nav>
      </header>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {flight ? (
        <p className="flight-line">
          <strong>{flight.student}</strong> flew <strong>{flight.exercise || "an exercise"}</strong> on {flight.flown_on}
          {flight.aircraft ? ` in ${flight.aircraft}` : ""}
          {flight.instructor ? `, with ${flight.instructor}` : ""}.
        </p>
      ) : (
        <p className="muted">This video is nobody's flight yet{teaches ? ": say whose it is and what was briefed." : "."}</p>
      )}
      {teaches && (
        <details className="panel" open={!flight}>
          <summary>Flight and brief</summary>
          <FlightForm key={flight?.updated_at ?? "new"} videoId={debrief.video_id} flight={flight} onSaved={load} />
        </details>
      )}
      <section className={`panel signoff${signoff?.changed_since_signed ? " changed" : ""}`} aria-label="sign-off">
        {signoff ? (
          <p data-testid="signoff-state">
            Signed by <strong>{signoff.signed_by}</strong> at {signoff.signed_at.replace("T", " ").slice(0, 16)}
            {signoff.changed_since_signed ? (
              <strong className="flag"> · changed since signed: {signoff.changes.join(", ")}</strong>
            ) : (
              " · unchanged since"
            )}
          </p>
        ) : (
          <p data-testid="signoff-state">Not signed.</p>
        )}
        {teaches && (
          <button type="button" onClick={() => void sign()} disabled={busy || debrief.analysis_id === null}>
            {signoff ? "Sign again" : "Sign the debrief"}
          </button>
        )}
      </section>
      {debrief.analysis_id === null && <p className="muted">The flight has not been analysed yet: open it in review to analyse.</p>}
      {debrief.analysis_id !== null && debrief.spins.length === 0 && <p>No spin found in this flight.</p>}
      <div className="spins">
        {debrief.spins.map((s) => (
          <SpinCard key={s.number} videoId={debrief.video_id} spin={s} onMark={can(me, "comment") ? (frame) => setMark({ frame, name: "", text: "" }) : undefined} />
        ))}
      </div>
      <section className="panel" aria-label="comments and marks">
        <h2>Comments and marks</h2>
        {mark && (
          <form className="mark-form" onSubmit={(e) => void saveMark(e)} aria-label="new mark">
            <label>
              at frame
              <input type="number" min={0} max={debrief.frame_count - 1} value={mark.frame} onChange={(e) => setMark({ ...mark, frame: Number(e.target.value) })} aria-label="mark frame" />
            </label>
            <label>
              mark
              <input value={mark.name} onChange={(e) => setMark({ ...mark, name: e.target.value })} placeholder="late opposite rudder" aria-label="mark name" maxLength={80} required />
            </label>
            <label className="wide">
              comment
              <input value={mark.text} onChange={(e) => setMark({ ...mark, text: e.target.value })} aria-label="mark comment" maxLength={4000} />
            </label>
            <button type="submit">Save the mark</button>
            <button type="button" onClick={() => setMark(null)}>
              Cancel
            </button>
          </form>
        )}
        {debrief.comments.length === 0 && <p className="muted">None yet.</p>}
        <ul className="comment-list">
          {debrief.comments.map((c) => (
            <li key={c.id} data-testid={`debrief-comment-${c.id}`}>
              <a href={reviewHref(debrief.video_id, c.frame)}>{clock(c.time_s)}</a> {c.mark && <span className="mark-chip">{c.mark}</span>} {c.text}{" "}
              <span className="muted">({c.author})</span>
            </li>
          ))}
        </ul>
      </section>
      {teaches && <SharePanel videoId={debrief.video_id} />}
    </section>
  );
}
