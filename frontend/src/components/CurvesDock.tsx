// The curves' panel above the timeline: a separator to drag (or move with the arrow keys) for
// its height, a button to collapse it; both remembered in the browser. The frame above takes
// whatever height the curves leave, so frame and timeline stay on one screen.
import { type ReactNode, useCallback, useRef, useState } from "react";
import { clampPanel, keyResize, type PanelLimits, parseSize } from "../lib/panels";

const HEIGHT_KEY = "spinphase.curvesHeight";
const OPEN_KEY = "spinphase.curvesOpen";
const DEFAULT_PX = 170;

/** The curves may take up to half the window; the frame keeps the rest. */
const limits = (): PanelLimits => ({ min: 80, max: Math.round(window.innerHeight * 0.5) });

export function CurvesDock(props: { children: ReactNode }): React.JSX.Element {
  const [height, setHeight] = useState(() => clampPanel(parseSize(localStorage.getItem(HEIGHT_KEY), DEFAULT_PX), limits()));
  const [open, setOpen] = useState(() => localStorage.getItem(OPEN_KEY) !== "0");
  const drag = useRef<{ y: number; height: number } | null>(null);

  const resize = useCallback((px: number) => {
    const next = clampPanel(px, limits());
    setHeight(next);
    localStorage.setItem(HEIGHT_KEY, String(next));
  }, []);
  const toggle = (): void =>
    setOpen((was) => {
      localStorage.setItem(OPEN_KEY, was ? "0" : "1");
      return !was;
    });

  return (
    <section className="curves-dock" aria-label="curves">
      {/* biome-ignore lint/a11y/useSemanticElements: a focusable window splitter (WAI-ARIA's pattern); an <hr> takes no focus or value */}
      <div
        className="splitter"
        role="separator"
        aria-orientation="horizontal"
        aria-label="curves height"
        aria-valuenow={open ? height : 0}
        aria-valuemin={limits().min}
        aria-valuemax={limits().max}
        tabIndex={open ? 0 : -1}
        data-testid="curves-splitter"
        onPointerDown={(e) => {
          if (!open) return;
          e.currentTarget.setPointerCapture(e.pointerId);
          drag.current = { y: e.clientY, height };
        }}
        onPointerMove={(e) => {
          // Dragging up gives the curves more height, and the frame less.
          if (drag.current) resize(drag.current.height + drag.current.y - e.clientY);
        }}
        onPointerUp={() => {
          drag.current = null;
        }}
        onKeyDown={(e) => {
          const next = keyResize(height, e.key, limits());
          if (next === null) return;
          e.preventDefault();
          e.stopPropagation(); // the arrows step frames elsewhere on the page
          resize(next);
        }}
      />
      <div className="curves-head">
        <button type="button" className="link" onClick={toggle} aria-expanded={open} aria-controls="curves-body">
          {open ? "▾" : "▸"} Curves
        </button>
        <span className="muted small">values at the playhead; drag the bar above to resize</span>
      </div>
      <div id="curves-body" className="curves-body" hidden={!open} style={{ height }}>
        {props.children}
      </div>
    </section>
  );
}
