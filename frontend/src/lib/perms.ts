// What the signed-in user may do, from the permissions the server sent with the session. Pure.
// The server checks every request itself; this only keeps the app from offering what it would refuse.

export type Perm = "read" | "upload" | "analyse" | "annotate" | "export" | "comment" | "delete" | "teach" | "admin";

export interface HasPermissions {
  readonly permissions: readonly string[];
}

export function can(me: HasPermissions | null, perm: Perm): boolean {
  return me?.permissions.includes(perm) ?? false;
}

/** Why an action is not offered, in the words the button's title shows. */
export function needs(perm: Perm): string {
  const who: Record<Perm, string> = {
    read: "any signed-in user",
    upload: "an instructor or an admin",
    analyse: "an instructor, an expert or an admin",
    annotate: "an expert or an admin",
    export: "an instructor, an expert or an admin",
    comment: "an instructor, an expert, a student or an admin",
    teach: "an instructor or an admin",
    delete: "an admin",
    admin: "an admin",
  };
  return `only ${who[perm]} may do this`;
}
