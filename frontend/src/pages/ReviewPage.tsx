// The review page: frame viewer, accumulators, curves, timeline and agreement, all on one
// playhead, driven by the keyboard.
import { useCallback, useEffect, useMemo, useRef, useState, useSyncExternalStore } from "react";
import { type Analysis, api, type FrameDetail, must, type RecordField, type Tier, urls, type VideoDetail } from "../api/client";
import { Accumulators } from "../components/Accumulators";
import { AgreementPanel } from "../components/AgreementPanel";
import { CommentsPanel } from "../components/CommentsPanel";
import { EpisodesPanel, useSummary } from "../components/EpisodesPanel";
import { ConflictDialog } from "../components/annotate/ConflictDialog";
import { EafImportDialog } from "../components/annotate/EafImportDialog";
import { useMe } from "../components/account/SessionContext";
import { EditorBar } from "../components/annotate/EditorBar";
import { ExportDialog } from "../components/annotate/ExportDialog";
import { HistoryPanel } from "../components/annotate/HistoryPanel";
import { NewTierDialog } from "../components/annotate/NewTierDialog";
import { SETTLE_MS, useCurveData } from "../components/curveData";
import { Curves, type Gyro } from "../components/Curves";
import { CurvesDock } from "../components/CurvesDock";
import { DEFAULT_OVERLAYS, type Overlays } from "../components/FrameCanvas";
import { FrameViewer } from "../components/FrameViewer";
import { FrameStore } from "../components/frameStore";
import { HelpOverlay } from "../components/HelpOverlay";
import { metrics } from "../components/metrics";
import { TiersPanel } from "../components/TiersPanel";
import { Timeline } from "../components/Timeline";
import type { Lane, Mark } from "../components/TimelineCanvas";
import { useSettled } from "../components/useSettled";
import { useTierEditor } from "../components/useTierEditor";
import { View3DPanel } from "../components/View3DPanel";
import { defaultMethod, defaultTruth, parseRemembered, phaseTiers, truthKey } from "../lib/agreement";
import { boundariesOf, moveBoundary } from "../lib/edit";
import { can } from "../lib/perms";
import { frameLabel, type Rate } from "../lib/format";
import { maskRects } from "../lib/maskEdit";
import { motionStrip } from "../lib/motion";
import { clampFrame, initialPlayhead } from "../lib/playhead";
import { PlayheadStore } from "../lib/playheadStore";
import { debriefHref, followedAddress, parseRoute } from "../lib/route";
import { boundaryFrames, disagreement } from "../lib/segments";
import { moveTier, orderKey, orderTiers, parseOrder } from "../lib/tierOrder";
import type { View } from "../lib/timeline-math";
import { GoTo } from "./review/GoTo";
import { MaskBar, useMaskEditor } from "./review/useMaskEditor";
import { type ReviewDialog, useReviewKeys } from "./review/useReviewKeys";

// The fields the curves and the motion lane read: names typed by the server's schema.
const FIELDS: readonly RecordField[] = [
  "keypoints", "matches", "kept", "median_motion_px", "hs_r", "hs_t", "rotation_deg_s", "shift_down_px", "camera_rate_deg_s",
  "profile_down_fh_s", "profile_sway_fh_s", "flow_turn_deg_s", "flow_down_fh_s",
];

