// The review view: the recordings the gateway serves, one opened with zoomable plots, two compared.
import { frameColumns, getJson, getSeries } from './api';
import { fill, fmt, h } from './dom';
import { Chart, PALETTE, type Columns, type Trace } from './plots';
import { eventKindName, parseSignalName } from './protocol';

export interface RecordingEntry {
  name: string;
  bytes: number;
  rig?: string;
  scenario?: string;
  clock_mode?: string;
  start_wall_ns?: number;
  duration_s?: number;
  ticks?: number;
  controllers?: string[];
  trips?: string[];
  recovered?: boolean;
  error?: string;
}

export interface StepFigures {
  t_s?: number;
  channel?: number;
  from_m?: number;
  to_m?: number;
  settling_time_s?: number;
  overshoot_fraction?: number;
  rise_time_s?: number;
  steady_state_error_m?: number;
  settled?: boolean;
}

export interface RecordingEvent {
  t_s?: number;
  kind: string | number;
  subject?: string;
  text?: string;
}

export interface RecordingMeta extends RecordingEntry {
  channels?: number;
  channel_names?: string[];
  signals?: string[];
  t0_s?: number;
  t1_s?: number;
  steps?: StepFigures[];
  events?: RecordingEvent[];
}

/**
 * Lists the gateway's recordings; opens one as three charts (gap and reference, current,
 * voltage) with its step metrics and events, where dragging over a chart zooms all three and
 * refetches the series at the new range and the chart's width, so a zoomed view shows every
 * tick's extremes; and compares two runs (checked in the list) aligned on an event, with the
 * comparison the gateway computes (tools/review/compare.h) and the runs' gaps overlaid.
 */
export class ReviewView {
  private list: RecordingEntry[] = [];
  private dir = '';
  private chosen = new Set<string>();
  private charts: Chart[] = [];
  private open?: RecordingMeta;
  private readonly listEl = h('div', { class: 'list' });
  private readonly detailEl = h('div', { class: 'detail', hidden: true });
  private readonly compareEl = h('div', { class: 'compare', hidden: true });
  private compareCharts: Chart[] = [];

  constructor(private readonly root: HTMLElement) {
    fill(root, this.listEl, this.detailEl, this.compareEl);
  }

  async show(): Promise<void> {
    fill(this.listEl, h('h2', {}, 'Recordings'), h('div', { class: 'muted' }, 'loading…'));
    try {
      const r = await getJson<{ dir: string; recordings: RecordingEntry[] }>('/api/recordings');
      this.list = r.recordings;
      this.dir = r.dir;
      this.renderList();
    } catch (e) {
      fill(
        this.listEl,
        h('h2', {}, 'Recordings'),
        h('div', { class: 'error' }, String((e as Error).message)),
      );
    }
  }

  private renderList(): void {
    const align = h(
      'select',
      { id: 'align' },
      ...['step', 'levitate', 'switch', 'trip', 'start'].map((a) =>
        h('option', { value: a }, `align on ${a}`),
      ),
    );
    const compareButton = h(
      'button',
      { id: 'compare', disabled: this.chosen.size !== 2, onclick: () => void this.compare(align.value) },
      'Compare the two checked',
    );
    fill(
      this.listEl,
      h('h2', {}, `Recordings in ${this.dir}`),
      h(
        'table',
        { class: 'recordings' },
        h(
          'tr',
          {},
          ...['', 'name', 'rig', 'scenario', 'mode', 'started', 'length', 'controllers', 'trips', ''].map(
            (t) => h('th', {}, t),
          ),
        ),
        ...this.list.map((r) => {
          const box = h('input', {
            type: 'checkbox',
            'data-compare': r.name,
            checked: this.chosen.has(r.name),
            disabled: !!r.error,
            onchange: (e: Event) => {
              if ((e.target as HTMLInputElement).checked) this.chosen.add(r.name);
              else this.chosen.delete(r.name);
              compareButton.disabled = this.chosen.size !== 2;
            },
          });
          return h(
            'tr',
            { class: this.open?.name === r.name ? 'selected' : '', 'data-recording': r.name },
            h('td', {}, box),
            h(
              'td',
              {},
              h('code', {}, r.name),
              r.recovered ? h('span', { class: 'muted' }, ' (recovered)') : null,
            ),
            ...(r.error
              ? [h('td', { class: 'error', colspan: 7 }, r.error)]
              : [
                  h('td', {}, r.rig ?? ''),
                  h('td', {}, r.scenario ?? ''),
                  h('td', {}, r.clock_mode ?? ''),
                  h('td', {}, r.start_wall_ns ? new Date(r.start_wall_ns / 1e6).toLocaleString() : ''),
                  h('td', {}, `${fmt(r.duration_s, 1)} s`),
                  h('td', {}, (r.controllers ?? []).join(', ')),
                  h('td', { class: r.trips?.length ? 'error' : '' }, (r.trips ?? []).join(', ')),
                ]),
            h(
              'td',
              {},
              r.error
                ? null
                : h(
                    'button',
                    { 'data-open': r.name, onclick: () => void this.openRecording(r.name) },
                    'Open',
                  ),
            ),
          );
        }),
      ),
      h('div', { class: 'toolbar' }, compareButton, align),
    );
  }

