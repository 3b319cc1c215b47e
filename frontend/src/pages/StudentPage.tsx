// One student's progress: their flights (each opens its debrief) and their spins over time.
import { useEffect, useState } from "react";
import { api, must, type Progress } from "../api/client";
import { ProgressChart } from "../components/debrief/ProgressChart";
import { debriefHref } from "../lib/route";

export function StudentPage(props: { studentId: number }): React.JSX.Element {
  const [progress, setProgress] = useState<Progress | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => {
    must(api.GET("/api/students/{student_id}/progress", { params: { path: { student_id: props.studentId } } })).then(setProgress, (e: Error) =>
      setError(e.message),
    );
  }, [props.studentId]);
  if (!progress) return <section>{error ? <p className="error">{error}</p> : <p className="muted">Loading…</p>}</section>;
  return (
    <section className="student" aria-label="student progress">
      <h1>{progress.student.name}</h1>
      <h2>Spins over time</h2>
      <ProgressChart progress={progress} />
      <h2>Flights</h2>
      {progress.flights.length === 0 && <p className="muted">No flights yet.</p>}
      <ul>
        {progress.flights.map((f) => (
          <li key={f.video_id}>
            <a href={debriefHref(f.video_id)}>
              {f.flown_on}: {f.exercise || "flight"}
            </a>{" "}
            <span className="muted">
              {f.aircraft} · {f.briefs.length} spin{f.briefs.length === 1 ? "" : "s"} briefed
            </span>
          </li>
        ))}
      </ul>
    </section>
  );
}
