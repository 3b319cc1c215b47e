// The dataset table in the paper's Table 4 layout: groups x conditions x videos. Pure.

/** A row of the agreement table as the server sends it. */
export interface ScoredVideo {
  readonly video_id: number;
  readonly title: string;
  readonly tags: readonly string[];
  readonly jaccard: number | null;
}

/** One condition of a group, its videos and their mean. */
export interface ConditionCell {
  readonly condition: string;
  readonly videos: readonly ScoredVideo[];
  readonly mean: number | null;
}

/** One condition group with its conditions and the group's mean. */
export interface GroupRow {
  readonly group: string;
  readonly conditions: readonly ConditionCell[];
  readonly mean: number | null;
  readonly minimum: number | null;
}

/** The value of a `key:value` tag, or null. */
export function tagValue(tags: readonly string[], key: string): string | null {
  const prefix = `${key}:`;
  const tag = tags.find((t) => t.startsWith(prefix));
  return tag === undefined ? null : tag.slice(prefix.length);
}

const mean = (values: number[]): number | null =>
  values.length ? values.reduce((a, b) => a + b, 0) / values.length : null;

/** Videos grouped by their `group:` and `condition:` tags; null when none carries both. */
export function table4(rows: readonly ScoredVideo[]): GroupRow[] | null {
  const groups = new Map<string, Map<string, ScoredVideo[]>>();
  for (const row of rows) {
    const group = tagValue(row.tags, "group");
    const condition = tagValue(row.tags, "condition");
    if (group === null || condition === null) continue;
    const conditions = groups.get(group) ?? new Map<string, ScoredVideo[]>();
    conditions.set(condition, [...(conditions.get(condition) ?? []), row]);
    groups.set(group, conditions);
  }
  if (groups.size === 0) return null;
  const scores = (videos: readonly ScoredVideo[]): number[] =>
    videos.map((v) => v.jaccard).filter((j): j is number => j !== null);
  return [...groups.entries()].map(([group, conditions]) => {
    const cells = [...conditions.entries()].map(([condition, videos]) => ({
      condition,
      videos: [...videos].sort((a, b) => a.title.localeCompare(b.title)),
      mean: mean(scores(videos)),
    }));
    const all = cells.flatMap((c) => scores(c.videos));
    return { group, conditions: cells, mean: mean(all), minimum: all.length ? Math.min(...all) : null };
  });
}

/** Rows sorted by a key, nulls last whatever the direction. */
export function sortRows<T>(rows: readonly T[], key: (row: T) => number | string | null, descending: boolean): T[] {
  return [...rows].sort((a, b) => {
    const ka = key(a);
    const kb = key(b);
    if (ka === null && kb === null) return 0;
    if (ka === null) return 1;
    if (kb === null) return -1;
    const order = ka < kb ? -1 : ka > kb ? 1 : 0;
    return descending ? -order : order;
  });
}
