import { describe, expect, it } from 'vitest';
import { LiveBuffer } from '../src/live_buffer';
import type { PlotFrame } from '../src/protocol';

/** A one-signal frame of buckets starting at `t0s`, each 100 ticks from `firstTick`. */
function frame(t0s: number[], firstTick: number, values: number[], dropped = 0): PlotFrame {
  const f32 = (a: number[]) => Float32Array.from(a);
  return {
    frameSeq: 1,
    droppedBefore: dropped,
    firstTick,
    lastTick: firstTick + 100 * t0s.length - 1,
    signals: 1,
    t0: Float64Array.from(t0s),
    min: [f32(values.map((v) => v - 1))],
    max: [f32(values.map((v) => v + 1))],
    last: [f32(values)],
  };
}

describe('LiveBuffer', () => {
  it('keeps only the newest window of plant time', () => {
    const b = new LiveBuffer(1, 0.05);
    b.append(frame([0, 0.01, 0.02], 0, [1, 2, 3]));
    b.append(frame([0.03, 0.04, 0.05, 0.06], 300, [4, 5, 6, 7]));
    expect(b.t[0]).toBeCloseTo(0.01);
    expect(b.newestS()).toBeCloseTo(0.06);
    expect(b.last[0]).toEqual([2, 3, 4, 5, 6, 7]);
    expect(b.max[0][0]).toBe(3);
  });

  it('breaks the line where ticks are missing (a dropped frame) and counts the drop', () => {
    const b = new LiveBuffer(1, 10);
    b.append(frame([0, 0.01], 0, [1, 2]));
    b.noteDropped(1);
    b.append(frame([0.05], 500, [5], 1));
    expect(b.last[0]).toEqual([1, 2, null, 5]);
    expect(b.gaps).toBe(1);
    expect(b.framesDropped).toBe(1);
  });

  it('starts over when the plant restarts (time goes back) or the signals change', () => {
    const b = new LiveBuffer(1, 10);
    b.append(frame([5, 5.01], 50000, [1, 2]));
    b.append(frame([0], 0, [9]));
    expect(b.t).toEqual([0]);
    const two: PlotFrame = {
      ...frame([1], 100, [1]),
      signals: 2,
      min: [new Float32Array(1), new Float32Array(1)],
      max: [new Float32Array(1), new Float32Array(1)],
      last: [Float32Array.of(3), Float32Array.of(NaN)],
    };
    b.append(two);
    expect(b.signals).toBe(2);
    expect(b.last[1]).toEqual([null]);
  });
});