export function ReviewPage(props: { videoId: number; initialFrame: number | null; initialAnalysis: number | null }): React.JSX.Element {
  const { videoId } = props;
  const [video, setVideo] = useState<VideoDetail | null>(null);
  const [analyses, setAnalyses] = useState<Analysis[]>([]);
  const [analysisId, setAnalysisId] = useState<number | null>(props.initialAnalysis);
  const [servedTiers, setTiers] = useState<Tier[]>([]);
  const [gyro, setGyro] = useState<Gyro | null>(null);
  const [error, setError] = useState<string | null>(null);
  // The playhead outside React: the page renders on the frame and playback, while the view's
  // steps (a wheel zoom) go straight to the timeline and the curves that draw them.
  const [playhead] = useState(() => new PlayheadStore(initialPlayhead(props.initialFrame)));
  const dispatch = playhead.dispatch;
  const frame = useSyncExternalStore(playhead.subscribe, () => playhead.get().frame);
  const direction = useSyncExternalStore(playhead.subscribe, () => playhead.get().direction);
  const playing = useSyncExternalStore(playhead.subscribe, () => playhead.get().playing);
  const settledView = useSettled(playhead.view, SETTLE_MS);
  const [proxyReady, setProxyReady] = useState(false);
  const [overlays, setOverlays] = useState<Overlays>(DEFAULT_OVERLAYS);
  const [help, setHelp] = useState(false);
  const [detail, setDetail] = useState<FrameDetail | null>(null);
  const [truth, setTruth] = useState<number | null>(null);
  const [pred, setPred] = useState<number | null>(null);
  const [editId, setEditId] = useState<number | null>(null);
  const [selected, setSelected] = useState<number | null>(null);
  const [dialog, setDialog] = useState<ReviewDialog | null>(null);
  const [importFile, setImportFile] = useState<File | null>(null);
  const [message, setMessage] = useState<string | null>(null);
  // Lanes hidden by the user, per video (kept in the browser).
  const [hiddenTiers, setHiddenTiers] = useState<ReadonlySet<number>>(() => readHidden(props.videoId));
  // And the expert lanes' order, per video (the method's tiers always come first).
  const [tierOrder, setTierOrder] = useState<readonly number[]>(() => parseOrder(localStorage.getItem(orderKey(props.videoId))));
  const tiers = useMemo(() => orderTiers(servedTiers, tierOrder), [servedTiers, tierOrder]);
  const me = useMe();
  const [compose, setCompose] = useState(0);
  const [marks, setMarks] = useState<readonly Mark[]>([]);
  const [dropping, setDropping] = useState(false);
  const [show3d, setShow3d] = useState(false);
  const filePicker = useRef<HTMLInputElement>(null);

  const total = video?.frame_count ?? 1;
  const rate: Rate = useMemo(() => ({ num: video?.fps_num ?? 30, den: video?.fps_den ?? 1 }), [video]);

  useEffect(() => {
    let live = true;
    Promise.all([
      must(api.GET("/api/videos/{video_id}", { params: { path: { video_id: videoId } } })),
      must(api.GET("/api/videos/{video_id}/analyses", { params: { path: { video_id: videoId } } })),
      must(api.GET("/api/videos/{video_id}/tiers", { params: { path: { video_id: videoId } } })),
    ]).then(
      ([v, a, t]) => {
        if (!live) return;
        setVideo(v);
        setAnalyses(a);
        setTiers(t);
        dispatch({ kind: "loaded", total: v.frame_count });
        setAnalysisId((id) => id ?? a.find((x) => x.status === "done")?.id ?? null);
      },
      (e: Error) => live && setError(e.message),
    );
    // Is the playback copy there? (It is made in the background after upload.)
    void fetch(urls.proxy(videoId), { headers: { Range: "bytes=0-0" } }).then((r) => live && setProxyReady(r.ok));
    return () => {
      live = false;
    };
  }, [videoId, dispatch]);

  const analysis = analyses.find((a) => a.id === analysisId) ?? null;
  const summary = useSummary(analysis?.id ?? null, analysis?.status === "done");
  const mask = useMemo(() => maskRects(analysis?.params), [analysis?.params]);
  const episodes = useMemo(() => summary?.episodes ?? [], [summary]);
  const store = useMemo(() => new FrameStore(videoId, analysis?.status === "done" ? analysis.id : null), [videoId, analysis?.id, analysis?.status]);
  useEffect(() => () => store.dispose(), [store]);

  // The curves' columns as typed arrays: an overview of the whole video, and the range in view
  // when zoomed in further than the overview resolves (window width: the finest a chart draws).
  const curves = useCurveData(analysis?.status === "done" ? analysis.id : null, FIELDS, total, settledView, window.innerWidth);

  useEffect(() => {
    if (analysis?.status !== "done") return;
    let live = true;
    // The camera's own gyroscope, when its file has one (a 404 otherwise: nothing to show).
    api.GET("/api/analyses/{analysis_id}/motion", { params: { path: { analysis_id: analysis.id } } }).then(
      ({ data }) => live && setGyro(data ? { start: data.start, rates: data.gyro_rate_deg_s } : null),
      () => live && setGyro(null),
    );
    return () => {
      live = false;
    };
  }, [analysis?.id, analysis?.status]);

  // Default agreement pair: the 'human expert' tier (or the one chosen for this video before)
  // against this analysis's method tier; only tiers with phase labels are ever compared.
  useEffect(() => {
    const offered = phaseTiers(tiers);
    const method = defaultMethod(tiers, analysisId);
    setTruth((id) => (id !== null && offered.some((t) => t.id === id) ? id : defaultTruth(tiers, parseRemembered(localStorage.getItem(truthKey(videoId))))));
    setPred((id) => (id !== null && offered.some((t) => t.id === id) ? id : method));
  }, [tiers, analysisId, videoId]);
  const comparable = useMemo(() => phaseTiers(tiers), [tiers]);
  const chooseTruth = useCallback(
    (id: number) => {
      setTruth(id);
      localStorage.setItem(truthKey(videoId), String(id));
    },
    [videoId],
  );

  // The reference tier is locked: marking the edited tier as the reference stops its editing.
  const editTier = tiers.find((t) => t.id === editId && t.kind === "expert" && !t.reference) ?? null;
  const replaceTier = useCallback((saved: Tier) => setTiers((ts) => ts.map((t) => (t.id === saved.id ? saved : t))), []);
  const editor = useTierEditor(editTier, replaceTier);
  const reloadTiers = useCallback(
    () => must(api.GET("/api/videos/{video_id}/tiers", { params: { path: { video_id: videoId } } })).then(setTiers, (e: Error) => setMessage(e.message)),
    [videoId],
  );
  const maskEnded = useCallback(
    (list: Analysis[], done: Analysis | null) => {
      setAnalyses(list);
      if (done) setAnalysisId(done.id);
      void reloadTiers(); // its method tier
    },
    [reloadTiers],
  );
  const maskEditor = useMaskEditor({ videoId, analysis, mask, overlays, say: setMessage, onEnded: maskEnded });

  const hideTier = useCallback(
    (id: number, hide: boolean) =>
      setHiddenTiers((set) => {
        const next = new Set(set);
        if (hide) next.add(id);
        else next.delete(id);
        localStorage.setItem(hiddenKey(videoId), JSON.stringify([...next]));
        return next;
      }),
    [videoId],
  );

  const moveLane = useCallback(
    (id: number, delta: number) => {
      const next = moveTier(tiers, id, delta);
      localStorage.setItem(orderKey(videoId), JSON.stringify(next));
      setTierOrder(next);
    },
    [tiers, videoId],
  );

  const editingId = editTier?.id ?? null;
  const lanes: Lane[] = useMemo(() => {
    const out: Lane[] = tiers.filter((t) => !hiddenTiers.has(t.id) || t.id === editingId).map((t) =>
      t.id === editingId
        ? { id: `tier-${t.id}`, name: t.name, kind: t.kind, segments: editor.segments, editing: true }
        : { id: `tier-${t.id}`, name: t.name, kind: t.kind, segments: t.segments, locked: t.reference },
    );
    const a = out.find((l) => l.id === `tier-${truth}`);
    const b = out.find((l) => l.id === `tier-${pred}`);
    if (a && b) {
      // From the lanes, so an edit shows its effect on the disagreement at once, before it saves.
      const runs = disagreement(a.segments, b.segments, total).map((r) => ({ ...r, label: "disagree" }));
      out.push({ id: "disagreement", name: `${a.name} ≠ ${b.name}`, kind: "disagreement", segments: runs });
    }
    return out;
  }, [tiers, truth, pred, total, editingId, editor.segments, hiddenTiers]);
  // A selection left on a boundary that an undo (or anyone's edit) moved or removed is stale.
  useEffect(() => {
    setSelected((chosen) => (chosen !== null && !boundariesOf(editor.present).includes(chosen) ? null : chosen));
  }, [editor.present]);
  const motion = useMemo(() => {
    if (!curves.overview || !analysis) return null;
    const p = analysis.params as Record<string, unknown>;
    const num = (v: unknown): number => (typeof v === "number" ? v : Number.NaN);
    const sources = curves.detail ? [curves.overview, curves.detail] : [curves.overview];
    return motionStrip(sources, {
      total,
      fps: rate.num / rate.den,
      processHeight: num(p.process_height),
      rotationThreshold: num(p.rot_rate_deg_s),
      downThreshold: num(p.min_down_rate_fh_s),
    });
  }, [curves.overview, curves.detail, analysis, total, rate]);
  const boundaries = useMemo(() => boundaryFrames(lanes.filter((l) => l.kind !== "disagreement").map((l) => l.segments)), [lanes]);

  const seek = useCallback(
    (target: number, user = true) => {
      if (user) {
        metrics.requestedAt = performance.now();
        metrics.requestedFrame = clampFrame(target, total);
      }
      dispatch({ kind: "seek", target, total, user });
    },
    [dispatch, total],
  );
  const setView = useCallback((view: View) => dispatch({ kind: "view", view }), [dispatch]);
  const zoomAtPlayhead = useCallback((factor: number) => dispatch({ kind: "zoom", factor, total }), [dispatch, total]);
  const setPlaying = useCallback((playing: boolean | "toggle") => dispatch({ kind: "play", playing }), [dispatch]);

  // The frame in the address, so a review position can be shared (no history entry per step).
  // Only while the address is still this page's: a link followed just before the timer fired
  // (the hash changed, its event not yet handled) would otherwise be written back over.
  useEffect(() => {
    const handle = window.setTimeout(() => {
      const address = followedAddress(window.location.hash, videoId, frame, analysisId ?? undefined);
      if (address !== null) window.history.replaceState(null, "", address);
    }, 300);
    return () => window.clearTimeout(handle);
  }, [videoId, frame, analysisId]);
  // And the other way: an address typed or gone back to (a hash change; replaceState makes
  // none) moves the playhead there.
  useEffect(() => {
    const moved = (): void => {
      const route = parseRoute(window.location.hash);
      if (route.page === "review" && route.videoId === videoId && route.frame !== null) seek(route.frame);
    };
    window.addEventListener("hashchange", moved);
    return () => window.removeEventListener("hashchange", moved);
  }, [videoId, seek]);

  // A jump keeps the zoom (the view follows the playhead); `z` zooms to the spin.
  const jumpTo = useCallback((e: { start_frame: number }) => seek(e.start_frame), [seek]);

  const frameRef = useRef(frame);
  frameRef.current = frame;
  useReviewKeys(
    { frame, total, rate, me, tiers, editId: editingId, editor, selected, boundaries, episodes, analysisDone: analysis?.status === "done", help, dialog },
    {
      seek,
      setView: (change) => setView(change(playhead.view.get())),
      zoomAtPlayhead,
      togglePlay: () => setPlaying("toggle"),
      say: setMessage,
      select: setSelected,
      editTier: (id) => {
        setEditId(id);
        setSelected(null);
      },
      openDialog: setDialog,
      toggleHelp: (open) => setHelp((h) => open ?? !h),
      toggle3d: (open) => setShow3d((v) => open ?? !v),
      pickEaf: () => filePicker.current?.click(),
      composeComment: () => setCompose((n) => n + 1),
    },
  );

  const onBoundary = useCallback(
    (from: number, to: number, done: boolean) => {
      const moved = moveBoundary(editor.present, from, to, total);
      if (done) editor.edit(moved.segments);
      else editor.preview(moved.segments);
      setSelected(moved.at);
      seek(Math.min(moved.at, total - 1));
    },
    [editor, total, seek],
  );

  const chooseImport = (file: File | undefined): void => {
    if (!file) return;
    if (!file.name.toLowerCase().endsWith(".eaf")) {
      setMessage(`${file.name} is not an ELAN .eaf file (videos are added in the library).`);
      return;
    }
    setImportFile(file);
    setDialog("import");
  };

  // Without a playback copy, play steps through exact frames at the video's rate.
  useEffect(() => {
    if (!playing || proxyReady) return;
    const handle = window.setInterval(() => {
      const next = frameRef.current + 1;
      if (next >= total) setPlaying(false);
      else seek(next, false);
    }, (1000 * rate.den) / rate.num);
    return () => window.clearInterval(handle);
  }, [playing, proxyReady, rate, total, seek, setPlaying]);

  const play = useMemo(
    () => ({
      playing,
      proxyReady,
      fps: rate.num / rate.den,
      onFrame: (f: number) => seek(f, false),
      onEnded: () => setPlaying(false),
    }),
    [playing, proxyReady, rate, seek, setPlaying],
  );

  if (error) return <p className="error" role="alert">{error}</p>;
  if (!video) return <p className="muted">Loading…</p>;
  const done = analyses.filter((a) => a.status === "done");
  return (
    <section
      className={`review workspace${dropping ? " dragging" : ""}`}
      onDragOver={(e) => {
        if (!e.dataTransfer.types.includes("Files")) return;
        e.preventDefault();
        setDropping(true);
      }}
      onDragLeave={(e) => {
        if (e.currentTarget === e.target) setDropping(false);
      }}
      onDrop={(e) => {
        if (!e.dataTransfer.files.length) return;
        e.preventDefault();
        setDropping(false);
        chooseImport(e.dataTransfer.files[0]);
      }}
    >
      <input
        ref={filePicker}
        type="file"
        accept=".eaf"
        hidden
        data-testid="eaf-picker"
        onChange={(e) => {
          chooseImport(e.target.files?.[0]);
          e.target.value = "";
        }}
      />
      <div className="toolbar">
        <a href="#/">← Library</a>
        <h1>{video.title}</h1>
        <a href={debriefHref(videoId)}>Debrief</a>
        <span className="position" data-testid="position">
          {frameLabel(frame, rate)}
        </span>
        <span className="muted small">of {total} frames</span>
        <GoTo rate={rate} total={total} onGo={seek} />
        <button type="button" onClick={() => setPlaying("toggle")} data-testid="play" title="Space">
          {playing ? "❚❚ Pause" : "▶ Play"}
        </button>
        <label>
          analysis{" "}
          <select value={analysisId ?? ""} onChange={(e) => setAnalysisId(Number(e.target.value))} aria-label="analysis">
            {done.length === 0 && <option value="">none finished</option>}
            {done.map((a) => (
              <option key={a.id} value={a.id}>
                #{a.number} · {a.preset ?? "custom"} · {a.finished_at?.slice(0, 16).replace("T", " ")}
              </option>
            ))}
          </select>
        </label>
        {can(me, "analyse") && (
          <button
            type="button"
            onClick={maskEditor.toggle}
            disabled={analysis?.status !== "done" || maskEditor.pending}
            aria-pressed={maskEditor.draft !== null}
            title="correct the aircraft mask by hand, then analyse with it"
          >
            Mask
          </button>
        )}
        <button type="button" onClick={() => setShow3d((v) => !v)} disabled={analysis?.status !== "done"} aria-pressed={show3d} title="3D view (v)">
          3D
        </button>
        <button type="button" onClick={() => setHelp(true)} title="keyboard (?)">
          ?
        </button>
      </div>
      <MaskBar editor={maskEditor} />
      {/* One screen, as ELAN lays it out: the frame and its panels above, the curves and the
          timeline lanes below, always in view together (stacked on narrow screens). */}
      <div className="review-main">
        <div className="stage">
          <FrameViewer store={store} frame={frame} total={total} direction={direction} overlays={maskEditor.shownOverlays} mask={maskEditor.shownMask} play={play} onDetail={setDetail}
            maskEdit={maskEditor.onFrame}
            onOverlay={(name, on) => setOverlays((o) => ({ ...o, [name]: on }))} />
        </div>
        <div className="side" data-testid="side">
          {show3d && analysis?.status === "done" && (
            <View3DPanel key={analysis.id} analysisId={analysis.id} frame={frame} onSeek={(f) => seek(f)} onClose={() => setShow3d(false)} />
          )}
          <EpisodesPanel summary={summary} playhead={frame} onJump={jumpTo} />
          <Accumulators detail={detail} />
          <AgreementPanel videoId={videoId} tiers={comparable} truth={truth} pred={pred} onTruth={chooseTruth} onPred={setPred} onSeek={seek} />
          <CommentsPanel videoId={videoId} frame={frame} rate={rate} compose={compose} onSeek={seek} onMarks={setMarks} />
          <TiersPanel tiers={tiers} hidden={hiddenTiers} mayEdit={can(me, "annotate")} onHide={hideTier} onMove={moveLane} onChanged={() => void reloadTiers()} />
        </div>
      </div>
      <div className="review-dock">
        <CurvesDock>
          {analysis === null ? (
            <p className="muted">Not analysed yet: start an analysis from the library to see curves and overlays.</p>
          ) : curves.error ? (
            <p className="error">{curves.error}</p>
          ) : curves.shown === null ? (
            <p className="muted">Loading curves…</p>
          ) : (
            <Curves data={curves.shown} gyro={gyro} params={analysis.params} fps={rate.num / rate.den} frame={frame} view={playhead.view} onSeek={seek} />
          )}
        </CurvesDock>
        <Timeline
          lanes={lanes}
          motion={motion}
          episodes={episodes}
          marks={marks}
          total={total}
          rate={rate}
          view={playhead.view}
          playhead={frame}
          selected={selected}
          onBoundary={editTier ? onBoundary : undefined}
          onSeek={(f) => {
            setSelected(null);
            seek(f);
          }}
          onView={setView}
          onZoom={zoomAtPlayhead}
          toolbar={
            <EditorBar
              tiers={tiers}
              editor={editor}
              editId={editTier?.id ?? null}
              selected={selected}
              rate={rate}
              message={message}
              onEdit={(id) => {
                setEditId(id);
                setSelected(null);
              }}
              onTool={(tool) => (tool === "import" ? filePicker.current?.click() : setDialog(tool))}
            />
          }
        />
      </div>
      {help && <HelpOverlay onClose={() => setHelp(false)} />}
      {dialog === "new" && (
        <NewTierDialog
          videoId={videoId}
          tiers={tiers}
          onClose={() => setDialog(null)}
          onCreated={(t) => {
            setTiers((ts) => [...ts, t]);
            setEditId(t.id);
            setDialog(null);
            setMessage(`Editing “${t.name}”: 1 / 2 / 3 set the phase from the playhead on.`);
          }}
        />
      )}
      {dialog === "history" && editor.tier && (
        <HistoryPanel
          tier={editor.tier}
          total={total}
          onClose={() => setDialog(null)}
          onRestored={(t) => {
            editor.adopt(t);
            setDialog(null);
            setMessage(`Restored: “${t.name}” is now at version ${t.version}.`);
          }}
        />
      )}
      {dialog === "import" && importFile && (
        <EafImportDialog
          videoId={videoId}
          file={importFile}
          onClose={() => setDialog(null)}
          onImported={(imported, skipped, notes) => {
            // Editing stays where it was: an import never makes a tier the one keys write into.
            setDialog(null);
            void reloadTiers();
            const left = Object.entries(skipped).map(([n, why]) => `${n} (${why})`);
            const cut = Object.entries(notes).map(([n, note]) => `${n}: ${note}`);
            setMessage(
              `Imported ${imported.length} tier${imported.length === 1 ? "" : "s"}${cut.length ? ` (${cut.join("; ")})` : ""}` +
                `${left.length ? `; left out: ${left.join("; ")}` : ""}.`,
            );
          }}
        />
      )}
      {dialog === "export" && (
        <ExportDialog videoId={videoId} tiers={tiers} analysis={analysis?.status === "done" ? analysis : null} onClose={() => setDialog(null)} />
      )}
      {editor.conflict && (
        <ConflictDialog
          conflict={editor.conflict}
          total={total}
          onMine={editor.keepMine}
          onTheirs={editor.keepTheirs}
          onBoth={() => void editor.keepBoth().then((copy) => copy && setTiers((ts) => [...ts, copy]))}
        />
      )}
    </section>
  );
}

/** Where a video's hidden lanes are kept in the browser. */
const hiddenKey = (videoId: number): string => `spinphase.hiddenTiers.${videoId}`;

function readHidden(videoId: number): ReadonlySet<number> {
  try {
    const ids: unknown = JSON.parse(localStorage.getItem(hiddenKey(videoId)) ?? "[]");
    return new Set(Array.isArray(ids) ? ids.filter((v): v is number => typeof v === "number") : []);
  } catch {
    return new Set();
  }
}
