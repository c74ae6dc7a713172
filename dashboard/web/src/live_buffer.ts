// The live plot's memory: display buckets over a sliding window of plant time.
import type { PlotFrame } from './protocol';

/**
 * The buckets the gateway has sent for the newest `windowS` seconds of plant time, one array per
 * signal for min, max and last, in the column layout uPlot draws. A gap in the stream (frames a
 * slow browser dropped, ticks the plant skipped, a restarted plant) becomes a null point, so the
 * line breaks there instead of joining across what was never seen. Everything older than the
 * window is trimmed on each append; clear() empties it, a new signal list resets it.
 */
export class LiveBuffer {
  t: number[] = [];
  min: (number | null)[][] = [];
  max: (number | null)[][] = [];
  last: (number | null)[][] = [];
  /** Frames the gateway dropped for this browser, in all. */
  framesDropped = 0;
  /** Breaks inserted for a gap in the ticks. */
  gaps = 0;
  private lastTick = -1;

  constructor(
    public signals: number,
    public windowS: number,
  ) {
    this.reset(signals);
  }

  reset(signals: number): void {
    this.signals = signals;
    this.t = [];
    this.min = Array.from({ length: signals }, () => []);
    this.max = Array.from({ length: signals }, () => []);
    this.last = Array.from({ length: signals }, () => []);
    this.lastTick = -1;
  }

  clear(): void {
    this.reset(this.signals);
  }

  /** The newest plant time held [s], or NaN when empty. */
  newestS(): number {
    return this.t.length ? this.t[this.t.length - 1] : NaN;
  }

  append(frame: PlotFrame): void {
    if (frame.signals !== this.signals) this.reset(frame.signals);
    const n = frame.t0.length;
    if (n === 0) return;
    const restarted = this.t.length > 0 && frame.t0[0] < this.newestS();
    if (restarted) this.reset(frame.signals);
    const jumped = this.lastTick >= 0 && frame.firstTick > this.lastTick + 1;
    if (jumped && this.t.length > 0) {
      console.warn(`plot: ticks ${this.lastTick + 1}..${frame.firstTick - 1} never arrived`);
      // A null just after the last point: uPlot breaks the line there.
      ++this.gaps;
      this.t.push(this.newestS() + 1e-9);
      for (let s = 0; s < this.signals; ++s) {
        this.min[s].push(null);
        this.max[s].push(null);
        this.last[s].push(null);
      }
    }
    for (let b = 0; b < n; ++b) {
      this.t.push(frame.t0[b]);
      for (let s = 0; s < this.signals; ++s) {
        this.min[s].push(finite(frame.min[s][b]));
        this.max[s].push(finite(frame.max[s][b]));
        this.last[s].push(finite(frame.last[s][b]));
      }
    }
    this.lastTick = frame.lastTick;
    this.trim();
  }

  /** Counts the frames the gateway reports dropped before `frame` (its cumulative figure). */
  noteDropped(droppedBefore: number): void {
    this.framesDropped = Math.max(this.framesDropped, droppedBefore);
  }

  setWindow(windowS: number): void {
    this.windowS = windowS;
    this.trim();
  }

  private trim(): void {
    const oldest = this.newestS() - this.windowS;
    let drop = 0;
    while (drop < this.t.length && this.t[drop] < oldest) ++drop;
    if (drop === 0) return;
    this.t.splice(0, drop);
    for (let s = 0; s < this.signals; ++s) {
      this.min[s].splice(0, drop);
      this.max[s].splice(0, drop);
      this.last[s].splice(0, drop);
    }
  }
}

function finite(v: number): number | null {
  return Number.isFinite(v) ? v : null;
}
