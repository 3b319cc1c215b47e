// Where the analysed image lies on a canvas, and the direction histogram's axis. Pure.

/** A uniform scale and offset placing a source rectangle inside a destination (letterboxed). */
export interface Fit {
  readonly scale: number;
  readonly dx: number;
  readonly dy: number;
  readonly width: number;
  readonly height: number;
}

/** The largest placement of a srcW x srcH image centred in dstW x dstH. */
export function fitRect(srcW: number, srcH: number, dstW: number, dstH: number): Fit {
  const scale = Math.min(dstW / srcW, dstH / srcH);
  const width = srcW * scale;
  const height = srcH * scale;
  return { scale, dx: (dstW - width) / 2, dy: (dstH - height) / 2, width, height };
}

/** A point of the analysed frame (process pixels) on the canvas. */
export function toCanvas(fit: Fit, x: number, y: number): [number, number] {
  return [fit.dx + x * fit.scale, fit.dy + y * fit.scale];
}

/** Downward motion's beta (Eq. 4, image y down): atan2(1, 0) = 90 degrees, + 180. */
export const DOWN_BETA = 270;

/** Whether bin `beta` (1..360) lies in the downward band F +- eps (degrees, wrapping at 360). */
export function inDownwardBand(beta: number, epsDeg: number): boolean {
  const d = Math.abs((((beta - DOWN_BETA) % 360) + 540) % 360 - 180);
  return d <= epsDeg;
}

/** A direction's unit vector on screen (y down) for bin beta: alpha = beta - 180. */
export function betaDirection(beta: number): [number, number] {
  const alpha = ((beta - 180) * Math.PI) / 180;
  return [Math.cos(alpha), Math.sin(alpha)];
}
