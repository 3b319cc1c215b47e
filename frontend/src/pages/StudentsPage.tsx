// An instructor's students: each with their flights' count and a link to their progress;
// a new student gets an account whose password is shown once.
import { useCallback, useEffect, useState } from "react";
import { api, errorText, must, type Student } from "../api/client";
import { ShownOnce } from "../components/account/TokenList";

export function StudentsPage(): React.JSX.Element {
  const [students, setStudents] = useState<Student[]>([]);
  const [name, setName] = useState("");
  const [made, setMade] = useState<{ name: string; password: string } | null>(null);
  const [error, setError] = useState<string | null>(null);
  const load = useCallback(() => {
    must(api.GET("/api/students")).then(setStudents, (e: Error) => setError(e.message));
  }, []);
  useEffect(load, [load]);
  const add = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    const { data, error: refused } = await api.POST("/api/students", { body: { name } });
    if (!data) return setError(errorText(refused));
    setError(null);
    setName("");
    if (data.password) setMade({ name: data.user.name, password: data.password });
    load();
  };
  return (
    <section className="students" aria-label="students">
      <h1>Students</h1>
      <form className="toolbar" onSubmit={(e) => void add(e)} aria-label="new student">
        <input value={name} onChange={(e) => setName(e.target.value)} placeholder="their user name" aria-label="student name" maxLength={64} required />
        <button type="submit">Add a student</button>
      </form>
      {made && <ShownOnce label={`${made.name}'s password`} secret={made.password} onDone={() => setMade(null)} />}
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {students.length === 0 ? (
        <p className="muted">No students yet.</p>
      ) : (
        <table>
          <thead>
            <tr>
              <th>student</th>
              <th>flights</th>
              <th>since</th>
            </tr>
          </thead>
          <tbody>
            {students.map((s) => (
              <tr key={s.user.id}>
                <td>
                  <a href={`#/students/${s.user.id}`}>{s.user.name}</a>
                </td>
                <td>{s.flights}</td>
                <td>{s.user.created_at.slice(0, 10)}</td>
              </tr>
            ))}
          </tbody>
        </table>
      )}
    </section>
  );
}
