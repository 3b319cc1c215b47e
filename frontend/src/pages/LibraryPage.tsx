// The library: every video with its thumbnail, tags, duration, latest analysis (live progress),
// phase durations and Jaccard; upload by button or drop; start or cancel analyses.
import { useCallback, useEffect, useRef, useState } from "react";
import { type Analysis, api, type Dataset, errorText, must, type ParamsInfo, urls, uploadVideo, type Video } from "../api/client";
import { useMe } from "../components/account/SessionContext";
import { ParamsDialog } from "../components/ParamsDialog";
import { PHASE_COLOURS } from "../lib/colormap";
import { describeSpins } from "../lib/episodes";
import { formatBytes, formatDuration, formatScore } from "../lib/format";
import { can, needs } from "../lib/perms";
import { debriefHref, reviewHref } from "../lib/route";

const ACTIVE = new Set(["queued", "running"]);

interface UploadState {
  readonly name: string;
  readonly fraction: number;
  readonly error: string | null;
  readonly abort: (() => void) | null;
}

const ANALYSE_ON_UPLOAD = "spinphase.analyseOnUpload";

export function LibraryPage(): React.JSX.Element {
  const me = useMe();
  const [videos, setVideos] = useState<Video[] | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [scores, setScores] = useState<Map<number, number | null>>(new Map());
  const [uploads, setUploads] = useState<UploadState[]>([]);
  const [dragging, setDragging] = useState(false);
  const [paramsInfo, setParamsInfo] = useState<ParamsInfo | null>(null);
  const [editing, setEditing] = useState<Video | null>(null);
  // Chapters of one recording picked for joining, in the order they were ticked.
  const [chapters, setChapters] = useState<number[]>([]);
  const [joining, setJoining] = useState(false);
  // A new upload starts the default analysis at once, unless switched off (kept in the browser).
  const [analyseOnUpload, setAnalyseOnUpload] = useState(() => localStorage.getItem(ANALYSE_ON_UPLOAD) !== "false");
  const fileInput = useRef<HTMLInputElement>(null);

  const reload = useCallback(async (): Promise<void> => {
    try {
      const page = await must(api.GET("/api/videos", { params: { query: { limit: 500 } } }));
      setVideos(page.items);
      const table = (await must(api.GET("/api/agreement", { params: { query: {} } }))) as Dataset;
      setScores(new Map(table.rows.map((r) => [r.video_id, r.jaccard ?? null])));
      setError(null);
    } catch (e) {
      setError((e as Error).message);
    }
  }, []);

  useEffect(() => {
    void reload();
    void must(api.GET("/api/params")).then(setParamsInfo, (e: Error) => setError(e.message));
  }, [reload]);

  // Live progress: one event stream per queued or running analysis.
  const activeIds = (videos ?? [])
    .map((v) => v.latest_analysis)
    .filter((a): a is Analysis => !!a && ACTIVE.has(a.status))
    .map((a) => a.id)
    .join(",");
  useEffect(() => {
    if (!activeIds) return;
    const sources = activeIds.split(",").map((id) => {
      const source = new EventSource(urls.events(Number(id)));
      source.addEventListener("progress", (e) => {
        const analysis = JSON.parse((e as MessageEvent<string>).data) as Analysis;
        setVideos((list) => list?.map((v) => (v.id === analysis.video_id ? { ...v, latest_analysis: analysis } : v)) ?? null);
        // Finished: scores and durations change. (The stream closes when the row stops being active.)
        if (!ACTIVE.has(analysis.status)) void reload();
      });
      source.addEventListener("end", () => {
        source.close();
        void reload();
      });
      return source;
    });
    return () => {
      for (const s of sources) s.close();
    };
  }, [activeIds, reload]);

  const upload = useCallback(
    (files: FileList | File[]) => {
      for (const file of Array.from(files)) {
        const { done, abort } = uploadVideo(file, (fraction) =>
          setUploads((list) => list.map((u) => (u.name === file.name ? { ...u, fraction } : u))),
        );
        setUploads((list) => [...list.filter((u) => u.name !== file.name), { name: file.name, fraction: 0, error: null, abort }]);
        done.then(
          async (video) => {
            setUploads((list) => list.filter((u) => u.name !== file.name));
            if (analyseOnUpload && can(me, "analyse")) {
              const { error: refused } = await api.POST("/api/videos/{video_id}/analyses", {
                params: { path: { video_id: video.id } },
                body: { preset: "default", params: null },
              });
              if (refused) setError(`${video.title}: the analysis did not start (${errorText(refused, "refused")})`);
            }
            void reload();
          },
          (e: Error) =>
            setUploads((list) => list.map((u) => (u.name === file.name ? { ...u, error: e.message, abort: null } : u))),
        );
      }
    },
    [reload, analyseOnUpload, me],
  );

  const analyse = async (video: Video, preset: string, params?: Record<string, unknown>): Promise<void> => {
    try {
      await must(api.POST("/api/videos/{video_id}/analyses", { params: { path: { video_id: video.id } }, body: { preset, params: params ?? null } }));
      await reload();
    } catch (e) {
      setError(`${video.title}: ${(e as Error).message}`);
    }
  };

  const cancel = async (analysis: Analysis): Promise<void> => {
    try {
      await must(api.POST("/api/analyses/{analysis_id}/cancel", { params: { path: { analysis_id: analysis.id } } }));
      await reload();
    } catch (e) {
      setError((e as Error).message);
    }
  };

  const mayUpload = can(me, "upload");

  const pick = (id: number, on: boolean): void => setChapters((list) => (on ? [...list.filter((x) => x !== id), id] : list.filter((x) => x !== id)));
  const join = async (): Promise<void> => {
    setJoining(true);
    try {
      await must(api.POST("/api/videos/join", { body: { video_ids: chapters } }));
      setChapters([]);
      await reload();
    } catch (e) {
      setError(`joining failed: ${(e as Error).message}`);
    } finally {
      setJoining(false);
    }
  };
  return (
    <section
      className={`library ${dragging ? "dragging" : ""}`}
      onDragOver={(e) => {
        e.preventDefault();
        setDragging(true);
      }}
      onDragLeave={() => setDragging(false)}
      onDrop={(e) => {
        e.preventDefault();
        setDragging(false);
        if (e.dataTransfer.files.length && mayUpload) upload(e.dataTransfer.files);
      }}
    >
      <div className="toolbar">
        <h1>Flights</h1>
        <button
          type="button"
          className="primary"
          onClick={() => fileInput.current?.click()}
          disabled={!mayUpload}
          title={mayUpload ? undefined : needs("upload")}
        >
          Upload video…
        </button>
        <input
          ref={fileInput}
          type="file"
          accept="video/*,.mp4,.mov,.mkv,.avi"
          multiple
          hidden
          data-testid="upload-input"
          onChange={(e) => {
            if (e.target.files) upload(e.target.files);
            e.target.value = "";
          }}
        />
        <span className="hint">{mayUpload ? "or drop video files anywhere on this page" : needs("upload")}</span>
        {mayUpload && can(me, "analyse") && (
          <label className="small">
            <input
              type="checkbox"
              checked={analyseOnUpload}
              onChange={(e) => {
                setAnalyseOnUpload(e.target.checked);
                localStorage.setItem(ANALYSE_ON_UPLOAD, String(e.target.checked));
              }}
            />{" "}
            analyse on upload
          </label>
        )}
      </div>
      {error && (
        <p className="error" role="alert">
          {error}
        </p>
      )}
      {uploads.map((u) => (
        <div key={u.name} className={`upload ${u.error ? "failed" : ""}`} data-testid="upload-status">
          <span>{u.name}</span>
          {u.error ? (
            <>
              <span className="error">refused: {u.error}</span>
              <button type="button" onClick={() => setUploads((l) => l.filter((x) => x.name !== u.name))}>
                Dismiss
              </button>
            </>
          ) : (
            <>
              <progress value={u.fraction} max={1} />
              <span>{Math.round(u.fraction * 100)} %</span>
              {u.abort && (
                <button type="button" onClick={u.abort}>
                  Cancel
                </button>
              )}
            </>
          )}
        </div>
      ))}
      {mayUpload && chapters.length > 0 && (
        <div className="join-bar" data-testid="join-bar">
          <span>
            {chapters.length} chapter{chapters.length === 1 ? "" : "s"} picked, in this order:{" "}
            {chapters.map((id) => videos?.find((v) => v.id === id)?.title ?? id).join(" → ")}
          </span>
          <button type="button" disabled={chapters.length < 2 || joining} onClick={() => void join()}>
            {joining ? "Joining…" : "Join as one flight"}
          </button>
          <button type="button" onClick={() => setChapters([])}>
            Clear
          </button>
        </div>
      )}
      {videos === null ? (
        <p className="muted">Loading…</p>
      ) : videos.length === 0 ? (
        <p className="empty">No videos yet. Upload a nose-camera video of a spin to begin.</p>
      ) : (
        <table className="videos">
          <thead>
            <tr>
              <th />
              <th>Title</th>
              <th>Tags</th>
              <th>Duration</th>
              <th>Analysis</th>
              <th>Phases</th>
              <th title="Jaccard index of the latest method tier against the 'human expert' tier">Jaccard</th>
              <th />
            </tr>
          </thead>
          <tbody>
            {videos.map((video) => (
              <VideoRow
                key={video.id}
                video={video}
                score={scores.get(video.id) ?? null}
                presets={paramsInfo ? Object.keys(paramsInfo.presets) : ["default", "paper"]}
                onAnalyse={(preset) => void analyse(video, preset)}
                onEdit={() => setEditing(video)}
                onCancel={(a) => void cancel(a)}
                chapter={mayUpload ? chapters.indexOf(video.id) : null}
                onPick={(on) => pick(video.id, on)}
              />
            ))}
          </tbody>
        </table>
      )}
      {editing && paramsInfo && (
        <ParamsDialog
          info={paramsInfo}
          title={editing.title}
          onClose={() => setEditing(null)}
          onStart={(preset, params) => {
            setEditing(null);
            void analyse(editing, preset, params);
          }}
        />
      )}
    </section>
  );
}

