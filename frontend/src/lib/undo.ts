// Undo and redo over whole states (pure): an edit pushes, undo steps back, redo forward again.

export interface UndoStack<T> {
  readonly past: readonly T[];
  readonly present: T;
  readonly future: readonly T[];
}

/** How many states back undo can go. */
export const UNDO_LIMIT = 500;

export function start<T>(present: T): UndoStack<T> {
  return { past: [], present, future: [] };
}

/** A new present after an edit (the redo branch is dropped, as in every editor). */
export function push<T>(stack: UndoStack<T>, next: T): UndoStack<T> {
  return { past: [...stack.past, stack.present].slice(-UNDO_LIMIT), present: next, future: [] };
}

export function undo<T>(stack: UndoStack<T>): UndoStack<T> {
  const previous = stack.past[stack.past.length - 1];
  if (previous === undefined) return stack;
  return { past: stack.past.slice(0, -1), present: previous, future: [stack.present, ...stack.future] };
}

export function redo<T>(stack: UndoStack<T>): UndoStack<T> {
  const next = stack.future[0];
  if (next === undefined) return stack;
  return { past: [...stack.past, stack.present], present: next, future: stack.future.slice(1) };
}
