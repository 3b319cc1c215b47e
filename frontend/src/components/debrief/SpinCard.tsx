// One spin of the debrief: the flags, the brief against the flight measure by measure, and
// the key moments as stills (a click opens the review page there).
import type { SpinDebrief } from "../../api/client";
import { clock, shown, verdict } from "../../lib/debrief";
import { reviewHref } from "../../lib/route";

export function SpinCard(props: { videoId: number; spin: SpinDebrief; onMark?: (frame: number) => void }): React.JSX.Element {
  const { spin } = props;
  return (
    <article className="spin-card" aria-label={`spin ${spin.number}`} data-testid={`spin-${spin.number}`}>
      <h3>
        Spin {spin.number}
        {spin.episode ? ` at ${clock(spin.episode.start_s as number)}` : ""}
      </h3>
      {spin.flags.map((f) => (
        <p key={f} className="flag" role="note">
          ⚠ {f}
        </p>
      ))}
      {spin.checks.length > 0 && (
        <table className="checks">
          <thead>
            <tr>
              <th>measure</th>
              <th>briefed</th>
              <th>flown</th>
              <th />
            </tr>
          </thead>
          <tbody>
            {spin.checks.map((c) => (
              <tr key={c.measure} className={verdict(c)}>
                <td>{c.measure}</td>
                <td>{shown(c.briefed)}</td>
                <td>{shown(c.flown)}</td>
                <td>
                  {verdict(c)} {c.note}
                </td>
              </tr>
            ))}
          </tbody>
        </table>
      )}
      {spin.moments.length > 0 && (
        <div className="stills">
          {spin.moments.map((m) => (
            <figure key={m.name}>
              <a href={reviewHref(props.videoId, m.frame)} title="open the review page here">
                <img src={`/api/videos/${props.videoId}/frames/${m.frame}.jpg?width=320`} alt={`${m.name} of spin ${spin.number}`} width={160} loading="lazy" />
              </a>
              <figcaption>
                {m.name}, {clock(m.time_s)}
                {props.onMark && (
                  <button type="button" className="link" onClick={() => props.onMark?.(m.frame)} title="mark this moment">
                    mark
                  </button>
                )}
              </figcaption>
            </figure>
          ))}
        </div>
      )}
    </article>
  );
}
