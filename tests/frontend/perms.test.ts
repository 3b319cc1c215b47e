import { describe, expect, test } from "vitest";
import { currentComment } from "../../frontend/src/lib/comments";
import { can, needs, type Perm } from "../../frontend/src/lib/perms";
import { parseRoute } from "../../frontend/src/lib/route";

const ALL: Perm[] = ["read", "upload", "analyse", "annotate", "export", "comment", "delete", "admin"];

describe("permissions", () => {
  test("nothing without a session, exactly what the server sent with one", () => {
    for (const perm of ALL) expect(can(null, perm)).toBe(false);
    const expert = { permissions: ["analyse", "annotate", "export", "read"] };
    expect(ALL.filter((p) => can(expert, p))).toEqual(["read", "analyse", "annotate", "export"]);
  });

  test("a refusal names who may", () => {
    expect(needs("annotate")).toBe("only an expert or an admin may do this");
    expect(needs("upload")).toContain("instructor");
  });

  test("the account pages have routes", () => {
    expect(parseRoute("#/account")).toEqual({ page: "account" });
    expect(parseRoute("#/admin")).toEqual({ page: "admin" });
    expect(parseRoute("#/admins").page).toBe("missing");
  });
});

describe("comments", () => {
  test("the playhead is in the last comment at or before it", () => {
    const list = [
      { id: 7, frame: 10 },
      { id: 3, frame: 10 },
      { id: 9, frame: 40 },
    ];
    expect(currentComment(list, 0)).toBeNull();
    expect(currentComment(list, 10)).toBe(3);
    expect(currentComment(list, 39)).toBe(3);
    expect(currentComment(list, 40)).toBe(9);
    expect(currentComment([], 5)).toBeNull();
  });
});
