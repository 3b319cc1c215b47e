// The curves' data for the range in view: a whole-video overview fetched once (runs' extremes
// for a long video, every record for a short one), and for a zoomed view the records of that
// range (or finer runs), fetched for the view it is given: the view once it has rested
// (`useSettled`), since a zoom is many wheel steps. Typed arrays throughout (lib/wire).
import { useEffect, useMemo, useState } from "react";
import { covers, type Plotted, plotted } from "../lib/envelope";
import type { View } from "../lib/timeline-math";
import { readWire } from "../lib/wire";
import { metrics } from "./metrics";

/** Runs of the whole-video overview: one per pixel of the window (at least this many). Finer
 * would only be drawn as bands of several runs a pixel column, at the cost of the zoom. */
const OVERVIEW_MIN_BINS = 1024;
/** Up to this many frames are fetched record by record (a dozen fields: about 1 MB). */
const MAX_RECORDS = 20_000;
/** How long the view must rest before its range is fetched (a zoom is many wheel steps). */
export const SETTLE_MS = 120;

export async function fetchPlotted(
  analysisId: number,
  fields: readonly string[],
  range: { start: number; end: number },
  bins: number | null,
  signal?: AbortSignal,
): Promise<Plotted> {
  const q = new URLSearchParams({ fields: fields.join(","), start: String(range.start), end: String(range.end) });
  if (bins !== null) q.set("bins", String(bins));
  const response = await fetch(`/api/analyses/${analysisId}/columns?${q.toString()}`, { signal });
  if (!response.ok) {
    const body = (await response.json().catch(() => null)) as { detail?: unknown } | null;
    throw new Error(`curves: ${typeof body?.detail === "string" ? body.detail : response.statusText}`);
  }
  return plotted(readWire(await response.arrayBuffer()), fields);
}

/** The range to fetch for `view`: the view and half its span either side, within the video. */
export function detailRange(view: View, total: number): { start: number; end: number } {
  const span = view.end - view.start;
  return { start: Math.max(0, Math.floor(view.start - span / 2)), end: Math.min(total, Math.ceil(view.end + span / 2)) };
}

export function useCurveData(
  analysisId: number | null,
  fields: readonly string[],
  total: number,
  view: View,
  widthPx: number,
): { overview: Plotted | null; shown: Plotted | null; detail: Plotted | null; error: string | null } {
  const [overview, setOverview] = useState<Plotted | null>(null);
  const [detail, setDetail] = useState<Plotted | null>(null);
  const [error, setError] = useState<string | null>(null);
  const key = fields.join(",");

  // biome-ignore lint/correctness/useExhaustiveDependencies: fetched once per analysis (a wider window later fetches its own detail)
  useEffect(() => {
    setOverview(null);
    setDetail(null);
    setError(null);
    if (analysisId === null || total < 1) return;
    const abort = new AbortController();
    const bins = total <= MAX_RECORDS ? null : Math.max(OVERVIEW_MIN_BINS, Math.ceil(widthPx));
    fetchPlotted(analysisId, key.split(","), { start: 0, end: total }, bins, abort.signal).then(
      (p) => {
        metrics.overviewAt = performance.now();
        setOverview(p);
      },
      (e: Error) => {
        if (!abort.signal.aborted) setError(e.message);
      },
    );
    return () => abort.abort();
  }, [analysisId, total, key]);

  // A zoomed view the overview is too coarse for: its own range.
  const needsDetail = overview !== null && !covers(overview, view, widthPx) && !(detail && covers(detail, view, widthPx));
  useEffect(() => {
    if (!needsDetail || analysisId === null) return;
    const abort = new AbortController();
    const range = detailRange(view, total);
    const bins = range.end - range.start <= MAX_RECORDS ? null : Math.max(2048, 2 * Math.ceil(widthPx));
    fetchPlotted(analysisId, key.split(","), range, bins, abort.signal).then(setDetail, (e: Error) => {
      if (!abort.signal.aborted) setError(e.message);
    });
    return () => abort.abort();
  }, [needsDetail, analysisId, view, total, widthPx, key]);

  const shown = useMemo(() => (detail && covers(detail, view, widthPx) ? detail : overview), [detail, overview, view, widthPx]);
  return { overview, shown, detail, error };
}
