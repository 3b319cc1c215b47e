// Editing one expert tier: an undo stack of whole states, saved automatically a moment after
// each change, one save at a time, each based on the version last seen. A save refused as
// stale (another expert saved first) stops saving and holds both versions until the user
// keeps one; the other stays in the tier's history (or, "keep both", becomes its own tier).
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import { api, errorText, must, SIGNED_IN, type Tier } from "../api/client";
import { sameSegments } from "../lib/edit";
import type { Seg } from "../lib/segments";
import { push, redo, start, type UndoStack, undo } from "../lib/undo";

/** Quiet time after an edit before it is saved (a drag or a burst of nudges saves once). */
export const SAVE_DELAY_MS = 350;
const SESSION_ENDED = "not saved: your session ended (your edits are kept here; they save once you sign in again)";

export type SaveState = "saved" | "pending" | "saving" | "conflict" | "error";

export interface Conflict {
  readonly message: string;
  readonly mine: readonly Seg[];
  readonly theirs: Tier;
}

export interface TierEditor {
  readonly tier: Tier | null;
  /** What the lane shows: the drag preview, else the present state. */
  readonly segments: readonly Seg[];
  /** The present state (what edits apply to, also during a drag). */
  readonly present: readonly Seg[];
  readonly canUndo: boolean;
  readonly canRedo: boolean;
  readonly save: SaveState;
  readonly error: string | null;
  readonly conflict: Conflict | null;
  edit(next: readonly Seg[]): void;
  preview(segments: readonly Seg[] | null): void;
  undo(): void;
  redo(): void;
  keepMine(): void;
  keepTheirs(): void;
  keepBoth(): Promise<Tier | null>;
  /** Adopt a newer server state (after a restore), as an undoable step. */
  adopt(tier: Tier): void;
}

const plain = (segments: readonly Seg[]): Seg[] => segments.map((s) => ({ start_frame: s.start_frame, end_frame: s.end_frame, label: s.label }));

export function useTierEditor(tier: Tier | null, onSaved: (tier: Tier) => void): TierEditor {
  const [base, setBase] = useState<Tier | null>(tier);
  const [stack, setStack] = useState<UndoStack<readonly Seg[]>>(start(tier?.segments ?? []));
  const [drag, setDrag] = useState<readonly Seg[] | null>(null);
  const [saving, setSaving] = useState(false);
  const [error, setError] = useState<string | null>(null);
  const [conflict, setConflict] = useState<Conflict | null>(null);
  const saved = useRef(onSaved);
  saved.current = onSaved;

  // A different tier to edit: start over from its stored state.
  const tierId = tier?.id ?? null;
  // biome-ignore lint/correctness/useExhaustiveDependencies: only a change of tier starts over, not a newer copy of the same one
  useEffect(() => {
    setBase(tier);
    setStack(start(plain(tier?.segments ?? [])));
    setDrag(null);
    setConflict(null);
    setError(null);
  }, [tierId]); // only a change of tier starts over, not a newer copy of the same one

  const dirty = base !== null && !sameSegments(stack.present, base.segments);

  useEffect(() => {
    if (!base || !dirty || saving || conflict || error) return; // after an error: the retry below, or the next edit
    const handle = window.setTimeout(() => {
      const segments = plain(stack.present);
      setSaving(true);
      void api
        .PUT("/api/tiers/{tier_id}", { params: { path: { tier_id: base.id } }, body: { version: base.version, segments } })
        .then(({ data, error: failure, response }) => {
          if (data) {
            setBase(data);
            setError(null);
            saved.current(data);
          } else if (response.status === 409 && failure && typeof failure === "object" && "current" in failure) {
            const body = failure as { detail: string; current: Tier };
            setConflict({ message: body.detail, mine: segments, theirs: body.current });
          } else if (response.status === 401) {
            setError(SESSION_ENDED);
          } else {
            setError(`not saved: ${errorText(failure, `${response.status} ${response.statusText}`)}`);
          }
        })
        .catch(() => setError("not saved: the server cannot be reached (your edits are kept here; they save when it is back)"))
        .finally(() => setSaving(false));
    }, SAVE_DELAY_MS);
    return () => window.clearTimeout(handle);
  }, [base, stack.present, dirty, saving, conflict, error]);

  // Retry after a network error: the effect above runs again when `error` clears.
  useEffect(() => {
    if (!error?.includes("cannot be reached")) return;
    const handle = window.setTimeout(() => setError(null), 3000);
    return () => window.clearTimeout(handle);
  }, [error]);

  // Signed in again after the session ended: save what was held back.
  useEffect(() => {
    if (error !== SESSION_ENDED) return;
    const resume = (): void => setError(null);
    window.addEventListener(SIGNED_IN, resume);
    return () => window.removeEventListener(SIGNED_IN, resume);
  }, [error]);

  // Leaving with unsaved edits asks first.
  useEffect(() => {
    if (!dirty && !saving) return;
    const warn = (e: BeforeUnloadEvent): void => e.preventDefault();
    window.addEventListener("beforeunload", warn);
    return () => window.removeEventListener("beforeunload", warn);
  }, [dirty, saving]);

  const edit = useCallback((next: readonly Seg[]) => {
    setDrag(null);
    setError(null); // a new edit tries to save again
    setStack((s) => (sameSegments(s.present, next) ? s : push(s, next)));
  }, []);

  const keepTheirs = useCallback(() => {
    if (!conflict) return;
    setBase(conflict.theirs);
    setStack((s) => push(s, plain(conflict.theirs.segments))); // Ctrl+Z brings yours back
    setConflict(null);
    saved.current(conflict.theirs);
  }, [conflict]);

  const keepBoth = useCallback(async (): Promise<Tier | null> => {
    if (!conflict) return null;
    const mine = conflict.mine;
    const name = `${conflict.theirs.name} (my version)`;
    try {
      const copy = await must(
        api.POST("/api/videos/{video_id}/tiers", {
          params: { path: { video_id: conflict.theirs.video_id } },
          body: { name, annotator: conflict.theirs.annotator ?? null, segments: plain(mine) },
        }),
      );
      keepTheirs();
      return copy;
    } catch (e) {
      setError(`your version was not saved as a new tier: ${(e as Error).message}`);
      return null;
    }
  }, [conflict, keepTheirs]);

  return useMemo(
    () => ({
      tier: base,
      segments: drag ?? stack.present,
      present: stack.present,
      canUndo: stack.past.length > 0,
      canRedo: stack.future.length > 0,
      save: conflict ? "conflict" : error ? "error" : saving ? "saving" : dirty ? "pending" : "saved",
      error,
      conflict,
      edit,
      preview: setDrag,
      undo: () => {
        setError(null);
        setStack(undo);
      },
      redo: () => {
        setError(null);
        setStack(redo);
      },
      keepMine: () => {
        if (!conflict) return;
        setBase(conflict.theirs); // saving resumes, based on their version: theirs stays in the history
        setConflict(null);
      },
      keepTheirs,
      keepBoth,
      adopt: (next: Tier) => {
        setBase(next);
        setStack((s) => push(s, plain(next.segments)));
        saved.current(next);
      },
    }),
    [base, drag, stack, conflict, error, saving, dirty, edit, keepTheirs, keepBoth],
  );
}
