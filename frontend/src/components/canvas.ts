// Shared canvas plumbing: device-pixel sizing that follows the element's CSS size.

/** Size the canvas backing store to its CSS box at the device pixel ratio; returns the 2D context
 * scaled so drawing code works in CSS pixels, and the CSS size. */
export function prepare(canvas: HTMLCanvasElement): { ctx: CanvasRenderingContext2D; width: number; height: number } {
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  const w = Math.max(1, Math.round(width * ratio));
  const h = Math.max(1, Math.round(height * ratio));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext("2d");
  if (!ctx) throw new Error("this browser gives no 2D canvas");
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  return { ctx, width, height };
}

/** Call `redraw` whenever the element changes size; returns the disposer. */
export function onResize(element: Element, redraw: () => void): () => void {
  const observer = new ResizeObserver(() => redraw());
  observer.observe(element);
  return () => observer.disconnect();
}
