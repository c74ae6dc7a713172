// The live view: gap, reference, current and voltage of every channel over a sliding window,
// with each controller's own command beside the applied voltage.
import { fill, fmt, h } from './dom';
import { LiveBuffer } from './live_buffer';
import { Chart, PALETTE, type Trace } from './plots';
import { parseSignalName, type CommandSlot, type PlotFrame } from './protocol';

export const WINDOWS_S = [1, 2, 5, 10, 30, 60];

/** Colours of the controllers' commands, by slot: apart from the channels' own. */
const COMMAND_COLORS = ['#ff7f0e', '#2ca02c', '#9467bd', '#8c564b'];

/**
 * The three live charts (gap with its reference in mm, coil current in A, applied voltage in V),
 * one trace per channel, over the newest `windowS` seconds of plant time. The voltage chart also
 * draws, dashed, what each controller commands (the gateway's command slots): the active one's
 * lies on the applied voltage, a shadow's shows how far off it would be before it is switched to. The gateway decimates
 * to one bucket per pixel of the window, so the view tells it its window and plot width
 * (`view` message) whenever either changes. Pause freezes the drawing, not the stream: on resume
 * the window jumps to now. A readout under the toolbar gives the newest values as text.
 */
export class LiveView {
  readonly buffer = new LiveBuffer(0, 10);
  private charts: Chart[] = [];
  private signals: string[] = [];
  private slots: CommandSlot[] = [];
  private paused = false;
  private dirty = false;
  private frames = 0;
  private readonly plotsEl: HTMLElement;
  private readonly readoutEl: HTMLElement;
  private readonly statsEl: HTMLElement;
  private readonly pauseButton: HTMLButtonElement;

  constructor(
    private readonly root: HTMLElement,
    private readonly sendView: (windowS: number, widthPx: number) => void,
  ) {
    const select = h(
      'select',
      {
        id: 'window',
        title: 'the plotted window of plant time',
        onchange: (e: Event) => this.setWindow(Number((e.target as HTMLSelectElement).value)),
      },
      ...WINDOWS_S.map((w) => h('option', { value: w, selected: w === 10 }, `${w} s`)),
    );
    this.pauseButton = h('button', { id: 'pause', onclick: () => this.togglePause() }, 'Pause');
    this.readoutEl = h('div', { id: 'readout', class: 'readout' }, 'waiting for the plant…');
    this.statsEl = h('span', { class: 'muted', id: 'plot-stats' });
    this.plotsEl = h('div', { class: 'plots' });
    fill(
      root,
      h(
        'div',
        { class: 'toolbar' },
        h('label', {}, 'window ', select),
        this.pauseButton,
        h('button', { id: 'clear', onclick: () => this.clear() }, 'Clear'),
        this.statsEl,
      ),
      this.readoutEl,
      this.plotsEl,
    );
    new ResizeObserver(() => this.resize()).observe(root);
    const draw = () => {
      // Hidden (the review tab) it does not draw: three charts at frame rate cost a loaded
      // machine's browser enough to stall the review's own clicks.
      if (this.dirty && !this.paused && this.root.clientWidth > 0) this.draw();
      requestAnimationFrame(draw);
    };
    requestAnimationFrame(draw);
  }

  /** The gateway's signal list (hello): new charts when it differs. */
  setSignals(signals: string[]): void {
    if (signals.join() === this.signals.join() && this.charts.length) return;
    this.signals = signals;
    this.buffer.reset(signals.length);
    this.buildCharts();
    this.announceView();
  }

  /** Which controller each command slot plots: the voltage chart's legend follows. */
  setCommandSlots(slots: CommandSlot[]): void {
    this.slots = slots;
    if (this.signals.length) this.buildCharts();
    this.dirty = true;
  }

  /** The label of `slot`'s controller ("servo"; its key before its status came). */
  private slotLabel(slot: number): string | undefined {
    const s = this.slots.find((x) => x.slot === slot);
    if (!s) return undefined;
    return s.controller || `key ${s.key.toString(16).padStart(8, '0')}`;
  }

