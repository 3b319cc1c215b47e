// The aircraft mask corrected by hand on the review page: a draft drawn on the frame, an
// analysis started with it, and that analysis followed until it is done and shown.
import { useCallback, useEffect, useMemo, useState } from "react";
import { type Analysis, api, must, urls } from "../../api/client";
import type { Overlays } from "../../components/FrameCanvas";
import { eraseAt, type FramePoint, type MaskRect, paramsWithMask } from "../../lib/maskEdit";

export interface MaskEditor {
  /** The regions being drawn, or null when not editing. */
  readonly draft: readonly MaskRect[] | null;
  /** What the frame shows: the draft while editing, else the analysis's own mask. */
  readonly shownMask: readonly MaskRect[];
  readonly shownOverlays: Overlays;
  /** The frame's drawing handlers while editing. */
  readonly onFrame: { onAdd: (region: MaskRect) => void; onErase: (at: FramePoint) => void } | null;
  /** An analysis started with a drawn mask is running. */
  readonly pending: boolean;
  toggle(): void;
  reset(): void;
  cancel(): void;
  save(): Promise<void>;
}

export function useMaskEditor(opts: {
  videoId: number;
  analysis: Analysis | null;
  mask: readonly MaskRect[];
  overlays: Overlays;
  say: (message: string) => void;
  /** The video's analyses after one started here ended, with the one to show if it is done. */
  onEnded: (analyses: Analysis[], done: Analysis | null) => void;
}): MaskEditor {
  const { videoId, analysis, mask, overlays, say, onEnded } = opts;
  const [draft, setDraft] = useState<readonly MaskRect[] | null>(null);
  const [running, setRunning] = useState<number | null>(null);

  // The analysis started with a drawn mask: its events, until it ends.
  useEffect(() => {
    if (running === null) return;
    const source = new EventSource(urls.events(running));
    let finished = false;
    const ended = (): void => {
      if (finished) return;
      finished = true;
      source.close();
      must(api.GET("/api/videos/{video_id}/analyses", { params: { path: { video_id: videoId } } })).then(
        (list) => {
          const row = list.find((a) => a.id === running);
          onEnded(list, row?.status === "done" ? row : null);
          say(
            row?.status === "done"
              ? `Analysis #${row.id}, with the mask as drawn, is done and shown.`
              : `Analysis #${running} with the drawn mask ended ${row?.status ?? "unknown"}${row?.error ? `: ${row.error}` : ""}.`,
          );
          setRunning(null);
        },
        (e: Error) => {
          setRunning(null);
          say(`Analysis #${running}: ${e.message}`);
        },
      );
    };
    source.addEventListener("end", ended);
    source.addEventListener("progress", (e) => {
      const row = JSON.parse((e as MessageEvent<string>).data) as Analysis;
      if (row.status === "done" || row.status === "failed" || row.status === "cancelled") ended();
    });
    return () => source.close();
  }, [running, videoId, say, onEnded]);

  const onFrame = useMemo(
    () =>
      draft === null
        ? null
        : {
            onAdd: (region: MaskRect) => setDraft((m) => [...(m ?? []), region]),
            onErase: (at: FramePoint) => setDraft((m) => eraseAt(m ?? [], at)),
          },
    [draft],
  );
  const shownOverlays = useMemo(() => (draft ? { ...overlays, aircraft: true } : overlays), [draft, overlays]);

  const save = useCallback(async (): Promise<void> => {
    if (!analysis || draft === null) return;
    try {
      const started = await must(
        api.POST("/api/videos/{video_id}/analyses", { params: { path: { video_id: videoId } }, body: { preset: null, params: paramsWithMask(analysis.params, draft) } }),
      );
      setDraft(null);
      setRunning(started.id);
      say(`Analysis #${started.id} started with the mask as drawn (${draft.length} region${draft.length === 1 ? "" : "s"}); it is shown here when done.`);
    } catch (e) {
      say(`The analysis did not start: ${(e as Error).message}`);
    }
  }, [analysis, draft, videoId, say]);

  return {
    draft,
    shownMask: draft ?? mask,
    shownOverlays,
    onFrame,
    pending: running !== null,
    toggle: () => setDraft((d) => (d === null ? mask : null)),
    reset: () => setDraft(mask),
    cancel: () => setDraft(null),
    save,
  };
}

/** The bar above the frame while the mask is edited. */
export function MaskBar(props: { editor: MaskEditor }): React.JSX.Element | null {
  const { draft } = props.editor;
  if (draft === null) return null;
  return (
    <section className="mask-bar" aria-label="mask editor">
      <strong>Aircraft mask</strong>
      <span>drag on the frame to add a region, click a region to erase it</span>
      <span className="muted" data-testid="mask-count">
        {draft.length} region{draft.length === 1 ? "" : "s"}
        {draft.length === 0 ? " (nothing masked: the finder is switched off too)" : ""}
      </span>
      <span className="buttons">
        <button type="button" onClick={props.editor.reset} title="back to the mask this analysis ran with">
          Reset
        </button>
        <button type="button" onClick={props.editor.cancel}>
          Cancel
        </button>
        <button type="button" className="primary" onClick={() => void props.editor.save()}>
          Analyse with this mask
        </button>
      </span>
    </section>
  );
}
