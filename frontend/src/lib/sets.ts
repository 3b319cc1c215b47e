// Small pure helpers for sets held in React state (a new set each time, so React sees the change).

/** A copy of ``set`` with ``item`` added, or removed when it was there. */
export function toggled<T>(set: ReadonlySet<T>, item: T): Set<T> {
  const next = new Set(set);
  if (next.has(item)) next.delete(item);
  else next.add(item);
  return next;
}
