// The keyboard help (`?`), generated from the same table the key handler uses.
import { EDIT_KEY_HELP, KEY_HELP } from "../lib/keys";

function KeyTable(props: { rows: readonly (readonly [string, string])[] }): React.JSX.Element {
  return (
    <table>
      <tbody>
        {props.rows.map(([keys, what]) => (
          <tr key={keys}>
            <td>
              <kbd>{keys}</kbd>
            </td>
            <td>{what}</td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}

export function HelpOverlay(props: { onClose: () => void }): React.JSX.Element {
  return (
    <div className="modal" role="dialog" aria-label="keyboard help" onClick={props.onClose}>
      <div className="panel help" onClick={(e) => e.stopPropagation()}>
        <h2>Keyboard</h2>
        <KeyTable rows={KEY_HELP} />
        <h3>Annotating</h3>
        <KeyTable rows={EDIT_KEY_HELP} />
        <p className="muted small">On the edited lane, drag a boundary to move it. On the timeline: click or drag to seek, wheel to zoom, Shift + wheel to pan, drag the overview to move the view.</p>
        <button type="button" onClick={props.onClose} autoFocus>
          Close
        </button>
      </div>
    </div>
  );
}
