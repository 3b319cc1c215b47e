// Export: an ELAN file with the chosen tiers (on top of the imported document, so nothing of it
// is lost), with the analysis's curves as ELAN time series if wanted (a zip of the .eaf and the
// files it links), or one tier as CSV or JSON with frame and millisecond columns.
import { useState } from "react";
import { type Tier, urls } from "../../api/client";
import { toggled } from "../../lib/sets";

export function ExportDialog(props: {
  videoId: number;
  tiers: readonly Tier[];
  /** The finished analysis whose curves can go with the export: its id and its number in the video. */
  analysis: { id: number; number: number } | null;
  onClose: () => void;
}): React.JSX.Element {
  const [chosen, setChosen] = useState<Set<number>>(() => new Set(props.tiers.filter((t) => t.kind === "expert").map((t) => t.id)));
  const toggle = (id: number): void =>
    setChosen((c) => toggled(c, id));
  const ids = props.tiers.filter((t) => chosen.has(t.id)).map((t) => t.id);
  const [withCurves, setWithCurves] = useState(false);
  const curves = withCurves ? (props.analysis?.id ?? null) : null;
  return (
    <div className="modal" role="dialog" aria-label="export tiers" onClick={props.onClose}>
      <div className="panel export" onClick={(e) => e.stopPropagation()}>
        <h2>Export</h2>
        <table>
          <tbody>
            {props.tiers.map((t) => (
              <tr key={t.id}>
                <td>
                  <label>
                    <input type="checkbox" checked={chosen.has(t.id)} onChange={() => toggle(t.id)} aria-label={`export tier ${t.name}`} /> {t.name}
                  </label>
                </td>
                <td className="muted small">{t.kind === "method" ? "method" : (t.annotator ?? "expert")}</td>
                <td>
                  <a href={urls.tierExport(t.id, "csv")} download>
                    CSV
                  </a>{" "}
                  <a href={urls.tierExport(t.id, "json")} download>
                    JSON
                  </a>
                </td>
              </tr>
            ))}
          </tbody>
        </table>
        {props.analysis !== null && (
          <label className="small">
            <input type="checkbox" checked={withCurves} onChange={(e) => setWithCurves(e.target.checked)} data-testid="export-curves" /> with analysis #
            {props.analysis.number}'s curves for ELAN's timeseries viewer (rotation, camera and downward rates; a .zip of the .eaf and the files it links)
          </label>
        )}
        <div className="buttons">
          <button type="button" onClick={props.onClose}>
            Close
          </button>
          {ids.length > 0 ? (
            <a className="button primary" href={urls.eaf(props.videoId, ids, curves)} download data-testid="export-eaf" autoFocus>
              Download {curves === null ? ".eaf" : ".zip"} ({ids.length} tier{ids.length === 1 ? "" : "s"}
              {curves === null ? "" : " and the curves"})
            </a>
          ) : (
            <span className="muted small">choose at least one tier</span>
          )}
        </div>
      </div>
    </div>
  );
}
