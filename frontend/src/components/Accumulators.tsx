// The two accumulators of the current frame, side by side (the paper's Figure 8).
import { useLayoutEffect, useRef } from "react";
import type { FrameDetail } from "../api/client";
import { formatScore } from "../lib/format";
import { drawDirectionAccumulator, drawRotationAccumulator } from "./AccumulatorCanvas";
import { onResize } from "./canvas";

export function Accumulators(props: { detail: FrameDetail | null }): React.JSX.Element {
  const rotation = useRef<HTMLCanvasElement>(null);
  const direction = useRef<HTMLCanvasElement>(null);
  const detail = props.detail;
  useLayoutEffect(() => {
    const r = rotation.current;
    const d = direction.current;
    if (!r || !d) return;
    const draw = (): void => {
      drawRotationAccumulator(r, detail);
      drawDirectionAccumulator(d, detail);
    };
    draw();
    const a = onResize(r, draw);
    const b = onResize(d, draw);
    return () => {
      a();
      b();
    };
  }, [detail]);
  return (
    <div className="accumulators">
      <figure>
        <figcaption>
          A<sub>R</sub> rotation accumulator · HS {formatScore(detail?.hs_r)}
          {detail?.a_r_peak ? ` · peak (${detail.a_r_peak.map((v) => v.toFixed(0)).join(", ")}) px` : ""}
        </figcaption>
        <canvas ref={rotation} className="acc-canvas" data-testid="a-r-canvas" />
      </figure>
      <figure>
        <figcaption>
          A<sub>T</sub> direction accumulator · HS {formatScore(detail?.hs_t)} · band 270° ± {detail?.thresholds.eps_f_deg ?? "–"}°
        </figcaption>
        <canvas ref={direction} className="acc-canvas" data-testid="a-t-canvas" />
      </figure>
    </div>
  );
}
