// A student's spins over time, one column per spin in the order flown: turns flown against
// briefed, and the seconds to stop the rotation and to pull out. Drawn as SVG from lib/debrief.
import type { Progress } from "../../api/client";
import { scaleFor, slotX } from "../../lib/debrief";

const W = 640;
const H = 160;

function Series(props: { label: string; colour: string; values: readonly (number | null)[]; y: (v: number | null) => number | null; hollow?: boolean }): React.JSX.Element {
  const n = props.values.length;
  const points = props.values.map((v, i) => [slotX(i, n, W), props.y(v)] as const).filter((p): p is readonly [number, number] => p[1] !== null);
  return (
    <g aria-label={props.label}>
      <polyline fill="none" stroke={props.colour} strokeWidth={1.5} points={points.map(([x, y]) => `${x},${y}`).join(" ")} />
      {points.map(([x, y]) => (
        <circle key={`${x}-${y}`} cx={x} cy={y} r={3.5} fill={props.hollow ? "none" : props.colour} stroke={props.colour} />
      ))}
    </g>
  );
}

export function ProgressChart(props: { progress: Progress }): React.JSX.Element {
  const spins = props.progress.spins;
  if (spins.length === 0) return <p className="muted">No spins flown yet.</p>;
  const turns = scaleFor([...spins.map((s) => s.turns ?? null), ...spins.map((s) => s.briefed_turns ?? null)], H);
  const times = scaleFor([...spins.map((s) => s.stop_s ?? null), ...spins.map((s) => s.pullout_s ?? null)], H);
  return (
    <div className="progress-charts">
      <figure>
        <svg viewBox={`0 0 ${W} ${H}`} width="100%" role="img" aria-label="turns flown against briefed">
          <Series label="briefed" colour="#9ca3af" values={spins.map((s) => s.briefed_turns ?? null)} y={turns.y} hollow />
          <Series label="flown" colour="#e4572e" values={spins.map((s) => s.turns ?? null)} y={turns.y} />
          <text x={4} y={12} fontSize={11} fill="currentColor">
            turns (0–{turns.hi.toFixed(1)}): flown ● briefed ○
          </text>
        </svg>
      </figure>
      <figure>
        <svg viewBox={`0 0 ${W} ${H}`} width="100%" role="img" aria-label="seconds to stop the rotation and to pull out">
          <Series label="stop" colour="#4c8bf5" values={spins.map((s) => s.stop_s ?? null)} y={times.y} />
          <Series label="pull-out" colour="#35b779" values={spins.map((s) => s.pullout_s ?? null)} y={times.y} />
          <text x={4} y={12} fontSize={11} fill="currentColor">
            seconds (0–{times.hi.toFixed(1)}): to stop the rotation (blue), to pull out (green)
          </text>
        </svg>
      </figure>
    </div>
  );
}
