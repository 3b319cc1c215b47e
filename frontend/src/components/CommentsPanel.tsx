// Comments at frames of the video: listed in flight order, the one at or before the playhead
// marked; a click seeks there. `c` (or the button) writes one at the playhead.
import { useCallback, useEffect, useRef, useState } from "react";
import { api, errorText, must, type Schemas } from "../api/client";
import { currentComment } from "../lib/comments";
import { frameLabel, type Rate } from "../lib/format";
import { can, needs } from "../lib/perms";
import { useMe } from "./account/SessionContext";
import type { Mark } from "./TimelineCanvas";

type Comment = Schemas["CommentOut"];

export function CommentsPanel(props: {
  videoId: number;
  frame: number;
  rate: Rate;
  compose: number; // bumped by the `c` key: open the form at the playhead
  onSeek: (frame: number) => void;
  /** The marks among the comments (named moments), for the timeline. */
  onMarks?: (marks: readonly Mark[]) => void;
}): React.JSX.Element {
  const me = useMe();
  const [comments, setComments] = useState<Comment[]>([]);
  const [draft, setDraft] = useState<{ frame: number; text: string; id: number | null } | null>(null);
  const [error, setError] = useState<string | null>(null);
  const input = useRef<HTMLTextAreaElement>(null);
  const mayComment = can(me, "comment");
  const load = useCallback(() => {
    must(api.GET("/api/videos/{video_id}/comments", { params: { path: { video_id: props.videoId } } })).then(setComments, (e: Error) =>
      setError(e.message),
    );
  }, [props.videoId]);
  useEffect(load, [load]);
  const { onMarks } = props;
  useEffect(() => {
    onMarks?.(comments.filter((c) => c.mark).map((c) => ({ frame: c.frame, name: c.mark as string })));
  }, [comments, onMarks]);
  const frameRef = useRef(props.frame);
  frameRef.current = props.frame;
  useEffect(() => {
    if (props.compose === 0) return;
    if (!mayComment) {
      setError(`Comments: ${needs("comment")}.`);
      return;
    }
    setDraft({ frame: frameRef.current, text: "", id: null });
  }, [props.compose, mayComment]);
  // biome-ignore lint/correctness/useExhaustiveDependencies: focus when a draft opens or moves, not on every keystroke in it
  useEffect(() => {
    if (draft) input.current?.focus();
  }, [draft === null, draft?.id, draft?.frame]);

  const save = async (): Promise<void> => {
    if (!draft) return;
    const { error: refused } =
      draft.id === null
        ? await api.POST("/api/videos/{video_id}/comments", {
            params: { path: { video_id: props.videoId } },
            body: { frame: draft.frame, text: draft.text },
          })
        : await api.PATCH("/api/comments/{comment_id}", { params: { path: { comment_id: draft.id } }, body: { text: draft.text } });
    if (refused !== undefined) return setError(errorText(refused)); // the draft stays: nothing typed is lost
    setDraft(null);
    setError(null);
    load();
  };
  const remove = async (comment: Comment): Promise<void> => {
    if (!window.confirm(`Delete the comment at f ${comment.frame}?`)) return;
    const { error: refused } = await api.DELETE("/api/comments/{comment_id}", { params: { path: { comment_id: comment.id } } });
    if (refused !== undefined) setError(errorText(refused));
    load();
  };
  const current = currentComment(comments, props.frame);
  return (
    <section className="panel comments" aria-label="comments">
      <div className="toolbar">
        <h3>Comments</h3>
        <button
          type="button"
          onClick={() => (mayComment ? setDraft({ frame: props.frame, text: "", id: null }) : setError(`Comments: ${needs("comment")}.`))}
          title="comment at the playhead (c)"
          disabled={!mayComment}
        >
          Comment at f {props.frame}
        </button>
      </div>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {draft && (
        <form
          className="comment-form"
          onSubmit={(e) => {
            e.preventDefault();
            void save();
          }}
        >
          <label>
            at {frameLabel(draft.frame, props.rate)}
            <textarea
              ref={input}
              aria-label="comment text"
              value={draft.text}
              maxLength={4000}
              rows={3}
              onChange={(e) => setDraft({ ...draft, text: e.target.value })}
              onKeyDown={(e) => {
                if (e.key === "Enter" && !e.shiftKey) {
                  e.preventDefault();
                  void save();
                } else if (e.key === "Escape") {
                  e.preventDefault();
                  setDraft(null);
                }
              }}
            />
          </label>
          <div className="buttons">
            <span className="muted small">Enter saves, Shift+Enter a new line, Esc cancels</span>
            <button type="submit" disabled={!draft.text.trim()}>
              Save
            </button>
          </div>
        </form>
      )}
      {comments.length === 0 && !draft && <p className="muted">No comments yet.</p>}
      <ol className="comment-list">
        {comments.map((c) => (
          <li key={c.id} className={c.id === current ? "current" : ""} data-testid={`comment-${c.id}`}>
            <button type="button" className="link" onClick={() => props.onSeek(c.frame)} title="go to this frame">
              {frameLabel(c.frame, props.rate)}
            </button>{" "}
            <span className="muted">
              {c.author}
              {c.edited_at ? " (edited)" : ""}
            </span>
            <p>
              {c.mark && <span className="mark-chip">{c.mark}</span>} {c.text}
            </p>
            {me && (c.author === me.user.name || can(me, "delete")) && (
              <span className="buttons">
                {c.author === me.user.name && (
                  <button type="button" onClick={() => setDraft({ frame: c.frame, text: c.text, id: c.id })}>
                    Edit
                  </button>
                )}
                <button type="button" onClick={() => void remove(c)}>
                  Delete
                </button>
              </span>
            )}
          </li>
        ))}
      </ol>
    </section>
  );
}
