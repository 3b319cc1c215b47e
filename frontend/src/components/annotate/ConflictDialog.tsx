// Two experts saved the same tier: both versions side by side, and the user keeps one (or both).
// Nothing is lost either way: the version not kept stays in the tier's history, or in undo.
import type { Conflict } from "../useTierEditor";
import { MiniTier, segmentText } from "./MiniTier";

export function ConflictDialog(props: {
  conflict: Conflict;
  total: number;
  onMine: () => void;
  onTheirs: () => void;
  onBoth: () => void;
}): React.JSX.Element {
  const { conflict, total } = props;
  return (
    <div className="modal" role="dialog" aria-label="save conflict">
      <div className="panel conflict">
        <h2>Someone else saved this tier first</h2>
        <p>{conflict.message}</p>
        <h3>Yours (not saved)</h3>
        <MiniTier segments={conflict.mine} total={total} label="your version" />
        <p className="small muted" data-testid="conflict-mine">
          {segmentText(conflict.mine)}
        </p>
        <h3>
          Theirs: version {conflict.theirs.version} by {conflict.theirs.updated_by}
        </h3>
        <MiniTier segments={conflict.theirs.segments} total={total} label="their version" />
        <p className="small muted" data-testid="conflict-theirs">
          {segmentText(conflict.theirs.segments)}
        </p>
        <p className="small muted">Either way the other version is kept: in the tier's history (h), or as its own tier.</p>
        <div className="buttons">
          <button type="button" onClick={props.onTheirs}>
            Keep theirs
          </button>
          <button type="button" onClick={props.onBoth}>
            Keep both (mine as a new tier)
          </button>
          <button type="button" className="primary" onClick={props.onMine} autoFocus>
            Keep mine
          </button>
        </div>
      </div>
    </div>
  );
}
