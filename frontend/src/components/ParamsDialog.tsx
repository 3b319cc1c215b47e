// Start an analysis with edited parameters: every field with its unit, the paper's range and doc,
// grouped by the step of the method it belongs to, with the paper's name where it has one.
import { useMemo, useState } from "react";
import type { ParamsInfo } from "../api/client";
import { changedIn, groupBySteps } from "../lib/params";

export function ParamsDialog(props: {
  info: ParamsInfo;
  title: string;
  onClose: () => void;
  onStart: (preset: string, params: Record<string, unknown>) => void;
}): React.JSX.Element {
  const [preset, setPreset] = useState("default");
  const base = props.info.presets[preset] ?? {};
  const [edits, setEdits] = useState<Record<string, unknown>>({});
  const values = useMemo(() => ({ ...base, ...edits }), [base, edits]);
  const set = (name: string, value: unknown): void => setEdits((e) => ({ ...e, [name]: value }));
  return (
    <div className="modal" role="dialog" aria-label="analysis parameters" onKeyDown={(e) => e.key === "Escape" && props.onClose()}>
      <form
        className="panel params"
        onSubmit={(e) => {
          e.preventDefault();
          props.onStart(preset, edits);
        }}
      >
        <h2>Analyse {props.title}</h2>
        <label>
          Start from preset{" "}
          <select
            value={preset}
            onChange={(e) => {
              setPreset(e.target.value);
              setEdits({});
            }}
          >
            {Object.keys(props.info.presets).map((p) => (
              <option key={p}>{p}</option>
            ))}
          </select>
        </label>
        <div className="fields">
          {groupBySteps(props.info.fields.filter((f) => f.name !== "static_mask")).map((group) => {
            const changed = changedIn(group, edits);
            return (
              <fieldset key={group.step} className="step">
                <legend>
                  {group.step}
                  {changed > 0 && <span className="muted small"> ({changed} changed)</span>}
                </legend>
                {group.fields.map((f) => {
                  const value = values[f.name];
                  return (
                    // biome-ignore lint/a11y/noLabelWithoutControl: its control is one of the three below
                    <label key={f.name} className={f.name in edits ? "changed" : ""} title={f.doc}>
                      <span className="name">
                        {f.name}
                        {f.paper_name && <span className="paper-name"> ({f.paper_name})</span>}
                      </span>
                      {f.choices ? (
                        <select value={String(value)} onChange={(e) => set(f.name, e.target.value)}>
                          {f.choices.map((c) => (
                            <option key={String(c)}>{String(c)}</option>
                          ))}
                        </select>
                      ) : typeof value === "boolean" ? (
                        <input type="checkbox" checked={value} onChange={(e) => set(f.name, e.target.checked)} />
                      ) : (
                        <input
                          type="number"
                          step="any"
                          value={String(value)}
                          onChange={(e) => set(f.name, e.target.value === "" ? value : Number(e.target.value))}
                        />
                      )}
                      <span className="unit">{f.unit !== "-" ? f.unit : ""}</span>
                      <span className="range muted small">{f.table2 !== "-" ? `paper: ${f.table2}` : ""}</span>
                    </label>
                  );
                })}
              </fieldset>
            );
          })}
        </div>
        <div className="buttons">
          <button type="button" onClick={props.onClose}>
            Close
          </button>
          <button type="submit" className="primary">
            Start analysis
          </button>
        </div>
      </form>
    </div>
  );
}
