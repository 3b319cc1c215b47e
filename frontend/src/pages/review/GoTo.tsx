// The review toolbar's go-to box.
import { useState } from "react";
import { parsePosition, type Rate } from "../../lib/format";

/** A frame number or a time typed in, and Enter goes there (a wrong one says why). */
export function GoTo(props: { rate: Rate; total: number; onGo: (frame: number) => void }): React.JSX.Element {
  const [text, setText] = useState("");
  const [wrong, setWrong] = useState(false);
  return (
    <form
      className="goto"
      onSubmit={(e) => {
        e.preventDefault();
        const frame = parsePosition(text, props.rate, props.total);
        setWrong(frame === null);
        if (frame !== null) {
          props.onGo(frame);
          setText("");
          (document.activeElement as HTMLElement | null)?.blur(); // the keys are the page's again
        }
      }}
    >
      <input
        value={text}
        onChange={(e) => {
          setText(e.target.value);
          setWrong(false);
        }}
        placeholder="go to frame or time"
        aria-label="go to frame or time"
        aria-invalid={wrong}
        title={`a frame (0-${props.total - 1}), seconds (41.1 s) or a time (0:41.13)`}
        size={14}
      />
    </form>
  );
}
