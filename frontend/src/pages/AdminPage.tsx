// Users (admins only): add, change roles, disable or enable, reset passwords, see and revoke
// anyone's tokens. The server refuses what would leave no active admin, and says so.
import { useCallback, useEffect, useState } from "react";
import { api, type ApiToken, errorText, must, type Role, ROLES, type UserAccount } from "../api/client";
import { ShownOnce, TokenList } from "../components/account/TokenList";

export function AdminPage(props: { myId: number }): React.JSX.Element {
  const [users, setUsers] = useState<UserAccount[]>([]);
  const [error, setError] = useState<string | null>(null);
  const [shown, setShown] = useState<{ label: string; secret: string } | null>(null);
  const [name, setName] = useState("");
  const [role, setRole] = useState<Role>("viewer");
  const [tokensOf, setTokensOf] = useState<UserAccount | null>(null);
  const [tokens, setTokens] = useState<ApiToken[]>([]);
  const load = useCallback(() => {
    must(api.GET("/api/users")).then(setUsers, (e: Error) => setError(e.message));
  }, []);
  useEffect(load, [load]);
  const loadTokens = useCallback((user: UserAccount) => {
    setTokensOf(user);
    must(api.GET("/api/users/{user_id}/tokens", { params: { path: { user_id: user.id } } })).then(setTokens, (e: Error) =>
      setError(e.message),
    );
  }, []);
  const done = (refused: unknown): boolean => {
    if (refused !== undefined) {
      setError(errorText(refused));
      return false;
    }
    setError(null);
    return true;
  };
  const add = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    const { data, error: refused } = await api.POST("/api/users", { body: { name, role } });
    if (!done(refused) || !data) return;
    setShown({ label: `Password for ${data.user.name}`, secret: data.password });
    setName("");
    load();
  };
  const change = async (user: UserAccount, body: { role?: Role; disabled?: boolean }): Promise<void> => {
    const { error: refused } = await api.PATCH("/api/users/{user_id}", { params: { path: { user_id: user.id } }, body });
    done(refused);
    load();
  };
  const reset = async (user: UserAccount): Promise<void> => {
    if (!window.confirm(`Give ${user.name} a new password? Their sessions end.`)) return;
    const { data, error: refused } = await api.POST("/api/users/{user_id}/password", { params: { path: { user_id: user.id } } });
    if (done(refused) && data) setShown({ label: `New password for ${user.name}`, secret: data.password });
  };
  const revoke = async (token: ApiToken): Promise<void> => {
    const { error: refused } = await api.DELETE("/api/users/{user_id}/tokens/{token_id}", {
      params: { path: { user_id: token.user_id, token_id: token.id } },
    });
    done(refused);
    if (tokensOf) loadTokens(tokensOf);
  };
  return (
    <section className="admin">
      <h1>Users</h1>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {shown && <ShownOnce label={shown.label} secret={shown.secret} onDone={() => setShown(null)} />}
      <form onSubmit={(e) => void add(e)} className="toolbar" aria-label="add user">
        <input value={name} onChange={(e) => setName(e.target.value)} placeholder="user name" aria-label="new user name" required maxLength={64} />
        <select value={role} onChange={(e) => setRole(e.target.value as Role)} aria-label="new user role">
          {ROLES.map((r) => (
            <option key={r}>{r}</option>
          ))}
        </select>
        <button type="submit">Add user</button>
        <span className="muted small">a password is made up and shown once</span>
      </form>
      <table className="users" aria-label="users">
        <thead>
          <tr>
            <th>name</th>
            <th>role</th>
            <th>state</th>
            <th>since</th>
            <th />
          </tr>
        </thead>
        <tbody>
          {users.map((u) => (
            <tr key={u.id} data-testid={`user-${u.name}`} className={u.disabled ? "muted" : ""}>
              <td>
                {u.name}
                {u.id === props.myId ? " (you)" : ""}
              </td>
              <td>
                <select value={u.role} onChange={(e) => void change(u, { role: e.target.value as Role })} aria-label={`role of ${u.name}`}>
                  {ROLES.map((r) => (
                    <option key={r}>{r}</option>
                  ))}
                </select>
              </td>
              <td>{u.disabled ? "disabled" : "active"}</td>
              <td>{u.created_at.slice(0, 10)}</td>
              <td className="buttons">
                <button type="button" onClick={() => void change(u, { disabled: !u.disabled })}>
                  {u.disabled ? "Enable" : "Disable"}
                </button>
                <button type="button" onClick={() => void reset(u)}>
                  Reset password
                </button>
                <button type="button" onClick={() => loadTokens(u)}>
                  Tokens
                </button>
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      {tokensOf && (
        <>
          <h2>Tokens of {tokensOf.name}</h2>
          <TokenList tokens={tokens} onRevoke={(t) => void revoke(t)} />
        </>
      )}
    </section>
  );
}
