import { describe, expect, it } from 'vitest';
import { overlayColumns, type CompareResult } from '../src/review';

describe('overlayColumns', () => {
  it('puts two runs on the union of their times, null where a run has no bucket', () => {
    const run = (t: number[], g: number[]) => ({
      figures: {},
      series: { t_s: t, gap_min_m: g, gap_max_m: g, gap_last_m: g },
    });
    const r: CompareResult = {
      align: 'step',
      agree: true,
      runs: [run([0, 1], [1, 2]), run([0.5, 1], [3, 4])],
    };
    const c = overlayColumns(r);
    expect(c.t).toEqual([0, 0.5, 1]);
    expect(c.last[0]).toEqual([1, null, 2]);
    expect(c.last[1]).toEqual([null, 3, 4]);
  });
});
