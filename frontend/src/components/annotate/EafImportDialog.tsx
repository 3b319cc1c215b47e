// Import an ELAN file: preview its tiers, choose which to bring in and what their values mean
// as phases (an expert may have written "spin", "dive", "pull-out"). Nothing is stored until
// Import; the whole document is kept so an export gives it back with the edits.
import { useEffect, useMemo, useState } from "react";
import { csrfHeaders, errorText, noticeSignedOut, type Schemas, type Tier } from "../../api/client";
import { PHASE_COLOURS } from "../../lib/colormap";
import { toggled } from "../../lib/sets";

type Preview = Schemas["PreviewOut"];
const KEEP = "(keep)";
const LEAVE_OUT = "(leave out)";
const PHASES = Object.keys(PHASE_COLOURS);

async function post<T>(url: string, form: FormData): Promise<T> {
  const response = await fetch(url, { method: "POST", body: form, headers: csrfHeaders() });
  noticeSignedOut(response.status, url);
  const body: unknown = await response.json().catch(() => null);
  if (!response.ok) throw new Error(errorText(body, `${response.status} ${response.statusText}`));
  return body as T;
}

export function EafImportDialog(props: {
  videoId: number;
  file: File;
  onImported: (tiers: Tier[], skipped: Record<string, string>, notes: Record<string, string>) => void;
  onClose: () => void;
}): React.JSX.Element {
  const { videoId, file } = props;
  const [preview, setPreview] = useState<Preview | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [chosen, setChosen] = useState<Set<string>>(new Set());
  const [mapping, setMapping] = useState<Record<string, string>>({});
  const [busy, setBusy] = useState(false);

  useEffect(() => {
    const form = new FormData();
    form.append("file", file, file.name);
    let live = true;
    post<Preview>(`/api/videos/${videoId}/eaf/preview`, form).then(
      (p) => {
        if (!live) return;
        setPreview(p);
        const usable = p.tiers.filter((t) => t.problem === null && Object.keys(t.values).length > 0);
        // Only tiers whose every value is, or means, a phase: a transcription is never imported
        // by default (the expert may still tick it).
        const phaseLike = usable.filter((t) => Object.keys(t.values).every((v) => PHASES.includes(v) || v in t.suggested));
        setChosen(new Set(phaseLike.map((t) => t.name)));
        const suggested: Record<string, string> = {};
        for (const t of p.tiers) for (const [value, phase] of Object.entries(t.suggested)) suggested[value] = phase;
        setMapping(suggested);
      },
      (e: Error) => live && setError(e.message),
    );
    return () => {
      live = false;
    };
  }, [videoId, file]);

  // The values of the chosen tiers, with how often each occurs.
  const values = useMemo(() => {
    const out = new Map<string, number>();
    for (const t of preview?.tiers ?? []) {
      if (!chosen.has(t.name)) continue;
      for (const [v, n] of Object.entries(t.values)) out.set(v, (out.get(v) ?? 0) + n);
    }
    return [...out.entries()].sort((a, b) => b[1] - a[1]);
  }, [preview, chosen]);

  const toggle = (name: string): void =>
    setChosen((c) => toggled(c, name));

  const submit = (e: React.FormEvent): void => {
    e.preventDefault();
    const form = new FormData();
    form.append("file", file, file.name);
    form.append("tiers", JSON.stringify([...chosen]));
    const used: Record<string, string> = {};
    for (const [v] of values) {
      const target = mapping[v];
      if (target && target !== KEEP) used[v] = target === LEAVE_OUT ? "" : target;
    }
    form.append("mapping", JSON.stringify(used));
    setBusy(true);
    post<{ imported: Tier[]; skipped: Record<string, string>; notes?: Record<string, string> }>(`/api/videos/${videoId}/eaf`, form).then(
      (r) => props.onImported(r.imported, r.skipped, r.notes ?? {}),
      (err: Error) => {
        setError(err.message);
        setBusy(false);
      },
    );
  };

  return (
    <div className="modal" role="dialog" aria-label="import ELAN file" onClick={props.onClose}>
      <form className="panel eaf-import" onClick={(e) => e.stopPropagation()} onSubmit={submit}>
        <h2>Import {file.name}</h2>
        {error && (
          <p className="error" role="alert">
            {error}
          </p>
        )}
        {preview === null ? (
          !error && <p className="muted">Reading…</p>
        ) : (
          <>
            <p className="muted small">
              EAF {preview.version} · {preview.tiers.length} tiers · media {preview.media.map((m) => m.RELATIVE_MEDIA_URL ?? m.MEDIA_URL).join(", ") || "none"}
            </p>
            <table className="eaf-tiers">
              <thead>
                <tr>
                  <th />
                  <th>tier</th>
                  <th>annotations</th>
                  <th>values</th>
                  <th>annotator</th>
                </tr>
              </thead>
              <tbody>
                {preview.tiers.map((t) => (
                  <tr key={t.name} className={t.problem ? "muted" : ""}>
                    <td>
                      <input
                        type="checkbox"
                        aria-label={`import tier ${t.name}`}
                        checked={chosen.has(t.name)}
                        disabled={t.problem !== null}
                        onChange={() => toggle(t.name)}
                      />
                    </td>
                    <td>
                      {t.name}
                      {t.parent && <span className="muted small"> (under {t.parent})</span>}
                    </td>
                    <td>
                      {t.annotations}
                      {(t.outside ?? 0) > 0 && (
                        <span className="warning small" data-testid="outside">
                          {" "}
                          ({t.outside} outside the video: left out)
                        </span>
                      )}
                      {(t.cut ?? 0) > 0 && <span className="muted small"> ({t.cut} cut at the video's ends)</span>}
                    </td>
                    <td className="small">
                      {t.problem ?? Object.keys(t.values).slice(0, 6).join(", ")}
                      {!t.problem && Object.keys(t.values).length > 6 && " …"}
                      {t.vocabulary && <span className="muted"> (vocabulary: {t.vocabulary.join(", ")})</span>}
                    </td>
                    <td>{t.annotator ?? ""}</td>
                  </tr>
                ))}
              </tbody>
            </table>
            {values.length > 0 && (
              <>
                <h3>What the values mean</h3>
                <div className="value-map">
                  {values.slice(0, 40).map(([v, n]) => (
                    <label key={v}>
                      <span>
                        {v} <span className="muted small">×{n}</span>
                      </span>
                      <select aria-label={`map ${v}`} value={mapping[v] ?? KEEP} onChange={(e) => setMapping((m) => ({ ...m, [v]: e.target.value }))}>
                        <option value={KEEP}>keep as “{v}”</option>
                        {PHASES.map((p) => (
                          <option key={p} value={p}>
                            {p}
                          </option>
                        ))}
                        <option value={LEAVE_OUT}>leave out</option>
                      </select>
                    </label>
                  ))}
                </div>
              </>
            )}
          </>
        )}
        <div className="buttons">
          <button type="button" onClick={props.onClose}>
            Cancel
          </button>
          <button type="submit" className="primary" disabled={busy || chosen.size === 0}>
            Import {chosen.size} tier{chosen.size === 1 ? "" : "s"}
          </button>
        </div>
      </form>
    </div>
  );
}
