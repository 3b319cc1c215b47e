import { describe, expect, it } from "vitest";
import { readWire } from "../../frontend/src/lib/wire";

/** A body laid out as backend/files/wire.py writes one. */
function body(meta: Record<string, unknown>, arrays: Record<string, Float32Array | Int32Array>): ArrayBuffer {
  let offset = 0;
  const entries = Object.entries(arrays).map(([name, values]) => {
    const entry = { name, dtype: values instanceof Int32Array ? "i4" : "f4", offset, length: values.length };
    offset += Math.ceil((values.length * 4) / 8) * 8;
    return entry;
  });
  let header = JSON.stringify({ ...meta, arrays: entries });
  while ((8 + header.length) % 8) header += " ";
  const out = new ArrayBuffer(8 + header.length + offset);
  const bytes = new Uint8Array(out);
  bytes.set(new TextEncoder().encode("SPC1"), 0);
  new DataView(out).setUint32(4, header.length, true);
  bytes.set(new TextEncoder().encode(header), 8);
  for (const [k, values] of Object.values(arrays).entries()) bytes.set(new Uint8Array(values.buffer), 8 + header.length + (entries[k]?.offset ?? 0));
  return out;
}

describe("readWire", () => {
  it("gives each column as a typed array over the received bytes", () => {
    const frames = Int32Array.from([3, 4, 5]);
    const hs = Float32Array.from([0.5, Number.NaN, 0.25]);
    const wire = readWire(body({ start: 3, end: 6, bins: null, total: 9 }, { frame: frames, hs_r: hs }));
    expect(wire.header.start).toBe(3);
    expect(Array.from(wire.arrays.get("frame") ?? [])).toEqual([3, 4, 5]);
    expect(Array.from(wire.arrays.get("hs_r") ?? [])).toEqual([0.5, Number.NaN, 0.25]);
    expect(wire.arrays.get("frame")).toBeInstanceOf(Int32Array);
  });

  it("refuses what is not a columns body, and a column past its end", () => {
    expect(() => readWire(new TextEncoder().encode('{"detail": "x"}').buffer as ArrayBuffer)).toThrow(/not a columns body/);
    const good = body({ start: 0, end: 3, bins: null, total: 3 }, { hs_r: Float32Array.from([1, 2, 3]) });
    expect(() => readWire(good.slice(0, good.byteLength - 8))).toThrow(/runs past/);
  });
});
