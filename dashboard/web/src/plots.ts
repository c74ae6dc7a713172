// Plots of decimated signals: each drawn as its last value per bucket inside its min/max band.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

/** One line on a chart: a signal of the columns, its colour, and whether its band is drawn. */
export interface Trace {
  label: string;
  color: string;
  /** Index of the signal in the columns given to setColumns(). */
  signal: number;
  /** Draw the signal's min/max per bucket as a band (a one-tick spike stays visible). */
  envelope: boolean;
  dash?: number[];
}

/** Signal columns in the layout LiveBuffer and the review series share. */
export interface Columns {
  t: ArrayLike<number>;
  min: ArrayLike<number | null>[];
  max: ArrayLike<number | null>[];
  last: ArrayLike<number | null>[];
}

export const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b'];

/**
 * A uPlot chart of `traces` against plant time, values multiplied by `scale` for display in
 * `unit` (gap in mm, say). Each trace is its last value per bucket, and with `envelope` a band
 * between the bucket's min and max, so decimation never hides a peak. `onZoom` (review) is
 * called with the plant-time range the user dragged over; the live view sets its own range.
 */
export class Chart {
  readonly plot: uPlot;
  private readonly layout: { trace: Trace; line: number; max?: number; min?: number }[] = [];

  constructor(
    el: HTMLElement,
    title: string,
    unit: string,
    private readonly scale: number,
    traces: Trace[],
    width: number,
    height: number,
    onZoom?: (t0: number, t1: number) => void,
  ) {
    const series: uPlot.Series[] = [{ label: 'plant time [s]' }];
    const bands: uPlot.Band[] = [];
    for (const trace of traces) {
      const entry: { trace: Trace; line: number; max?: number; min?: number } = {
        trace,
        line: series.length,
      };
      series.push({
        label: trace.label,
        stroke: trace.color,
        width: 1.5,
        dash: trace.dash,
        spanGaps: false,
        points: { show: false },
      });
      if (trace.envelope) {
        entry.max = series.length;
        series.push({ label: trace.label + ' max', stroke: 'transparent', points: { show: false } });
        entry.min = series.length;
        series.push({ label: trace.label + ' min', stroke: 'transparent', points: { show: false } });
        bands.push({ series: [entry.max, entry.min], fill: trace.color + '33' });
      }
      this.layout.push(entry);
    }
    const opts: uPlot.Options = {
      title,
      width,
      height,
      series,
      bands,
      scales: { x: { time: false } },
      axes: [
        { label: 'plant time [s]', size: 40 },
        { label: unit, size: 70 },
      ],
      legend: { show: true, live: false },
      // The drag only selects: onZoom decides the new range and refetches at its resolution.
      cursor: { drag: { x: !!onZoom, y: false, setScale: false } },
      hooks: onZoom
        ? {
            setSelect: [
              (u: uPlot) => {
                if (u.select.width < 3) return;
                const t0 = u.posToVal(u.select.left, 'x');
                const t1 = u.posToVal(u.select.left + u.select.width, 'x');
                u.setSelect({ left: 0, top: 0, width: 0, height: 0 }, false);
                onZoom(t0, t1);
              },
            ],
          }
        : {},
    };
    this.plot = new uPlot(opts, [[]], el);
    // The envelope series are drawn but not listed: the legend names each trace once.
    const envelopes = new Set(
      traces.filter((t) => t.envelope).flatMap((t) => [t.label + ' max', t.label + ' min']),
    );
    for (const row of this.plot.root.querySelectorAll<HTMLElement>('.u-legend .u-series')) {
      if (envelopes.has(row.querySelector('.u-label')?.textContent ?? '')) row.style.display = 'none';
    }
  }

  /** Draws `cols` over the x range `range` (plant time [s]); without a range, all of it. */
  setColumns(cols: Columns, range?: [number, number]): void {
    const data: (ArrayLike<number | null> | number[])[] = [Array.from(cols.t)];
    for (const e of this.layout) {
      data.push(scaled(cols.last[e.trace.signal], this.scale));
      if (e.max !== undefined) data.push(scaled(cols.max[e.trace.signal], this.scale));
      if (e.min !== undefined) data.push(scaled(cols.min[e.trace.signal], this.scale));
    }
    this.plot.batch(() => {
      this.plot.setData(data as uPlot.AlignedData, !range);
      if (range && range[1] > range[0]) this.plot.setScale('x', { min: range[0], max: range[1] });
    });
  }

  setWidth(width: number): void {
    this.plot.setSize({ width, height: this.plot.height });
  }

  destroy(): void {
    this.plot.destroy();
  }
}

function scaled(a: ArrayLike<number | null> | undefined, k: number): (number | null)[] {
  const out: (number | null)[] = new Array(a ? a.length : 0);
  if (!a) return out;
  for (let i = 0; i < a.length; ++i) {
    const v = a[i];
    out[i] = v === null || v === undefined ? null : v * k;
  }
  return out;
}
