// The annotation bar: which tier is edited, whether it is saved, undo / redo, the selected
// boundary, and the tier tools (new, history, import, export), each with its key.
import type { Tier } from "../../api/client";
import { frameLabel, type Rate } from "../../lib/format";
import type { TierEditor } from "../useTierEditor";

const SAVE_TEXT = { saved: "saved", pending: "unsaved…", saving: "saving…", conflict: "conflict: choose a version", error: "not saved" } as const;

export function EditorBar(props: {
  tiers: readonly Tier[];
  editor: TierEditor;
  editId: number | null;
  selected: number | null;
  rate: Rate;
  message: string | null;
  onEdit: (id: number | null) => void;
  onTool: (tool: "new" | "history" | "import" | "export") => void;
}): React.JSX.Element {
  const { editor } = props;
  const experts = props.tiers.filter((t) => t.kind === "expert");
  return (
    <div className="editor-bar" data-testid="editor-bar">
      <label>
        edit{" "}
        <select aria-label="tier to edit" value={props.editId ?? ""} onChange={(e) => props.onEdit(e.target.value ? Number(e.target.value) : null)}>
          <option value="">no tier (review only)</option>
          {experts.map((t) => (
            <option key={t.id} value={t.id} disabled={t.reference}>
              {t.name}
              {t.annotator ? ` · ${t.annotator}` : ""}
              {t.reference ? " (reference, locked)" : ""}
            </option>
          ))}
        </select>
      </label>
      {editor.tier && (
        <>
          <span className={`save-state ${editor.save}`} data-testid="save-state" title={editor.error ?? undefined}>
            {SAVE_TEXT[editor.save]}
            {editor.save === "saved" && ` · v${editor.tier.version}`}
          </span>
          <button type="button" onClick={editor.undo} disabled={!editor.canUndo} title="undo (Ctrl+Z)">
            ↶ Undo
          </button>
          <button type="button" onClick={editor.redo} disabled={!editor.canRedo} title="redo (Ctrl+Shift+Z, Ctrl+Y)">
            ↷ Redo
          </button>
          <span className="small muted" data-testid="selected-boundary">
            {props.selected !== null ? `boundary ${frameLabel(props.selected, props.rate)}` : "no boundary selected"}
          </span>
          <span className="small muted">labels: {editor.tier.vocabulary.map((v, i) => `${i + 1} ${v}`).join(" · ")}</span>
        </>
      )}
      <span className="tools">
        <button type="button" onClick={() => props.onTool("new")} title="n">
          New tier
        </button>
        <button type="button" onClick={() => props.onTool("history")} disabled={!editor.tier} title="h">
          History
        </button>
        <button type="button" onClick={() => props.onTool("import")} title="i (or drop an .eaf on the page)">
          Import .eaf
        </button>
        <button type="button" onClick={() => props.onTool("export")} title="x">
          Export
        </button>
      </span>
      {(props.message || editor.error) && (
        <p className="small editor-message" role="status" data-testid="editor-message">
          {editor.error ?? props.message}
        </p>
      )}
    </div>
  );
}
