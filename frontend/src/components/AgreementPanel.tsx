// Agreement of two tiers: Jaccard overall and per phase (Eq. 9), and the onset offsets; a click
// on an offset moves the playhead there.
import { useEffect, useState } from "react";
import { type Agreement, api, must, type Tier } from "../api/client";
import { formatOffset, formatScore } from "../lib/format";

export function AgreementPanel(props: {
  videoId: number;
  tiers: readonly Tier[];
  truth: number | null;
  pred: number | null;
  onTruth: (id: number) => void;
  onPred: (id: number) => void;
  onSeek: (frame: number) => void;
}): React.JSX.Element {
  const { videoId, truth, pred } = props;
  const [agreement, setAgreement] = useState<Agreement | null>(null);
  const [error, setError] = useState<string | null>(null);
  // biome-ignore lint/correctness/useExhaustiveDependencies: the tiers are a trigger: a saved edit changes the score
  useEffect(() => {
    setAgreement(null);
    if (truth === null || pred === null) return;
    let live = true;
    must(api.GET("/api/videos/{video_id}/agreement", { params: { path: { video_id: videoId }, query: { truth, pred } } })).then(
      (a) => {
        if (!live) return;
        setAgreement(a);
        setError(null);
      },
      (e: Error) => live && setError(e.message),
    );
    return () => {
      live = false;
    };
  }, [videoId, truth, pred, props.tiers]);
  const select = (value: number | null, onChange: (id: number) => void, label: string): React.JSX.Element => (
    <select aria-label={label} value={value ?? ""} onChange={(e) => onChange(Number(e.target.value))}>
      <option value="" disabled>
        choose a tier
      </option>
      {props.tiers.map((t) => (
        <option key={t.id} value={t.id}>
          {t.name}
        </option>
      ))}
    </select>
  );
  return (
    <div className="agreement panel" data-testid="agreement">
      <h3>Agreement</h3>
      <div className="pickers">
        {/* biome-ignore lint/a11y/noLabelWithoutControl: the control is the select that select() renders */}
        <label>truth {select(truth, props.onTruth, "truth tier")}</label>
        {/* biome-ignore lint/a11y/noLabelWithoutControl: as above */}
        <label>prediction {select(pred, props.onPred, "prediction tier")}</label>
      </div>
      {error && <p className="error">{error}</p>}
      {props.tiers.length < 2 && <p className="muted small">Two tiers are needed: import an expert .eaf or run an analysis.</p>}
      {agreement && (
        <>
          <p className="jaccard">
            Jaccard <strong data-testid="jaccard">{formatScore(agreement.jaccard)}</strong>
          </p>
          <table className="per-phase">
            <tbody>
              {Object.entries(agreement.per_phase).map(([phase, value]) => (
                <tr key={phase}>
                  <td>{phase}</td>
                  <td>{formatScore(value)}</td>
                </tr>
              ))}
            </tbody>
          </table>
          <ul className="offsets">
            {agreement.offsets.map((o) => (
              <li key={o.phase}>
                {o.offset_frames !== null && o.offset_ms !== null && o.pred_frame !== null ? (
                  <button type="button" className="link" onClick={() => props.onSeek(o.pred_frame as number)} title="go to the predicted onset">
                    {o.phase} onset {formatOffset(o.offset_frames, o.offset_ms)}
                  </button>
                ) : (
                  <span className="muted">{o.text}</span>
                )}
              </li>
            ))}
          </ul>
        </>
      )}
    </div>
  );
}
