// A new expert tier: a name, its annotator, and where it starts (empty, or a copy of any tier).
import { useState } from "react";
import { api, must, type Tier } from "../../api/client";

export function NewTierDialog(props: { videoId: number; tiers: readonly Tier[]; onCreated: (tier: Tier) => void; onClose: () => void }): React.JSX.Element {
  const [name, setName] = useState(() => {
    const taken = new Set(props.tiers.map((t) => t.name));
    let n = 1;
    while (taken.has(n === 1 ? "expert" : `expert ${n}`)) n += 1;
    return n === 1 ? "expert" : `expert ${n}`;
  });
  const [annotator, setAnnotator] = useState("");
  // Empty by default: an expert who starts from the method's answer is anchored to it; a
  // copy is there to choose.
  const [copy, setCopy] = useState<string>("");
  const [error, setError] = useState<string | null>(null);
  const create = (e: React.FormEvent): void => {
    e.preventDefault();
    must(
      api.POST("/api/videos/{video_id}/tiers", {
        params: { path: { video_id: props.videoId } },
        body: { name: name.trim(), annotator: annotator.trim() || null, copy_from: copy ? Number(copy) : null },
      }),
    ).then(props.onCreated, (err: Error) => setError(err.message));
  };
  return (
    <div className="modal" role="dialog" aria-label="new tier" onClick={props.onClose}>
      <form className="panel new-tier" onClick={(e) => e.stopPropagation()} onSubmit={create}>
        <h2>New tier</h2>
        <label>
          name <input value={name} onChange={(e) => setName(e.target.value)} required maxLength={200} autoFocus aria-label="tier name" />
        </label>
        <label>
          annotator <input value={annotator} onChange={(e) => setAnnotator(e.target.value)} maxLength={200} placeholder="who segments it" aria-label="annotator" />
        </label>
        <label>
          start from{" "}
          <select value={copy} onChange={(e) => setCopy(e.target.value)} aria-label="start from">
            <option value="">empty</option>
            {props.tiers.map((t) => (
              <option key={t.id} value={t.id}>
                a copy of {t.kind === "method" ? "the method's" : ""} {t.name}
              </option>
            ))}
          </select>
        </label>
        {error && (
          <p className="error" role="alert">
            {error}
          </p>
        )}
        <div className="buttons">
          <button type="button" onClick={props.onClose}>
            Cancel
          </button>
          <button type="submit" className="primary">
            Create and edit
          </button>
        </div>
      </form>
    </div>
  );
}
