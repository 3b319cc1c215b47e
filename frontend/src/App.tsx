import { useEffect, useState } from "react";
import { parseRoute, type Route } from "./lib/route";
import { DatasetPage } from "./pages/DatasetPage";
import { LibraryPage } from "./pages/LibraryPage";
import { ReviewPage } from "./pages/ReviewPage";

function useRoute(): Route {
  const [route, setRoute] = useState(() => parseRoute(window.location.hash));
  useEffect(() => {
    const changed = (): void => setRoute(parseRoute(window.location.hash));
    window.addEventListener("hashchange", changed);
    return () => window.removeEventListener("hashchange", changed);
  }, []);
  return route;
}

export function App(): React.JSX.Element {
  const route = useRoute();
  return (
    <div className="app">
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
          <a href="/api/docs">API</a>
        </nav>
      </header>
      <main>
        {route.page === "library" && <LibraryPage />}
        {route.page === "review" && (
          <ReviewPage key={route.videoId} videoId={route.videoId} initialFrame={route.frame} initialAnalysis={route.analysis} />
        )}
        {route.page === "dataset" && <DatasetPage truth={route.truth} tag={route.tag} />}
        {route.page === "missing" && (
          <p className="error">
            Nothing lives at {route.hash}. <a href="#/">Back to the library</a>.
          </p>
        )}
      </main>
    </div>
  );
}
