// The order of a video's lanes: the method's tiers first (as the server lists them, by
// analysis), then the expert tiers in the order the user chose, kept in the browser as a
// list of ids. Tiers the list does not name yet (new, imported) follow in the server's order.
// Pure: the page reads and writes the list.

interface Ordered {
  readonly id: number;
  readonly kind: string;
}

/** The tiers in lane order: method tiers, then expert tiers by `order`, then the rest. */
export function orderTiers<T extends Ordered>(tiers: readonly T[], order: readonly number[]): T[] {
  const rank = new Map(order.map((id, i) => [id, i]));
  const experts = tiers
    .map((t, i) => ({ t, i }))
    .filter(({ t }) => t.kind !== "method")
    .sort((a, b) => (rank.get(a.t.id) ?? order.length + a.i) - (rank.get(b.t.id) ?? order.length + b.i))
    .map(({ t }) => t);
  return [...tiers.filter((t) => t.kind === "method"), ...experts];
}

/** The expert tiers' ids with `id` moved `delta` places (clamped at either end). */
export function moveTier<T extends Ordered>(ordered: readonly T[], id: number, delta: number): number[] {
  const ids = ordered.filter((t) => t.kind !== "method").map((t) => t.id);
  const from = ids.indexOf(id);
  if (from < 0) return ids;
  const to = Math.min(Math.max(from + delta, 0), ids.length - 1);
  ids.splice(to, 0, ...ids.splice(from, 1));
  return ids;
}

/** A stored order as it was written (ids only; anything else reads as no order). */
export function parseOrder(text: string | null): number[] {
  try {
    const ids: unknown = JSON.parse(text ?? "[]");
    return Array.isArray(ids) ? ids.filter((v): v is number => Number.isInteger(v)) : [];
  } catch {
    return [];
  }
}

/** Where a video's lane order is kept in the browser. */
export function orderKey(videoId: number): string {
  return `spinphase.tierOrder.${videoId}`;
}
