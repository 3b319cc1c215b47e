import { useCallback, useEffect, useState } from "react";
import { api, type Me, setCsrf, SIGNED_IN, SIGNED_OUT } from "./api/client";
import { SessionContext } from "./components/account/SessionContext";
import { UserMenu } from "./components/account/UserMenu";
import { can } from "./lib/perms";
import { parseRoute, type Route } from "./lib/route";
import { AccountPage } from "./pages/AccountPage";
import { AdminPage } from "./pages/AdminPage";
import { DatasetPage } from "./pages/DatasetPage";
import { DebriefPage } from "./pages/DebriefPage";
import { LibraryPage } from "./pages/LibraryPage";
import { LoginPage } from "./pages/LoginPage";
import { ReviewPage } from "./pages/ReviewPage";
import { StudentPage } from "./pages/StudentPage";
import { StudentsPage } from "./pages/StudentsPage";

function useRoute(): Route {
  const [route, setRoute] = useState(() => parseRoute(window.location.hash));
  useEffect(() => {
    const changed = (): void => setRoute(parseRoute(window.location.hash));
    window.addEventListener("hashchange", changed);
    return () => window.removeEventListener("hashchange", changed);
  }, []);
  return route;
}

type SessionState =
  | { readonly state: "loading" }
  | { readonly state: "out"; readonly expired: boolean }
  | { readonly state: "in"; readonly me: Me }
  // The session ended under an open page: the page stays (with its unsaved work) under the sign-in.
  | { readonly state: "expired"; readonly me: Me };

/** Who is signed in: asked once at start; a 401 anywhere later asks to sign in again. */
function useSession(): [SessionState, (me: Me | null, expired?: boolean) => void] {
  const [session, setSession] = useState<SessionState>({ state: "loading" });
  const settle = useCallback((me: Me | null, expired = false) => {
    setCsrf(me?.csrf ?? null);
    setSession((was) => {
      if (me) return { state: "in", me };
      if (expired && (was.state === "in" || was.state === "expired")) return { state: "expired", me: was.me };
      return { state: "out", expired };
    });
    if (me) window.dispatchEvent(new Event(SIGNED_IN));
  }, []);
  useEffect(() => {
    api.GET("/api/session").then(
      ({ data }) => settle(data ?? null),
      () => settle(null),
    );
    const gone = (): void => settle(null, true);
    window.addEventListener(SIGNED_OUT, gone);
    return () => window.removeEventListener(SIGNED_OUT, gone);
  }, [settle]);
  return [session, settle];
}

export function App(): React.JSX.Element {
  const route = useRoute();
  const [session, settle] = useSession();
  if (session.state === "loading") return <div className="app" />;
  if (session.state === "out") {
    // The route stays in the address: after signing in the same page opens.
    return (
      <div className="app">
        <LoginPage expired={session.expired} onSignedIn={(me) => settle(me)} />
      </div>
    );
  }
  const { me } = session;
  if (me.user.role === "guest") return <SharedFlight me={me} route={route} />;
  return (
    <SessionContext.Provider value={me}>
      {session.state === "expired" && (
        <div className="modal" role="dialog" aria-label="session ended">
          <LoginPage expired onSignedIn={(again) => settle(again)} />
        </div>
      )}
      <div className="app" inert={session.state === "expired"}>
        <header className="topbar">
          <a className="brand" href="#/">
            <img src="/favicon.svg" alt="" width={20} height={20} /> SpinPhase
          </a>
          <nav>
            <a href="#/" className={route.page === "library" ? "active" : ""}>
              Library
            </a>
            <a href="#/dataset" className={route.page === "dataset" ? "active" : ""}>
              Dataset
            </a>
            {can(me, "teach") && (
              <a href="#/students" className={route.page === "students" || route.page === "student" ? "active" : ""}>
                Students
              </a>
            )}
            {me.user.role === "student" && (
              <a href={`#/students/${me.user.id}`} className={route.page === "student" ? "active" : ""}>
                My progress
              </a>
            )}
            {can(me, "admin") && (
              <a href="#/admin" className={route.page === "admin" ? "active" : ""}>
                Users
              </a>
            )}
            <a href="/api/docs">API</a>
          </nav>
          <UserMenu me={me} onSignedOut={() => settle(null)} />
        </header>
        <main>
          {route.page === "library" && <LibraryPage />}
          {route.page === "review" && (
            <ReviewPage key={route.videoId} videoId={route.videoId} initialFrame={route.frame} initialAnalysis={route.analysis} />
          )}
          {route.page === "dataset" && <DatasetPage truth={route.truth} tag={route.tag} />}
          {route.page === "debrief" && <DebriefPage key={route.videoId} videoId={route.videoId} />}
          {route.page === "students" && <StudentsPage />}
          {route.page === "student" && <StudentPage key={route.studentId} studentId={route.studentId} />}
          {route.page === "account" && <AccountPage me={me} onRenewed={(renewed) => settle(renewed)} />}
          {route.page === "admin" &&
            (can(me, "admin") ? <AdminPage myId={me.user.id} /> : <p className="error">Only an admin manages users.</p>)}
          {route.page === "missing" && (
            <p className="error">
              Nothing lives at {route.hash}. <a href="#/">Back to the library</a>.
            </p>
          )}
        </main>
      </div>
    </SessionContext.Provider>
  );
}

/** A share link's guest: its one flight's debrief and review page, read only, nothing else. */
function SharedFlight(props: { me: Me; route: Route }): React.JSX.Element {
  const videoId = props.me.shared_video_id ?? 0;
  const { route } = props;
  const onReview = route.page === "review" && route.videoId === videoId;
  return (
    <SessionContext.Provider value={props.me}>
      <div className="app">
        <header className="topbar">
          <span className="brand">
            <img src="/favicon.svg" alt="" width={20} height={20} /> SpinPhase
          </span>
          <nav>
            <a href={`#/debrief/${videoId}`} className={onReview ? "" : "active"}>
              Debrief
            </a>
            <a href={`#/videos/${videoId}`} className={onReview ? "active" : ""}>
              Review
            </a>
          </nav>
          <span className="muted small">shared with you, read only</span>
        </header>
        <main>
          {onReview ? (
            <ReviewPage key={videoId} videoId={videoId} initialFrame={route.frame} initialAnalysis={route.analysis} />
          ) : (
            <DebriefPage key={videoId} videoId={videoId} />
          )}
        </main>
      </div>
    </SessionContext.Provider>
  );
}
