// A flight's details and brief, as its instructor states them: whose flight, when, in what,
// and each spin briefed (direction, turns, and optional limits).
import { useEffect, useState } from "react";
import { api, type Brief, errorText, type Flight, must, type Student } from "../../api/client";

const today = (): string => new Date().toISOString().slice(0, 10);

export function FlightForm(props: { videoId: number; flight: Flight | null; onSaved: () => void }): React.JSX.Element {
  const [students, setStudents] = useState<Student[]>([]);
  const [studentId, setStudentId] = useState<number | null>(props.flight?.student_id ?? null);
  const [flownOn, setFlownOn] = useState(props.flight?.flown_on ?? today());
  const [aircraft, setAircraft] = useState(props.flight?.aircraft ?? "");
  const [exercise, setExercise] = useState(props.flight?.exercise ?? "");
  const [briefs, setBriefs] = useState<Brief[]>(props.flight?.briefs ?? [{ direction: "left", turns: 2 }]);
  const [error, setError] = useState<string | null>(null);
  const [saved, setSaved] = useState(false);
  useEffect(() => {
    must(api.GET("/api/students")).then(
      (found) => {
        setStudents(found);
        setStudentId((id) => id ?? found[0]?.user.id ?? null);
      },
      (e: Error) => setError(e.message),
    );
  }, []);
  const change = (k: number, patch: Partial<Brief>): void => {
    setBriefs((all) => all.map((b, i) => (i === k ? { ...b, ...patch } : b)));
    setSaved(false);
  };
  const save = async (event: React.FormEvent): Promise<void> => {
    event.preventDefault();
    if (studentId === null) return setError("Add a student first (Students page).");
    const { error: refused } = await api.PUT("/api/videos/{video_id}/flight", {
      params: { path: { video_id: props.videoId } },
      body: { student_id: studentId, flown_on: flownOn, aircraft, exercise, briefs },
    });
    if (refused !== undefined) return setError(errorText(refused)); // the form keeps what was typed
    setError(null);
    setSaved(true);
    props.onSaved();
  };
  const limit = (text: string): number | null => (text.trim() === "" ? null : Number(text));
  return (
    <form className="flight-form" aria-label="flight and brief" onSubmit={(e) => void save(e)}>
      <div className="fields">
        <label>
          student
          <select value={studentId ?? ""} onChange={(e) => setStudentId(Number(e.target.value))} aria-label="student" required>
            {students.length === 0 && <option value="">no students yet</option>}
            {students.map((s) => (
              <option key={s.user.id} value={s.user.id}>
                {s.user.name}
              </option>
            ))}
          </select>
        </label>
        <label>
          date flown
          <input type="date" value={flownOn} onChange={(e) => setFlownOn(e.target.value)} aria-label="date flown" required />
        </label>
        <label>
          aircraft
          <input value={aircraft} onChange={(e) => setAircraft(e.target.value)} aria-label="aircraft" maxLength={200} />
        </label>
        <label className="wide">
          exercise
          <input value={exercise} onChange={(e) => setExercise(e.target.value)} aria-label="exercise" maxLength={200} />
        </label>
      </div>
      <table className="briefs">
        <thead>
          <tr>
            <th>Spin</th>
            <th>direction</th>
            <th>turns</th>
            <th>rotation stopped within (s)</th>
            <th>pull-out within (s)</th>
            <th />
          </tr>
        </thead>
        <tbody>
          {briefs.map((b, k) => (
            // biome-ignore lint/suspicious/noArrayIndexKey: a brief is its position in the flight
            <tr key={k} data-testid={`brief-${k + 1}`}>
              <td>{k + 1}</td>
              <td>
                <select value={b.direction} aria-label={`spin ${k + 1} direction`} onChange={(e) => change(k, { direction: e.target.value as Brief["direction"] })}>
                  <option value="left">left</option>
                  <option value="right">right</option>
                </select>
              </td>
              <td>
                <input type="number" min={0.5} max={20} step={0.5} value={b.turns} aria-label={`spin ${k + 1} turns`} onChange={(e) => change(k, { turns: Number(e.target.value) })} />
              </td>
              <td>
                <input type="number" min={0.5} max={120} step={0.5} value={b.stop_within_s ?? ""} aria-label={`spin ${k + 1} stop within`} onChange={(e) => change(k, { stop_within_s: limit(e.target.value) })} />
              </td>
              <td>
                <input type="number" min={0.5} max={120} step={0.5} value={b.pullout_within_s ?? ""} aria-label={`spin ${k + 1} pull-out within`} onChange={(e) => change(k, { pullout_within_s: limit(e.target.value) })} />
              </td>
              <td>
                <button type="button" onClick={() => setBriefs((all) => all.filter((_b, i) => i !== k))} aria-label={`remove spin ${k + 1}`}>
                  ✕
                </button>
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <div className="buttons">
        <button type="button" onClick={() => setBriefs((all) => [...all, { direction: "left", turns: 2 }])}>
          Add a spin
        </button>
        <button type="submit">Save the brief</button>
        {saved && <span role="status">Saved.</span>}
      </div>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
    </form>
  );
}
