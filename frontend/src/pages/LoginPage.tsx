// Signing in: name and password; the server sets an HttpOnly session cookie.
import { useState } from "react";
import { api, errorText, type Me } from "../api/client";

export function LoginPage(props: { expired: boolean; onSignedIn: (me: Me) => void }): React.JSX.Element {
  const [name, setName] = useState("");
  const [password, setPassword] = useState("");
  const [error, setError] = useState<string | null>(null);
  const [busy, setBusy] = useState(false);
  const submit = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    setBusy(true);
    setError(null);
    try {
      const { data, error: refused, response } = await api.POST("/api/session", { body: { name, password } });
      if (data) props.onSignedIn(data);
      else setError(errorText(refused, `${response.status} ${response.statusText}`));
    } catch {
      setError("the server cannot be reached: is it running?");
    } finally {
      setBusy(false);
    }
  };
  return (
    <section className="login">
      <form onSubmit={(e) => void submit(e)} aria-label="sign in">
        <h1>Sign in to SpinPhase</h1>
        {props.expired && <p className="muted">Your session ended: sign in again. Nothing you saved is lost.</p>}
        <label>
          User name
          <input autoFocus autoComplete="username" value={name} onChange={(e) => setName(e.target.value)} required />
        </label>
        <label>
          Password
          <input type="password" autoComplete="current-password" value={password} onChange={(e) => setPassword(e.target.value)} required />
        </label>
        {error && (
          <p className="error" role="alert">
            {error}
          </p>
        )}
        <button type="submit" disabled={busy || !name || !password}>
          {busy ? "Signing in…" : "Sign in"}
        </button>
        <p className="muted small">
          First start? The admin's password was printed once on the server's console. An admin can reset any password
          (<code>spinphase user reset-password NAME</code>).
        </p>
      </form>
    </section>
  );
}
