// The analysis form's parameters in the method's steps, in the order the server lists them
// (the server says which step each belongs to; see pipeline/method/params.py, STEPS).

interface FieldLike {
  name: string;
  step: string;
}

export interface StepGroup<F extends FieldLike> {
  step: string;
  fields: F[];
}

/** Consecutive fields of one step as one group; a step is never split or reordered. */
export function groupBySteps<F extends FieldLike>(fields: readonly F[]): StepGroup<F>[] {
  const groups: StepGroup<F>[] = [];
  for (const field of fields) {
    const last = groups[groups.length - 1];
    if (last && last.step === field.step) last.fields.push(field);
    else groups.push({ step: field.step, fields: [field] });
  }
  return groups;
}

/** How many of a group's fields differ from the preset (shown beside the step's title). */
export function changedIn(group: StepGroup<FieldLike>, edits: Readonly<Record<string, unknown>>): number {
  return group.fields.filter((f) => f.name in edits).length;
}
