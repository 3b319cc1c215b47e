// API tokens as listed (their first characters, never the secret), each revocable; and the one
// moment a new secret or password is shown.
import { useState } from "react";
import type { ApiToken } from "../../api/client";

export function TokenList(props: { tokens: readonly ApiToken[]; onRevoke: (token: ApiToken) => void }): React.JSX.Element {
  if (props.tokens.length === 0) return <p className="muted">No tokens.</p>;
  return (
    <table className="tokens" aria-label="API tokens">
      <thead>
        <tr>
          <th>name</th>
          <th>starts with</th>
          <th>created</th>
          <th>last used</th>
          <th />
        </tr>
      </thead>
      <tbody>
        {props.tokens.map((t) => (
          <tr key={t.id} className={t.revoked_at ? "muted" : ""}>
            <td>{t.name}</td>
            <td>
              <code>{t.prefix}…</code>
            </td>
            <td>{t.created_at.replace("T", " ").slice(0, 16)}</td>
            <td>{t.last_used_at ? t.last_used_at.replace("T", " ").slice(0, 16) : "never"}</td>
            <td>
              {t.revoked_at ? (
                `revoked ${t.revoked_at.slice(0, 10)}`
              ) : (
                <button type="button" onClick={() => props.onRevoke(t)} aria-label={`revoke ${t.name}`}>
                  Revoke
                </button>
              )}
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}

/** A secret shown once: copy it now, it is stored only as a hash. */
export function ShownOnce(props: { label: string; secret: string; onDone: () => void }): React.JSX.Element {
  const [copied, setCopied] = useState(false);
  return (
    <div className="shown-once" role="status">
      <p>
        {props.label} (shown only now, stored only as a hash):
      </p>
      <code data-testid="shown-secret">{props.secret}</code>
      <div className="buttons">
        <button
          type="button"
          onClick={() => void navigator.clipboard?.writeText(props.secret).then(() => setCopied(true), () => setCopied(false))}
        >
          {copied ? "Copied" : "Copy"}
        </button>
        <button type="button" onClick={props.onDone}>
          Done
        </button>
      </div>
    </div>
  );
}
