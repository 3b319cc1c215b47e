import { describe, expect, test } from "vitest";
import { LruCache, prefetchOrder } from "../../frontend/src/lib/cache";
import { actionFor, EDIT_KEY_HELP, KEY_HELP } from "../../frontend/src/lib/keys";
import { followedAddress, parseRoute, reviewHref } from "../../frontend/src/lib/route";
import { sortRows, table4, tagValue } from "../../frontend/src/lib/table4";

const press = (key: string, mods: Partial<{ shiftKey: boolean; ctrlKey: boolean; metaKey: boolean; altKey: boolean }> = {}) => ({
  key,
  shiftKey: false,
  ctrlKey: false,
  metaKey: false,
  altKey: false,
  ...mods,
});

describe("keyboard", () => {
  test("the review keys", () => {
    expect(actionFor(press(" "))).toEqual({ kind: "togglePlay" });
    expect(actionFor(press("ArrowRight"))).toEqual({ kind: "step", frames: 1 });
    expect(actionFor(press("ArrowLeft"))).toEqual({ kind: "step", frames: -1 });
    expect(actionFor(press("ArrowRight", { shiftKey: true }))).toEqual({ kind: "stepSeconds", seconds: 1 });
    // CVAT's keys for a frame back and forward, and with Shift a second.
    expect(actionFor(press("d"))).toEqual({ kind: "step", frames: -1 });
    expect(actionFor(press("f"))).toEqual({ kind: "step", frames: 1 });
    expect(actionFor(press("F", { shiftKey: true }))).toEqual({ kind: "stepSeconds", seconds: 1 });
    expect(actionFor(press("D", { shiftKey: true }))).toEqual({ kind: "stepSeconds", seconds: -1 });
    expect(actionFor(press("[", {}))).toEqual({ kind: "boundary", direction: -1 });
    expect(actionFor(press("]"))).toEqual({ kind: "boundary", direction: 1 });
    expect(actionFor(press("+"))?.kind).toBe("zoom");
    expect(actionFor(press("Home"))).toEqual({ kind: "home" });
    expect(actionFor(press("v"))).toEqual({ kind: "view3d" });
    expect(actionFor(press("c"))).toEqual({ kind: "comment" });
    expect(actionFor(press("End"))).toEqual({ kind: "end" });
    expect(actionFor(press("?", { shiftKey: true }))).toEqual({ kind: "help" });
  });

  test("browser shortcuts with Ctrl, Cmd or Alt are left alone", () => {
    expect(actionFor(press("ArrowRight", { ctrlKey: true }))).toBeNull();
    expect(actionFor(press("+", { metaKey: true }))).toBeNull();
    expect(actionFor(press("q"))).toBeNull();
    expect(actionFor(press("ArrowLeft", { altKey: true }))).toBeNull(); // the browser's back
  });

  test("annotation keys", () => {
    expect(actionFor(press("1"))).toEqual({ kind: "label", index: 0 });
    expect(actionFor(press("3"))).toEqual({ kind: "label", index: 2 });
    expect(actionFor(press("0"))).toEqual({ kind: "clear" });
    expect(actionFor(press("Enter"))).toEqual({ kind: "split" });
    expect(actionFor(press("Delete"))).toEqual({ kind: "merge" });
    expect(actionFor(press("ArrowRight", { altKey: true, shiftKey: true }))).toEqual({ kind: "nudge", frames: 1 });
    expect(actionFor(press("ArrowLeft", { altKey: true, shiftKey: true }))).toEqual({ kind: "nudge", frames: -1 });
    expect(actionFor(press("z", { ctrlKey: true }))).toEqual({ kind: "undo" });
    expect(actionFor(press("z", { metaKey: true }))).toEqual({ kind: "undo" });
    expect(actionFor(press("Z", { ctrlKey: true, shiftKey: true }))).toEqual({ kind: "redo" });
    expect(actionFor(press("z", { metaKey: true, shiftKey: true }))).toEqual({ kind: "redo" });
    expect(actionFor(press("y", { ctrlKey: true }))).toEqual({ kind: "redo" });
    expect(actionFor(press("y", { metaKey: true }))).toBeNull();
    expect(actionFor(press("E", { shiftKey: true }))).toEqual({ kind: "cycleTier" });
    for (const [k, kind] of [["n", "newTier"], ["h", "history"], ["i", "importEaf"], ["x", "exportTiers"]] as const) {
      expect(actionFor(press(k))?.kind).toBe(kind);
    }
  });

  test("the help lists every key group", () => {
    const keys = KEY_HELP.map(([k]) => k).join(" ");
    for (const k of ["Space", "Shift", "[", "Home", "?"]) expect(keys).toContain(k);
    const edit = EDIT_KEY_HELP.map(([k]) => k).join(" ");
    for (const k of ["1 / 2 / 3", "Enter", "Delete", "Alt + Shift", "Ctrl + Z", "Ctrl + Y", "e", "n", "h", "i", "x"]) expect(edit).toContain(k);
  });
});