function VideoRow(props: {
  video: Video;
  score: number | null;
  presets: string[];
  onAnalyse: (preset: string) => void;
  onEdit: () => void;
  onCancel: (analysis: Analysis) => void;
  /** Its place among the chapters picked for joining (-1: not picked; null: joining not allowed). */
  chapter: number | null;
  onPick: (picked: boolean) => void;
}): React.JSX.Element {
  const { video, score } = props;
  const analysis = video.latest_analysis ?? null;
  const [preset, setPreset] = useState("default");
  const [durations, setDurations] = useState<Record<string, number> | null>(null);
  const [spins, setSpins] = useState<string | null>(null);
  useEffect(() => {
    if (analysis?.status !== "done") return;
    let live = true;
    void api.GET("/api/analyses/{analysis_id}/summary", { params: { path: { analysis_id: analysis.id } } }).then(({ data }) => {
      if (!live || !data) return;
      setDurations(data.phase_durations_s);
      setSpins(describeSpins(data.episodes));
    });
    return () => {
      live = false;
    };
  }, [analysis?.id, analysis?.status]);
  const thumbFrame = Math.floor(video.frame_count / 2);
  return (
    <tr data-testid="video-row" data-video-id={video.id}>
      <td>
        {props.chapter !== null && (
          <label className="chapter-pick" title="Pick as a chapter of one recording, to join with others into one flight">
            <input
              type="checkbox"
              checked={props.chapter >= 0}
              onChange={(e) => props.onPick(e.target.checked)}
              aria-label={`pick ${video.title} as a chapter`}
            />
            {props.chapter >= 0 && <span className="small">{props.chapter + 1}</span>}
          </label>
        )}
        <a href={reviewHref(video.id)}>
          <img className="thumb" src={urls.frame(video.id, thumbFrame, 160)} alt="" loading="lazy" width={120} height={68} />
        </a>
      </td>
      <td>
        <a href={reviewHref(video.id)} className="title">
          {video.title}
        </a>
        <div className="muted small">
          {video.width}×{video.height} · {video.fps.toFixed(2)} fps · {formatBytes(video.size_bytes)}
        </div>
      </td>
      <td>
        {video.tags.map((t) => (
          <span key={t} className="tag">
            {t}
          </span>
        ))}
      </td>
      <td>{formatDuration(video.duration_s)}</td>
      <td data-testid="analysis-status">
        {analysis === null ? (
          <span className="muted">not analysed</span>
        ) : ACTIVE.has(analysis.status) ? (
          <div className="progress">
            <progress value={analysis.frames_done} max={Math.max(analysis.frames_total, 1)} />
            <span className="small">
              {analysis.status} {analysis.frames_done}/{analysis.frames_total}
              {analysis.eta_s !== null && analysis.eta_s !== undefined ? ` · ${Math.ceil(analysis.eta_s)} s left` : ""}
            </span>
          </div>
        ) : (
          <span className={`status ${analysis.status}`} title={analysis.error ?? ""}>
            {analysis.status}
            {analysis.status === "failed" && analysis.error ? `: ${analysis.error}` : ""}
          </span>
        )}
      </td>
      <td className="durations">
        {durations
          ? Object.entries(durations).map(([phase, s]) => (
              <span key={phase} className="phase-chip" style={{ borderColor: PHASE_COLOURS[phase] ?? "#888" }}>
                {phase} {s.toFixed(1)} s
              </span>
            ))
          : "–"}
        {spins && (
          <div className="small" data-testid="spins" title="spin episodes found; turns from the camera's rotation (camera_hfov_deg)">
            {spins}
          </div>
        )}
      </td>
      <td className="score" data-testid="library-jaccard">
        {formatScore(score)}
      </td>
      <td className="actions">
        <a href={debriefHref(video.id)} title="the brief against the flight, sign-off, report and share link">
          Debrief
        </a>{" "}
        {analysis && ACTIVE.has(analysis.status) ? (
          <button type="button" onClick={() => props.onCancel(analysis)}>
            Cancel
          </button>
        ) : (
          <>
            <select value={preset} onChange={(e) => setPreset(e.target.value)} aria-label="preset">
              {props.presets.map((p) => (
                <option key={p}>{p}</option>
              ))}
            </select>
            <button type="button" onClick={() => props.onAnalyse(preset)}>
              Analyse
            </button>
            <button type="button" onClick={props.onEdit} title="Edit the parameters before analysing">
              Params…
            </button>
          </>
        )}
      </td>
    </tr>
  );
}
