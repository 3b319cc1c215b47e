// The review page's keyboard: each key's action (lib/keys) applied to the page through the
// commands it is given. The handler is rebuilt every render and read through a ref, so a key
// pressed right after the page loads already sees the loaded tiers (no stale closure between
// render and effect), and one listener serves the page's whole life.
import { useEffect, useRef } from "react";
import type { Episode, Me, Tier } from "../../api/client";
import type { TierEditor } from "../../components/useTierEditor";
import { boundariesOf } from "../../lib/edit";
import { editCommand, isEditAction, LOCKED_ONLY, NO_TIER } from "../../lib/edit-commands";
import { episodeAt, episodeView, stepEpisode } from "../../lib/episodes";
import { framesIn, type Rate } from "../../lib/format";
import { actionFor } from "../../lib/keys";
import { can, needs } from "../../lib/perms";
import { nextBoundary, previousBoundary } from "../../lib/segments";
import { fullView, type View } from "../../lib/timeline-math";

export type ReviewDialog = "new" | "history" | "import" | "export";

/** What the keys read: the page's state at this render. */
export interface ReviewKeyState {
  readonly frame: number;
  readonly total: number;
  readonly rate: Rate;
  readonly me: Me | null;
  readonly tiers: readonly Tier[];
  readonly editId: number | null;
  readonly editor: TierEditor;
  readonly selected: number | null;
  /** Every tier boundary on the timeline (what `[` and `]` walk when no tier is edited). */
  readonly boundaries: readonly number[];
  readonly episodes: readonly Episode[];
  readonly analysisDone: boolean;
  readonly help: boolean;
  readonly dialog: ReviewDialog | null;
}

/** What the keys do to the page. */
export interface ReviewKeyCommands {
  seek(frame: number): void;
  setView(change: (view: View) => View): void;
  zoomAtPlayhead(factor: number): void;
  togglePlay(): void;
  say(message: string | null): void;
  select(frame: number | null): void;
  editTier(id: number): void;
  openDialog(dialog: ReviewDialog | null): void;
  toggleHelp(open?: boolean): void;
  toggle3d(open?: boolean): void;
  pickEaf(): void;
  composeComment(): void;
}

/** Whether keys go to a text field or a list (checkboxes and buttons keep the shortcuts). */
export function typesText(target: EventTarget | null): boolean {
  if (!(target instanceof HTMLElement)) return false;
  if (target instanceof HTMLInputElement) return !["checkbox", "radio", "button", "range"].includes(target.type);
  return target instanceof HTMLSelectElement || target instanceof HTMLTextAreaElement || target.isContentEditable;
}

export function useReviewKeys(state: ReviewKeyState, commands: ReviewKeyCommands): void {
  const handler = useRef<(e: KeyboardEvent) => void>(() => undefined);
  handler.current = (e: KeyboardEvent): void => onKey(e, state, commands);
  useEffect(() => {
    const listen = (e: KeyboardEvent): void => handler.current(e);
    window.addEventListener("keydown", listen);
    return () => window.removeEventListener("keydown", listen);
  }, []);
}

function onKey(e: KeyboardEvent, s: ReviewKeyState, c: ReviewKeyCommands): void {
  if (typesText(e.target)) return; // typing in a field is not a command
  const action = actionFor(e);
  if (!action) return;
  const modal = s.dialog !== null || s.help || s.editor.conflict !== null;
  if (modal && action.kind !== "close" && action.kind !== "help") return; // a dialog has the keys
  if ((action.kind === "split" || action.kind === "merge") && e.target instanceof HTMLButtonElement) return; // Enter presses the button
  e.preventDefault();
  const { frame: f, total, editor } = s;
  const present = editor.present;
  if (isEditAction(action)) {
    if (!can(s.me, "annotate")) {
      c.say(`Editing tiers: ${needs("annotate")} (you are ${s.me?.user.role ?? "not signed in"}).`);
      return;
    }
    const out = editCommand(action, { present, frame: f, total, vocabulary: editor.tier?.vocabulary ?? null, selected: s.selected });
    if (out.message !== undefined) c.say(out.message);
    if (out.segments !== undefined) editor.edit(out.segments);
    if (out.selected !== undefined) c.select(out.selected);
    if (out.seek !== undefined) c.seek(out.seek);
    return;
  }
  switch (action.kind) {
    case "undo":
      editor.undo();
      break;
    case "redo":
      editor.redo();
      break;
    case "cycleTier": {
      // In lane order, past the reference tier: it is locked against edits.
      const experts = s.tiers.filter((t) => t.kind === "expert" && !t.reference);
      if (experts.length === 0) {
        if (s.tiers.some((t) => t.reference)) c.say(LOCKED_ONLY);
        else c.openDialog("new");
        break;
      }
      const i = experts.findIndex((t) => t.id === s.editId);
      c.editTier((experts[(i + 1) % experts.length] as Tier).id);
      break;
    }
    case "newTier":
      c.openDialog("new");
      break;
    case "history":
      if (editor.tier) c.openDialog("history");
      else c.say(NO_TIER);
      break;
    case "importEaf":
      c.pickEaf();
      break;
    case "exportTiers":
      c.openDialog("export");
      break;
    case "view3d":
      if (s.analysisDone) c.toggle3d();
      else c.say("The 3D view shows an analysis: choose a finished one first.");
      break;
    case "comment":
      c.composeComment();
      break;
    case "togglePlay":
      c.togglePlay();
      break;
    case "step":
      c.seek(f + action.frames);
      break;
    case "stepSeconds":
      c.seek(f + action.seconds * framesIn(1, s.rate));
      break;
    case "boundary": {
      // While a tier is edited, [ and ] walk its own boundaries (those that can be moved).
      const walked = editor.tier ? boundariesOf(present) : s.boundaries;
      const b = action.direction < 0 ? previousBoundary(walked, f) : nextBoundary(walked, f);
      if (b !== null) {
        c.seek(Math.min(b, total - 1));
        c.select(boundariesOf(present).includes(b) ? b : null);
      }
      break;
    }
    case "zoom":
      c.zoomAtPlayhead(action.factor);
      break;
    case "episode": {
      const i = stepEpisode(s.episodes, f, action.direction);
      if (i === null) c.say(s.episodes.length === 0 ? "No spin in this flight." : `No ${action.direction > 0 ? "later" : "earlier"} spin.`);
      else c.seek((s.episodes[i] as Episode).start_frame);
      break;
    }
    case "zoomEpisode": {
      const i = episodeAt(s.episodes, f);
      if (i === null) c.setView(() => fullView(total));
      else {
        const spinView = episodeView(s.episodes[i] as Episode, total, s.rate.num / s.rate.den);
        c.setView((v) => (v.start === spinView.start && v.end === spinView.end ? fullView(total) : spinView));
      }
      break;
    }
    case "home":
      c.seek(0);
      break;
    case "end":
      c.seek(total - 1);
      break;
    case "help":
      c.toggleHelp();
      break;
    case "close":
      // Esc closes what is open, the innermost first: help and dialogs, else the 3D view.
      if (!s.help && s.dialog === null) c.toggle3d(false);
      c.toggleHelp(false);
      c.openDialog(null);
      c.say(null);
      break;
  }
}
