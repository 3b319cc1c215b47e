// A bounded cache for frames and their details: newest use kept, oldest dropped. Pure.

/** Least-recently-used map with a size limit; `onEvict` releases what a value holds. */
export class LruCache<K, V> {
  private readonly entries = new Map<K, V>();

  constructor(
    private readonly limit: number,
    private readonly onEvict: (value: V) => void = () => undefined,
  ) {}

  get(key: K): V | undefined {
    const value = this.entries.get(key);
    if (value !== undefined) {
      this.entries.delete(key);
      this.entries.set(key, value);
    }
    return value;
  }

  has(key: K): boolean {
    return this.entries.has(key);
  }

  set(key: K, value: V): void {
    const old = this.entries.get(key);
    if (old !== undefined && old !== value) this.onEvict(old);
    this.entries.delete(key);
    this.entries.set(key, value);
    while (this.entries.size > this.limit) {
      const oldest = this.entries.keys().next().value as K;
      const dropped = this.entries.get(oldest) as V;
      this.entries.delete(oldest);
      this.onEvict(dropped);
    }
  }

  get size(): number {
    return this.entries.size;
  }

  clear(): void {
    for (const value of this.entries.values()) this.onEvict(value);
    this.entries.clear();
  }
}

/** The frames to fetch ahead of `frame` in the direction of travel (then a few behind). */
export function prefetchOrder(frame: number, direction: 1 | -1, ahead: number, behind: number, total: number): number[] {
  const out: number[] = [];
  for (let k = 1; k <= ahead; k += 1) out.push(frame + direction * k);
  for (let k = 1; k <= behind; k += 1) out.push(frame - direction * k);
  return out.filter((f) => f >= 0 && f < total);
}