  private async openRecording(name: string): Promise<void> {
    this.detailEl.hidden = false;
    fill(this.detailEl, h('h2', {}, name), h('div', { class: 'muted' }, 'loading…'));
    try {
      this.open = await getJson<RecordingMeta>(`/api/recordings/${encodeURIComponent(name)}`);
    } catch (e) {
      fill(this.detailEl, h('h2', {}, name), h('div', { class: 'error' }, (e as Error).message));
      return;
    }
    const m = this.open;
    for (const c of this.charts) c.destroy();
    this.charts = [];
    const plots = h('div', { class: 'plots' });
    const status = h('span', { class: 'muted', id: 'review-range' });
    fill(
      this.detailEl,
      h(
        'h2',
        {},
        `${m.name} — ${m.rig ?? ''} ${m.scenario ? '· ' + m.scenario : ''} · ${m.clock_mode ?? ''}`,
      ),
      h(
        'div',
        { class: 'toolbar' },
        h('button', { id: 'zoom-reset', onclick: () => void this.loadSeries(undefined) }, 'Whole run'),
        status,
        h('span', { class: 'muted' }, 'drag over a chart to zoom'),
      ),
      plots,
      h('h2', {}, 'Steps'),
      stepsTable(m.steps ?? []),
      h('h2', {}, 'Events'),
      h(
        'ul',
        { class: 'events' },
        ...(m.events ?? []).map((e) =>
          h(
            'li',
            {},
            h('span', { class: 'when' }, `${fmt(e.t_s, 3)} s`),
            h('span', { class: 'kind' }, typeof e.kind === 'number' ? eventKindName(e.kind) : e.kind),
            h('span', { class: 'subject', title: e.subject ?? '' }, e.subject ?? ''),
            h('span', { class: 'text' }, e.text ?? ''),
          ),
        ),
      ),
    );
    const signals = m.signals ?? [];
    const channels = Math.max(1, m.channels ?? Math.floor(signals.length / 4));
    const index = (base: string, c: number) =>
      signals.findIndex((s) => {
        const p = parseSignalName(s);
        return p.base === base && p.channel === c;
      });
    const traces = (base: string, label: string, ref: boolean): Trace[] => {
      const out: Trace[] = [];
      for (let c = 0; c < channels; ++c) {
        const color = PALETTE[c % PALETTE.length];
        out.push({ label: `${label}[${c}]`, color, signal: index(base, c), envelope: true });
        if (ref)
          out.push({
            label: `ref[${c}]`,
            color,
            signal: index('reference_m', c),
            envelope: false,
            dash: [6, 4],
          });
      }
      return out;
    };
    const width = Math.max(400, this.root.clientWidth - 40);
    const zoom = (t0: number, t1: number) => void this.loadSeries([t0, t1]);
    const make = (id: string, title: string, unit: string, scale: number, t: Trace[]) => {
      const el = h('div', { id, class: 'chart' });
      plots.append(el);
      this.charts.push(new Chart(el, title, unit, scale, t, width, 200, zoom));
    };
    make('review-gap', 'Gap and reference', 'mm', 1e3, traces('gap_m', 'gap', true));
    make('review-current', 'Coil current', 'A', 1, traces('coil_current_a', 'i', false));
    make('review-voltage', 'Applied voltage', 'V', 1, traces('applied_voltage_v', 'u', false));
    this.renderList();
    await this.loadSeries(undefined);
  }

  /** Fetches the open recording's series over `range` (all of it: undefined) at the charts' width. */
  private async loadSeries(range: [number, number] | undefined): Promise<void> {
    if (!this.open || !this.charts.length) return;
    const width = Math.max(100, this.charts[0].plot.bbox.width / devicePixelRatio);
    const status = this.detailEl.querySelector('#review-range');
    try {
      const frame = await getSeries(this.open.name, range?.[0], range?.[1], width);
      const cols: Columns = frameColumns(frame);
      const shown: [number, number] | undefined =
        range ?? (cols.t.length ? [cols.t[0], cols.t[cols.t.length - 1]] : undefined);
      for (const c of this.charts) c.setColumns(cols, shown);
      if (status) {
        status.textContent = shown
          ? `${fmt(shown[0], 4)} – ${fmt(shown[1], 4)} s · ${cols.t.length} buckets of ` +
            `${fmt(((shown[1] - shown[0]) / Math.max(1, cols.t.length)) * 1e3, 3)} ms · ticks ${frame.firstTick}–${frame.lastTick}`
          : 'no ticks in this range';
      }
    } catch (e) {
      if (status) status.textContent = (e as Error).message;
    }
  }

