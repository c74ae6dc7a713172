import { describe, expect, it } from 'vitest';
import { overlayColumns, type CompareResult } from '../src/review';

describe('overlayColumns', () => {
  it('puts two runs on the union of their times, null where a run has no bucket', () => {
    const run = (name: string, t: number[], g: number[]) => ({
      name,
      series: { t_s: t, signals: { 'gap_m[0]': { min: g, max: g, last: g } } },
    });
    const r: CompareResult = {
      a: 'a',
      b: 'b',
      align: 'step',
      agree: true,
      runs: [run('a', [0, 1], [1, 2]), run('b', [0.5, 1], [3, 4])],
      against_baseline: [],
    };
    const c = overlayColumns(r, 'gap_m[0]');
    expect(c.t).toEqual([0, 0.5, 1]);
    expect(c.last[0]).toEqual([1, null, 2]);
    expect(c.last[1]).toEqual([null, 3, 4]);
    expect(overlayColumns(r, 'nothing[0]').last[0]).toEqual([null, null, null]);
  });
});
