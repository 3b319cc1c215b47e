// Export: an ELAN file with the chosen tiers (on top of the imported document, so nothing of it
// is lost), or one tier as CSV or JSON with frame and millisecond columns.
import { useState } from "react";
import { type Tier, urls } from "../../api/client";
import { toggled } from "../../lib/sets";

export function ExportDialog(props: { videoId: number; tiers: readonly Tier[]; onClose: () => void }): React.JSX.Element {
  const [chosen, setChosen] = useState<Set<number>>(() => new Set(props.tiers.filter((t) => t.kind === "expert").map((t) => t.id)));
  const toggle = (id: number): void =>
    setChosen((c) => toggled(c, id));
  const ids = props.tiers.filter((t) => chosen.has(t.id)).map((t) => t.id);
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
        <div className="buttons">
          <button type="button" onClick={props.onClose}>
            Close
          </button>
          {ids.length > 0 ? (
            <a className="button primary" href={urls.eaf(props.videoId, ids)} download data-testid="export-eaf" autoFocus>
              Download .eaf ({ids.length} tier{ids.length === 1 ? "" : "s"})
            </a>
          ) : (
            <span className="muted small">choose at least one tier</span>
          )}
        </div>
      </div>
    </div>
  );
}