  private async compare(align: string): Promise<void> {
    const [a, b] = [...this.chosen];
    this.compareEl.hidden = false;
    fill(this.compareEl, h('h2', {}, `Compare ${a} and ${b}`), h('div', { class: 'muted' }, 'comparing…'));
    const width = Math.max(400, this.root.clientWidth - 40);
    let r: CompareResult;
    try {
      r = await getJson<CompareResult>(
        `/api/compare?${new URLSearchParams({ a, b, align, width: String(Math.round(width - 90)) })}`,
      );
    } catch (e) {
      fill(
        this.compareEl,
        h('h2', {}, `Compare ${a} and ${b}`),
        h('div', { class: 'error' }, (e as Error).message),
      );
      return;
    }
    for (const c of this.compareCharts) c.destroy();
    this.compareCharts = [];
    const charts = h('div', { class: 'plots' });
    fill(
      this.compareEl,
      h('h2', {}, `Compare ${r.a} (baseline) with ${r.b}, aligned on ${r.align}`),
      h(
        'div',
        { class: 'verdict ' + (r.agree ? 'pass' : 'fail'), id: 'verdict' },
        r.agree ? 'the runs agree within their tolerances' : 'the runs differ',
      ),
      charts,
      h('h2', {}, 'Figures'),
      figuresTable(r),
      h('h2', {}, 'Signals'),
      signalsTable(r),
    );
    const make = (id: string, title: string, unit: string, scale: number, signal: string) => {
      const el = h('div', { id, class: 'chart' });
      charts.append(el);
      const traces: Trace[] = r.runs.map((run, i) => ({
        label: `${run.name}${i === 0 ? ' (baseline)' : ''}`,
        color: PALETTE[i % PALETTE.length],
        signal: i,
        envelope: true,
      }));
      const chart = new Chart(el, title, unit, scale, traces, width, 220);
      chart.setColumns(overlayColumns(r, signal));
      this.compareCharts.push(chart);
    };
    make('compare-gap', 'Gap, aligned (0 s = the event)', 'mm', 1e3, 'gap_m[0]');
    make('compare-current', 'Coil current, aligned', 'A', 1, 'coil_current_a[0]');
  }
}

/** One run's decimated signals on the aligned time axis, as /api/compare gives them. */
export interface AlignedSeries {
  t_s: number[];
  signals: Record<string, { min: (number | null)[]; max: (number | null)[]; last: (number | null)[] }>;
}

/** What /api/compare answers: tools/review/compare.h's comparison as JSON, plus the series. */
export interface CompareResult {
  a: string;
  b: string;
  align: string;
  agree: boolean;
  runs: ({ name: string; series: AlignedSeries } & Record<string, unknown>)[];
  against_baseline: {
    agree: boolean;
    metrics: { name: string; baseline: number; run: number; pass: boolean }[];
    signals: {
      name: string;
      pass: boolean;
      max_abs_diff: number;
      abs_tol: number;
      rel_tol: number;
      outside: number;
      points: number;
      worst_at_s: number;
    }[];
    metadata?: { record: string; key: string; baseline: string; run: string }[];
  }[];
}

/** The runs' `signal` on one x axis: the union of their bucket times, null where a run has none. */
export function overlayColumns(r: CompareResult, signal: string): Columns {
  const times = [...new Set(r.runs.flatMap((run) => run.series.t_s))].sort((x, y) => x - y);
  const at = new Map(times.map((t, i) => [t, i]));
  const col = () => new Array<number | null>(times.length).fill(null);
  const cols: Columns = { t: times, min: [], max: [], last: [] };
  for (const run of r.runs) {
    const min = col(),
      max = col(),
      last = col();
    const s = run.series.signals[signal];
    run.series.t_s.forEach((t, k) => {
      const i = at.get(t)!;
      min[i] = s?.min[k] ?? null;
      max[i] = s?.max[k] ?? null;
      last[i] = s?.last[k] ?? null;
    });
    cols.min.push(min);
    cols.max.push(max);
    cols.last.push(last);
  }
  return cols;
}

