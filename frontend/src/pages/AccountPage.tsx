// One's own account: role, password, and personal API tokens for scripts and the command line.
import { useCallback, useEffect, useState } from "react";
import { api, type ApiToken, errorText, type Me, must } from "../api/client";
import { ShownOnce, TokenList } from "../components/account/TokenList";

export function AccountPage(props: { me: Me; onRenewed: (me: Me) => void }): React.JSX.Element {
  const [tokens, setTokens] = useState<ApiToken[]>([]);
  const [label, setLabel] = useState("");
  const [secret, setSecret] = useState<string | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [notice, setNotice] = useState<string | null>(null);
  const [current, setCurrent] = useState("");
  const [next, setNext] = useState("");
  const load = useCallback(() => {
    must(api.GET("/api/tokens")).then(setTokens, (e: Error) => setError(e.message));
  }, []);
  useEffect(load, [load]);
  const create = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    const { data, error: refused } = await api.POST("/api/tokens", { body: { name: label || "token" } });
    if (!data) return setError(errorText(refused));
    setSecret(data.secret);
    setLabel("");
    load();
  };
  const revoke = async (token: ApiToken): Promise<void> => {
    const { error: refused } = await api.DELETE("/api/tokens/{token_id}", { params: { path: { token_id: token.id } } });
    if (refused) setError(errorText(refused));
    load();
  };
  const changePassword = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    const { data, error: refused } = await api.PUT("/api/session/password", { body: { current, new: next } });
    if (!data) return setError(errorText(refused));
    setCurrent("");
    setNext("");
    setError(null);
    setNotice("Password changed: your other sessions were signed out.");
    props.onRenewed(data);
  };
  const { user } = props.me;
  return (
    <section className="account">
      <h1>{user.name}</h1>
      <p>
        Role <strong>{user.role}</strong>: {props.me.permissions.join(", ")}. Password set {user.password_set_at.slice(0, 10)}.
      </p>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {notice && <p role="status">{notice}</p>}
      <h2>API tokens</h2>
      <p className="muted">
        For scripts and the command line: send <code>Authorization: Bearer TOKEN</code>. A token has your role's rights until
        you revoke it.
      </p>
      {secret && <ShownOnce label="Your new token" secret={secret} onDone={() => setSecret(null)} />}
      <form onSubmit={(e) => void create(e)} className="toolbar" aria-label="new token">
        <input value={label} onChange={(e) => setLabel(e.target.value)} placeholder="what it is for" aria-label="token name" maxLength={64} />
        <button type="submit">New token</button>
      </form>
      <TokenList tokens={tokens} onRevoke={(t) => void revoke(t)} />
      <h2>Password</h2>
      <form onSubmit={(e) => void changePassword(e)} className="password" aria-label="change password">
        <label>
          current
          <input type="password" autoComplete="current-password" value={current} onChange={(e) => setCurrent(e.target.value)} required />
        </label>
        <label>
          new (10 characters or more)
          <input type="password" autoComplete="new-password" value={next} onChange={(e) => setNext(e.target.value)} minLength={10} required />
        </label>
        <button type="submit">Change password</button>
      </form>
    </section>
  );
}
