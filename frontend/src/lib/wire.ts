// Per-frame columns as the server sends them (backend/files/wire.py): "SPC1", a uint32
// header length, a JSON header naming each array, then the arrays themselves. Reading one
// is a view onto the received bytes: no parse of the numbers. Pure.

export interface WireHeader {
  readonly start: number;
  readonly end: number;
  /** Runs the range was cut into (min and max per run), or null for per-frame records. */
  readonly bins: number | null;
  readonly total: number;
  readonly arrays: readonly { name: string; dtype: "f4" | "i4"; offset: number; length: number }[];
}

export interface WireColumns {
  readonly header: WireHeader;
  readonly arrays: ReadonlyMap<string, Float32Array | Int32Array>;
}

const MAGIC = "SPC1";

/** The header and the typed arrays of a columns body; throws naming what is wrong. */
export function readWire(buffer: ArrayBuffer): WireColumns {
  const bytes = new Uint8Array(buffer);
  const magic = String.fromCharCode(...bytes.subarray(0, 4));
  if (magic !== MAGIC) throw new Error(`not a columns body: it starts "${magic}", not "${MAGIC}"`);
  const size = new DataView(buffer).getUint32(4, true);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(8, 8 + size))) as WireHeader;
  const body = 8 + size;
  const arrays = new Map<string, Float32Array | Int32Array>();
  for (const a of header.arrays) {
    const end = body + a.offset + a.length * 4;
    if (end > buffer.byteLength) throw new Error(`column ${a.name} runs past the body's ${buffer.byteLength} bytes`);
    arrays.set(a.name, a.dtype === "i4" ? new Int32Array(buffer, body + a.offset, a.length) : new Float32Array(buffer, body + a.offset, a.length));
  }
  return { header, arrays };
}