describe("routes", () => {
  test("parse and build", () => {
    expect(parseRoute("")).toEqual({ page: "library" });
    expect(parseRoute("#/")).toEqual({ page: "library" });
    expect(parseRoute("#/videos/12?frame=300&analysis=4")).toEqual({ page: "review", videoId: 12, frame: 300, analysis: 4 });
    expect(parseRoute("#/videos/12?frame=abc")).toEqual({ page: "review", videoId: 12, frame: null, analysis: null });
    expect(parseRoute("#/dataset?truth=human%20expert")).toEqual({ page: "dataset", truth: "human expert", tag: null });
    expect(parseRoute("#/nowhere").page).toBe("missing");
    expect(parseRoute(reviewHref(3, 41, 2))).toEqual({ page: "review", videoId: 3, frame: 41, analysis: 2 });
  });
});

describe("dataset table", () => {
  const rows = [
    { video_id: 1, title: "b", tags: ["group:terrain", "condition:sea"], jaccard: 0.8 },
    { video_id: 2, title: "a", tags: ["group:terrain", "condition:sea"], jaccard: 0.9 },
    { video_id: 3, title: "c", tags: ["group:terrain", "condition:snow"], jaccard: null },
    { video_id: 4, title: "d", tags: ["group:altitude", "condition:2000 ft"], jaccard: 0.5 },
    { video_id: 5, title: "e", tags: ["demo"], jaccard: 1 },
  ];

  test("groups x conditions x videos with means and minimum", () => {
    const table = table4(rows);
    expect(table).not.toBeNull();
    const terrain = table?.find((g) => g.group === "terrain");
    expect(terrain?.conditions.map((c) => c.condition)).toEqual(["sea", "snow"]);
    expect(terrain?.conditions[0]?.videos.map((v) => v.title)).toEqual(["a", "b"]);
    expect(terrain?.conditions[0]?.mean).toBeCloseTo(0.85, 9);
    expect(terrain?.conditions[1]?.mean).toBeNull();
    expect(terrain?.minimum).toBe(0.8);
    expect(table?.find((g) => g.group === "altitude")?.mean).toBe(0.5);
  });

  test("no layout without group and condition tags", () => {
    expect(table4([{ video_id: 1, title: "x", tags: ["demo"], jaccard: 1 }])).toBeNull();
    expect(tagValue(["group:a:b"], "group")).toBe("a:b");
  });

  test("sorting keeps missing values last both ways", () => {
    const key = (r: (typeof rows)[number]) => r.jaccard;
    expect(sortRows(rows, key, false).map((r) => r.video_id)).toEqual([4, 1, 2, 5, 3]);
    expect(sortRows(rows, key, true).map((r) => r.video_id)).toEqual([5, 2, 1, 4, 3]);
  });
});

describe("frame cache", () => {
  test("least recently used goes first and is released", () => {
    const released: number[] = [];
    const cache = new LruCache<number, number>(2, (v) => released.push(v));
    cache.set(1, 10);
    cache.set(2, 20);
    cache.get(1);
    cache.set(3, 30);
    expect(cache.has(2)).toBe(false);
    expect(cache.has(1)).toBe(true);
    expect(released).toEqual([20]);
    cache.clear();
    expect(released.sort()).toEqual([10, 20, 30]);
    expect(cache.size).toBe(0);
  });

  test("prefetch looks ahead in the direction of travel, inside the video", () => {
    expect(prefetchOrder(5, 1, 3, 1, 100)).toEqual([6, 7, 8, 4]);
    expect(prefetchOrder(1, -1, 3, 2, 100)).toEqual([0, 2, 3]);
    expect(prefetchOrder(98, 1, 3, 0, 100)).toEqual([99]);
  });
});

describe("the address following the playhead", () => {
  test("is written while it shows this video, and not once a link has moved it elsewhere", () => {
    expect(followedAddress("#/videos/3?frame=5", 3, 6, 2)).toBe("#/videos/3?frame=6&analysis=2");
    expect(followedAddress("#/videos/3", 3, 0)).toBe("#/videos/3?frame=0");
    expect(followedAddress("#/dataset", 3, 6)).toBeNull(); // a link followed in the meantime
    expect(followedAddress("#/videos/4?frame=1", 3, 6)).toBeNull(); // another video
    expect(followedAddress("#/debrief/3", 3, 6)).toBeNull();
  });
});
