// The dataset page: agreement of every video, in the paper's Table 4 layout (groups x
// conditions x videos) when videos carry `group:` and `condition:` tags; sortable; CSV.
import { useEffect, useMemo, useState } from "react";
import { api, type Dataset, must, urls } from "../api/client";
import { formatScore } from "../lib/format";
import { reviewHref } from "../lib/route";
import { sortRows, table4 } from "../lib/table4";

type SortKey = "title" | "jaccard" | "rotation" | "diving" | "recovery";

export function DatasetPage(props: { truth: string | null; tag: string | null }): React.JSX.Element {
  const [truth, setTruth] = useState(props.truth ?? "human expert");
  const [pred, setPred] = useState("");
  const [data, setData] = useState<Dataset | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [sort, setSort] = useState<{ key: SortKey; descending: boolean }>({ key: "title", descending: false });
  useEffect(() => {
    let live = true;
    const query = { truth, ...(pred ? { pred } : {}), ...(props.tag ? { tag: props.tag } : {}) };
    must(api.GET("/api/agreement", { params: { query } })).then(
      (d) => {
        if (!live) return;
        setData(d as Dataset);
        setError(null);
      },
      (e: Error) => live && setError(e.message),
    );
    return () => {
      live = false;
    };
  }, [truth, pred, props.tag]);
  const grouped = useMemo(() => (data ? table4(data.rows) : null), [data]);
  const rows = useMemo(() => {
    if (!data) return [];
    const key = sort.key;
    return sortRows(data.rows, (r) => (key === "title" ? r.title : key === "jaccard" ? r.jaccard ?? null : r.per_phase[key] ?? null), sort.descending);
  }, [data, sort]);
  const header = (key: SortKey, label: string): React.JSX.Element => (
    <th>
      <button
        type="button"
        className="link"
        onClick={() => setSort((s) => ({ key, descending: s.key === key ? !s.descending : key !== "title" }))}
      >
        {label}
        {sort.key === key ? (sort.descending ? " ▼" : " ▲") : ""}
      </button>
    </th>
  );
  return (
    <section className="dataset">
      <div className="toolbar">
        <h1>Dataset agreement</h1>
        <label>
          truth tier <input value={truth} onChange={(e) => setTruth(e.target.value)} aria-label="truth tier name" />
        </label>
        <label>
          prediction tier <input value={pred} placeholder="latest method tier" onChange={(e) => setPred(e.target.value)} aria-label="prediction tier name" />
        </label>
        <a className="button" href={urls.agreementCsv(truth, pred || null, props.tag)} download>
          Download CSV
        </a>
      </div>
      {error && <p className="error">{error}</p>}
      {data && (
        <p className="summary" data-testid="dataset-summary">
          {data.rows.length} videos · mean Jaccard <strong>{formatScore(data.mean)}</strong> · minimum <strong>{formatScore(data.minimum)}</strong>
        </p>
      )}
      {grouped && (
        <table className="table4" data-testid="table4">
          <thead>
            <tr>
              <th>group</th>
              <th>condition</th>
              <th>videos</th>
              <th>condition mean</th>
              <th>group mean</th>
              <th>group min</th>
            </tr>
          </thead>
          <tbody>
            {grouped.flatMap((g) =>
              g.conditions.map((c, i) => (
                <tr key={`${g.group}/${c.condition}`}>
                  {i === 0 && <th rowSpan={g.conditions.length}>{g.group}</th>}
                  <td>{c.condition}</td>
                  <td>
                    {c.videos.map((v) => (
                      <a key={v.video_id} href={reviewHref(v.video_id)} className="cell" title={v.title}>
                        {formatScore(v.jaccard)}
                      </a>
                    ))}
                  </td>
                  <td>{formatScore(c.mean)}</td>
                  {i === 0 && <td rowSpan={g.conditions.length}>{formatScore(g.mean)}</td>}
                  {i === 0 && <td rowSpan={g.conditions.length}>{formatScore(g.minimum)}</td>}
                </tr>
              )),
            )}
          </tbody>
        </table>
      )}
      {data && (
        <table className="videos" data-testid="dataset-table">
          <thead>
            <tr>
              {header("title", "video")}
              <th>tags</th>
              {header("jaccard", "Jaccard")}
              {header("rotation", "rotation")}
              {header("diving", "diving")}
              {header("recovery", "recovery")}
              <th title="spins the method found that match the truth's (time IoU ≥ 0.5): matched / truth, and how many it found">spins</th>
            </tr>
          </thead>
          <tbody>
            {rows.map((r) => (
              <tr key={r.video_id}>
                <td>
                  <a href={reviewHref(r.video_id)}>{r.title}</a>
                </td>
                <td>
                  {r.tags.map((t) => (
                    <span key={t} className="tag">
                      {t}
                    </span>
                  ))}
                </td>
                <td>{r.missing ? <span className="muted">{r.missing}</span> : formatScore(r.jaccard)}</td>
                <td>{formatScore(r.per_phase.rotation)}</td>
                <td>{formatScore(r.per_phase.diving)}</td>
                <td>{formatScore(r.per_phase.recovery)}</td>
                <td data-testid="dataset-spins">{r.spins ? `${r.spins.matched}/${r.spins.truth} (found ${r.spins.predicted})` : "–"}</td>
              </tr>
            ))}
          </tbody>
        </table>
      )}
    </section>
  );
}
