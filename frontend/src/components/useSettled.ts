// A value from a `Source` for React, once it has rested: what fetches by the timeline's view
// need (a zoom is dozens of wheel steps; the range is fetched once, after the last).
import { useEffect, useState } from "react";
import type { Source } from "../lib/playheadStore";

export function useSettled<T>(source: Source<T>, restMs: number): T {
  const [value, setValue] = useState(source.get);
  useEffect(() => {
    let handle: number | undefined;
    setValue(source.get());
    const off = source.subscribe(() => {
      window.clearTimeout(handle);
      handle = window.setTimeout(() => setValue(source.get()), restMs);
    });
    return () => {
      off();
      window.clearTimeout(handle);
    };
  }, [source, restMs]);
  return value;
}