  private buildCharts(): void {
    for (const c of this.charts) c.destroy();
    this.charts = [];
    this.plotsEl.replaceChildren();
    const index = new Map(this.signals.map((name, i) => [name, i]));
    const channels = Math.max(1, this.signals.filter((n) => parseSignalName(n).base === 'gap_m').length);
    const traces = (base: string, label: string, ref: boolean): Trace[] => {
      const out: Trace[] = [];
      for (let c = 0; c < channels; ++c) {
        const color = PALETTE[c % PALETTE.length];
        out.push({
          label: `${label}[${c}]`,
          color,
          signal: index.get(`${base}[${c}]`) ?? -1,
          envelope: true,
        });
        if (ref) {
          const signal = index.get(`reference_m[${c}]`) ?? -1;
          out.push({ label: `ref[${c}]`, color, signal, envelope: false, dash: [6, 4] });
        }
      }
      return out;
    };
    const voltage = traces('applied_voltage_v', 'u', false);
    for (const [name, signal] of index) {
      const { base, channel, slot } = parseSignalName(name);
      const label = slot === undefined ? undefined : this.slotLabel(slot);
      if (base !== 'command_v' || slot === undefined || label === undefined) continue;
      const color = COMMAND_COLORS[slot % COMMAND_COLORS.length];
      voltage.push({ label: `${label}[${channel}]`, color, signal, envelope: true, dash: [5, 3] });
    }
    const width = this.chartWidth();
    const make = (id: string, title: string, unit: string, scale: number, t: Trace[]) => {
      const el = h('div', { id, class: 'chart' });
      this.plotsEl.append(el);
      this.charts.push(new Chart(el, title, unit, scale, t, width, 190));
    };
    make('plot-gap', 'Gap and reference', 'mm', 1e3, traces('gap_m', 'gap', true));
    make('plot-current', 'Coil current', 'A', 1, traces('coil_current_a', 'i', false));
    make('plot-voltage', "Applied voltage and each controller's command", 'V', 1, voltage);
  }

  onFrame(f: PlotFrame): void {
    ++this.frames;
    this.buffer.noteDropped(f.droppedBefore);
    this.buffer.append(f);
    this.dirty = true;
  }

  /** Re-sends the view (after a reconnect). */
  announceView(): void {
    this.sendView(this.buffer.windowS, this.plotWidthPx());
  }

  private setWindow(windowS: number): void {
    this.buffer.setWindow(windowS);
    // Buckets of the old width would mix with the new ones: start the window afresh.
    this.buffer.clear();
    this.announceView();
    this.dirty = true;
  }

  private togglePause(): void {
    this.paused = !this.paused;
    this.pauseButton.textContent = this.paused ? 'Resume' : 'Pause';
    this.pauseButton.classList.toggle('on', this.paused);
    this.dirty = true;
  }

  private clear(): void {
    this.buffer.clear();
    this.dirty = true;
    this.draw();
  }

  private draw(): void {
    this.dirty = false;
    const b = this.buffer;
    const newest = b.newestS();
    const range: [number, number] | undefined = Number.isFinite(newest)
      ? [newest - b.windowS, newest]
      : undefined;
    for (const c of this.charts) c.setColumns(b, range);
    this.statsEl.textContent =
      `${this.frames} frames · ${b.framesDropped} dropped (slow browser) · ` +
      `${b.gaps} gaps · ${b.t.length} buckets`;
    const parts: string[] = [];
    const n = b.t.length;
    if (n === 0) {
      this.readoutEl.textContent = 'no plot data yet';
      return;
    }
    for (let s = 0; s < this.signals.length; ++s) {
      const { base, channel, slot } = parseSignalName(this.signals[s]);
      const v = b.last[s][n - 1];
      if (slot !== undefined) {
        const label = this.slotLabel(slot);
        if (label !== undefined) parts.push(`${label}[${channel}] ${fmt(v, 2)} V`);
        continue;
      }
      const shown =
        base === 'gap_m' || base === 'reference_m'
          ? `${fmt(v === null ? NaN : v * 1e3, 3)} mm`
          : base === 'coil_current_a'
            ? `${fmt(v, 3)} A`
            : `${fmt(v, 2)} V`;
      const short =
        { gap_m: 'gap', reference_m: 'ref', coil_current_a: 'i', applied_voltage_v: 'u' }[base] ?? base;
      parts.push(`${short}[${channel}] ${shown}`);
    }
    this.readoutEl.textContent = `t = ${fmt(newest, 3)} s · ` + parts.join(' · ');
  }

  private chartWidth(): number {
    return Math.max(320, Math.floor(this.root.clientWidth) - 8);
  }

  /** The plotting area's width: one bucket per pixel of it. */
  private plotWidthPx(): number {
    return Math.max(100, this.chartWidth() - 90);
  }

  private resizeTimer?: ReturnType<typeof setTimeout>;
  private width = 0;
  private resize(): void {
    // Hidden (the review tab) it has no width; the panel also resizes when only its height
    // changes (the side panels grow). Neither is a new view.
    if (this.root.clientWidth === 0) return;
    const w = this.chartWidth();
    if (w === this.width) return;
    this.width = w;
    for (const c of this.charts) c.setWidth(w);
    // A new view restarts the gateway's buckets: tell it once the resizing is over.
    clearTimeout(this.resizeTimer);
    this.resizeTimer = setTimeout(() => this.announceView(), 250);
  }
}
