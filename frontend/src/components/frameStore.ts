// Frames and their details for the review page: fetched once, decoded off the main thread
// (createImageBitmap), kept in bounded caches, prefetched ahead of the playhead so stepping
// shows the next frame at once.
import { api, type FrameDetail, urls } from "../api/client";
import { LruCache } from "../lib/cache";

const MAX_IN_FLIGHT = 4;
const MAX_QUEUED = 24;

interface Task {
  readonly key: string;
  readonly frame: number;
  readonly run: () => Promise<unknown>;
  readonly drop: () => void;
  readonly urgent: boolean;
}

export class FrameStore {
  private readonly images = new LruCache<number, ImageBitmap>(160, (b) => b.close());
  private readonly details = new LruCache<number, FrameDetail | null>(320);
  private readonly pending = new Map<string, Promise<unknown>>();
  private queue: Task[] = [];
  private inFlight = 0;
  private disposed = false;

  constructor(
    readonly videoId: number,
    readonly analysisId: number | null,
  ) {}

  peekImage(frame: number): ImageBitmap | undefined {
    return this.images.get(frame);
  }

  /** The detail if loaded: a value, null (the frame has none), or undefined (not loaded yet). */
  peekDetail(frame: number): FrameDetail | null | undefined {
    if (this.analysisId === null) return null;
    return this.details.has(frame) ? (this.details.get(frame) ?? null) : undefined;
  }

  image(frame: number, urgent = true): Promise<ImageBitmap> {
    const have = this.images.get(frame);
    if (have) return Promise.resolve(have);
    return this.once(`i${frame}`, frame, urgent, async () => {
      const response = await fetch(urls.frame(this.videoId, frame));
      if (!response.ok) throw new Error(`frame ${frame}: ${response.status}`);
      const bitmap = await createImageBitmap(await response.blob());
      if (this.disposed) bitmap.close();
      else this.images.set(frame, bitmap);
      return bitmap;
    }) as Promise<ImageBitmap>;
  }

  detail(frame: number, urgent = true): Promise<FrameDetail | null> {
    const analysisId = this.analysisId;
    if (analysisId === null) return Promise.resolve(null);
    if (this.details.has(frame)) return Promise.resolve(this.details.get(frame) ?? null);
    return this.once(`d${frame}`, frame, urgent, async () => {
      const { data, response } = await api.GET("/api/analyses/{analysis_id}/frames/{frame}", {
        params: { path: { analysis_id: analysisId, frame } },
      });
      // 404: the first frame (no predecessor) or outside the analysed fragment; no detail.
      const value = response.ok && data ? data : null;
      this.details.set(frame, value);
      return value;
    }) as Promise<FrameDetail | null>;
  }

  prefetch(frames: readonly number[]): void {
    for (const frame of frames) {
      if (!this.images.has(frame)) void this.image(frame, false).catch(() => undefined);
      if (this.analysisId !== null && !this.details.has(frame)) void this.detail(frame, false).catch(() => undefined);
    }
  }

  dispose(): void {
    this.disposed = true;
    for (const task of this.queue.splice(0)) task.drop();
    this.images.clear();
    this.details.clear();
  }

  /** The frames now on screen (the playhead's, and the one before it when blended): queued
   * loads of frames the playhead has already left (a key held down) that have not started
   * are dropped, so they do not wait in front of these. */
  focus(frames: readonly number[]): void {
    const stale = this.queue.filter((t) => t.urgent && !frames.includes(t.frame));
    if (!stale.length) return;
    this.queue = this.queue.filter((t) => !stale.includes(t));
    for (const task of stale) task.drop();
  }

  private once(key: string, frame: number, urgent: boolean, load: () => Promise<unknown>): Promise<unknown> {
    const existing = this.pending.get(key);
    if (existing) {
      const queued = this.queue.findIndex((t) => t.key === key);
      if (urgent && queued >= 0) {
        const [task] = this.queue.splice(queued, 1);
        if (task) this.queue.unshift({ ...task, urgent: true }); // now on screen: first, never dropped
      }
      return existing;
    }
    const run = new Promise<unknown>((resolve, reject) => {
      const task: Task = { key, frame, run: (): Promise<unknown> => load().then(resolve, reject), drop: () => reject(new Error("dropped")), urgent };
      // Urgent loads (the frame on screen) jump the prefetch queue; after a jump, prefetches
      // for where the playhead was are dropped rather than delaying where it is.
      if (urgent) this.queue.unshift(task);
      else this.queue.push(task);
      const waiting = this.queue.filter((t) => !t.urgent);
      for (const stale of waiting.slice(0, Math.max(0, waiting.length - MAX_QUEUED))) {
        this.queue.splice(this.queue.indexOf(stale), 1);
        stale.drop();
      }
      this.pump();
    }).finally(() => this.pending.delete(key));
    this.pending.set(key, run);
    return run;
  }

  private pump(): void {
    while (this.inFlight < MAX_IN_FLIGHT && this.queue.length && !this.disposed) {
      const task = this.queue.shift() as { run: () => Promise<unknown> };
      this.inFlight += 1;
      void task.run().finally(() => {
        this.inFlight -= 1;
        this.pump();
      });
    }
  }
}
