// Which comment the playhead is in. Pure.

export interface Anchored {
  readonly id: number;
  readonly frame: number;
}

/** The last comment at or before ``frame`` in a list sorted by frame, or null before the first. */
export function currentComment(comments: readonly Anchored[], frame: number): number | null {
  let found: number | null = null;
  for (const c of comments) {
    if (c.frame > frame) break;
    found = c.id;
  }
  return found;
}