function stepsTable(steps: StepFigures[]): HTMLElement {
  if (!steps.length) return h('div', { class: 'muted' }, 'no reference step in this recording');
  return h(
    'table',
    { class: 'steps', id: 'steps' },
    h(
      'tr',
      {},
      ...['at', 'channel', 'from → to', 'settling', 'overshoot', 'rise', 'steady-state error'].map((t) =>
        h('th', {}, t),
      ),
    ),
    ...steps.map((s) =>
      h(
        'tr',
        {},
        h('td', {}, `${fmt(s.t_s, 3)} s`),
        h('td', {}, String(s.channel ?? 0)),
        h('td', {}, `${fmt((s.from_m ?? NaN) * 1e3, 3)} → ${fmt((s.to_m ?? NaN) * 1e3, 3)} mm`),
        h('td', {}, s.settled === false ? 'not settled' : `${fmt(s.settling_time_s, 3)} s`),
        h('td', {}, `${fmt((s.overshoot_fraction ?? NaN) * 100, 2)} %`),
        h('td', {}, `${fmt((s.rise_time_s ?? NaN) * 1e3, 2)} ms`),
        h('td', {}, `${fmt((s.steady_state_error_m ?? NaN) * 1e6, 2)} µm`),
      ),
    ),
  );
}

/** Figures of each run, in display units; a metric the comparison judged is marked. */
const FIGURES: [key: string, label: string, scale: number, unit: string, digits: number][] = [
  ['settling_time_s', 'settling time', 1e3, 'ms', 1],
  ['overshoot_fraction', 'overshoot', 100, '%', 2],
  ['rise_time_s', 'rise time', 1e3, 'ms', 2],
  ['steady_state_error_m', 'steady-state error', 1e6, 'µm', 2],
  ['rms_gap_error_m', 'rms gap error', 1e6, 'µm', 2],
  ['peak_current_a', 'peak current', 1, 'A', 3],
  ['peak_voltage_v', 'peak voltage', 1, 'V', 2],
  ['deadline_misses', 'deadline misses', 1, '', 0],
  ['round_trip_p50_us', 'round trip p50', 1, 'µs', 1],
  ['round_trip_p99_us', 'round trip p99', 1, 'µs', 1],
];

function figuresTable(r: CompareResult): HTMLElement {
  const verdict = new Map((r.against_baseline[0]?.metrics ?? []).map((m) => [m.name, m.pass]));
  return h(
    'table',
    { class: 'figures', id: 'compare-figures' },
    h('tr', {}, h('th', {}, ''), ...r.runs.map((run) => h('th', {}, run.name)), h('th', {}, 'agrees')),
    h(
      'tr',
      {},
      h('th', {}, 'controllers'),
      ...r.runs.map((run) => h('td', {}, show(run.controllers))),
      h('td', {}, ''),
    ),
    ...FIGURES.map(([key, label, scale, unit, digits]) => {
      const pass = verdict.get(key);
      return h(
        'tr',
        {},
        h('th', {}, label),
        ...r.runs.map((run) => h('td', {}, `${fmt((run[key] as number) * scale, digits)} ${unit}`)),
        h(
          'td',
          { class: pass === undefined ? '' : pass ? 'good' : 'bad' },
          pass === undefined ? '' : pass ? 'yes' : 'no',
        ),
      );
    }),
    h(
      'tr',
      {},
      h('th', {}, 'trips'),
      ...r.runs.map((run) => h('td', {}, show(run.trips) || 'none')),
      h('td', {}, ''),
    ),
  );
}

function signalsTable(r: CompareResult): HTMLElement {
  const signals = r.against_baseline[0]?.signals ?? [];
  return h(
    'table',
    { class: 'figures', id: 'compare-signals' },
    h(
      'tr',
      {},
      ...['signal', 'agrees', 'points outside', 'largest difference', 'where', 'tolerance'].map((t) =>
        h('th', {}, t),
      ),
    ),
    ...signals.map((s) =>
      h(
        'tr',
        {},
        h('td', {}, s.name),
        h('td', { class: s.pass ? 'good' : 'bad' }, s.pass ? 'yes' : 'no'),
        h('td', {}, `${s.outside} of ${s.points}`),
        h('td', {}, s.max_abs_diff.toPrecision(3)),
        h('td', {}, `${fmt(s.worst_at_s, 4)} s`),
        h('td', {}, `max(${s.abs_tol}, ${s.rel_tol}·|a|)`),
      ),
    ),
  );
}

function show(v: unknown): string {
  if (typeof v === 'number') return Number.isInteger(v) ? String(v) : v.toPrecision(5);
  if (Array.isArray(v)) return v.join(', ');
  if (v === null || v === undefined) return '—';
  return typeof v === 'object' ? JSON.stringify(v) : String(v);
}
