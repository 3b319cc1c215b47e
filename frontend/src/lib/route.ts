// Hash routes: `#/`, `#/videos/12?frame=300&analysis=4`, `#/dataset?truth=human%20expert`,
// `#/account`, `#/admin`, `#/students`, `#/students/3`, `#/debrief/12`. Pure.

export type Route =
  | { readonly page: "library" }
  | { readonly page: "review"; readonly videoId: number; readonly frame: number | null; readonly analysis: number | null }
  | { readonly page: "dataset"; readonly truth: string | null; readonly tag: string | null }
  | { readonly page: "account" }
  | { readonly page: "admin" }
  | { readonly page: "students" }
  | { readonly page: "student"; readonly studentId: number }
  | { readonly page: "debrief"; readonly videoId: number }
  | { readonly page: "missing"; readonly hash: string };

const whole = (text: string | null): number | null =>
  text !== null && /^\d+$/.test(text) ? Number.parseInt(text, 10) : null;

export function parseRoute(hash: string): Route {
  const body = hash.replace(/^#/, "") || "/";
  const [path = "/", query = ""] = body.split("?", 2);
  const params = new URLSearchParams(query);
  if (path === "/" || path === "") return { page: "library" };
  const review = /^\/videos\/(\d+)\/?$/.exec(path);
  if (review) {
    return {
      page: "review",
      videoId: Number.parseInt(review[1] as string, 10),
      frame: whole(params.get("frame")),
      analysis: whole(params.get("analysis")),
    };
  }
  const student = /^\/students\/(\d+)\/?$/.exec(path);
  if (student) return { page: "student", studentId: Number.parseInt(student[1] as string, 10) };
  const debrief = /^\/debrief\/(\d+)\/?$/.exec(path);
  if (debrief) return { page: "debrief", videoId: Number.parseInt(debrief[1] as string, 10) };
  if (path === "/students") return { page: "students" };
  if (path === "/account") return { page: "account" };
  if (path === "/admin") return { page: "admin" };
  if (path === "/dataset") return { page: "dataset", truth: params.get("truth"), tag: params.get("tag") };
  return { page: "missing", hash };
}

export function reviewHref(videoId: number, frame?: number, analysis?: number): string {
  const q = new URLSearchParams();
  if (frame !== undefined) q.set("frame", String(frame));
  if (analysis !== undefined) q.set("analysis", String(analysis));
  const text = q.toString();
  return `#/videos/${videoId}${text ? `?${text}` : ""}`;
}

/**
 * The review page's address for the playhead, to write over `current` (the address now), or
 * null when the address has moved to another page or video since the write was scheduled:
 * a link followed just before, whose hash change is not handled yet, is not written back over.
 */
export function followedAddress(current: string, videoId: number, frame: number, analysis?: number): string | null {
  const route = parseRoute(current);
  return route.page === "review" && route.videoId === videoId ? reviewHref(videoId, frame, analysis) : null;
}

export function debriefHref(videoId: number): string {
  return `#/debrief/${videoId}`;
}
