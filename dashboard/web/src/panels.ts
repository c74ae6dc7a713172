// The side panels of the live view: controls, the state and its trips, controllers, loop, events.
import { byId, fill, fmt, h } from './dom';
import {
  eventKindName,
  type Action,
  type ControllerMsg,
  type EventMsg,
  type LoopMsg,
  type PlantInfoMsg,
  type StateMsg,
} from './protocol';
import type { Pending } from './requests';

export interface RequestSender {
  (action: Action, fields?: { value?: number; argument?: string; text?: string }): void;
}

const STATE_CLASS: Record<string, string> = {
  IDLE: 'idle',
  ARMED: 'armed',
  LEVITATING: 'levitating',
  TRIPPED: 'tripped',
  LANDING: 'landing',
  ESTOP: 'estop',
};

/**
 * Everything around the plots: the state badge and latched trips (in the header, so they are
 * always seen), the operator's controls with each request's outcome, the controllers with their
 * state and compute times, the plant's loop figures and the events timeline. It renders what
 * the gateway last said; it holds no state of the rig of its own.
 */
export class Panels {
  private controllers = new Map<string, ControllerMsg>();
  private rows = new Map<string, { tr: HTMLElement; cells: HTMLElement[]; button: HTMLButtonElement }>();
  private events: EventMsg[] = [];
  private requests: Pending[] = [];
  private state?: StateMsg;
  private info?: PlantInfoMsg;
  private operator = false;

  constructor(private readonly send: RequestSender) {
    this.buildControls();
    byId('estop').addEventListener('click', () => this.send('estop'));
    window.addEventListener('keydown', (e) => {
      // Esc stops the rig from anywhere on the page, also from a text field.
      if (e.key === 'Escape') {
        e.preventDefault();
        this.send('estop');
      }
    });
  }

  setRole(role: 'viewer' | 'operator'): void {
    this.operator = role === 'operator';
    byId('role').textContent = this.operator ? 'operator' : 'viewer (read only)';
    byId('role').className = 'role ' + role;
    for (const el of document.querySelectorAll<HTMLButtonElement | HTMLInputElement>('.operator-only')) {
      el.disabled = !this.operator;
      el.title = this.operator ? '' : 'a viewer token cannot change the rig (an operator token is needed)';
    }
    this.renderControllers();
  }

  /** Several rigs: a selector that opens the page on another (the token is in the cookie). */
  setRigs(rig: string | undefined, rigs: string[] | undefined): void {
    const select = byId<HTMLSelectElement>('rig-select');
    select.hidden = !rigs || rigs.length < 2;
    if (select.hidden || !rigs) return;
    fill(select, ...rigs.map((r) => h('option', { value: r, selected: r === rig }, r)));
    select.onchange = () => {
      const q = new URLSearchParams(location.search);
      q.set('rig', select.value);
      location.assign(`${location.pathname}?${q}${location.hash}`);
    };
  }

  setPlantInfo(m: PlantInfoMsg): void {
    this.info = m;
    byId('rig').textContent = `${m.rig} · ${m.model} · ${m.mode}` + (m.scenario ? ` · ${m.scenario}` : '');
  }

  setState(m: StateMsg): void {
    this.state = m;
    const badge = byId('state');
    badge.textContent = m.state;
    badge.className = 'state ' + (STATE_CLASS[m.state] ?? 'unknown');
    const trips = byId('trips');
    fill(
      trips,
      ...m.trips.map((t) =>
        h(
          'div',
          { class: 'trip' },
          h('b', {}, `TRIP: ${t.cause_name}`),
          ` ${t.subject ? '(' + t.subject + ') ' : ''}${t.detail} at tick ${t.plant_seq}`,
        ),
      ),
    );
    trips.hidden = m.trips.length === 0;
    fill(
      byId('recording'),
      m.recording ? h('span', { class: 'rec' }, '● recording ', h('code', {}, m.recording)) : 'not recording',
      m.recording_error ? h('div', { class: 'error' }, m.recording_error) : null,
    );
    this.renderControllers();
  }

  setController(m: ControllerMsg): void {
    this.controllers.set(m.id, m);
    this.renderControllers();
  }

  setLoop(m: LoopMsg): void {
    const rows: [string, string][] = [
      ['ticks', String(m.ticks)],
      ['deadline misses', `${m.deadline_misses} (${m.deadline_misses_window} in the last window)`],
      ['round trip p50 / p99', `${fmt(m.round_trip_p50_us, 1)} / ${fmt(m.round_trip_p99_us, 1)} µs`],
      ['guard engagements', String(m.guard_engagements)],
      ['trace samples dropped', String(m.trace_dropped)],
    ];
    fill(byId('loop'), ...rows.map(([k, v]) => h('tr', {}, h('th', {}, k), h('td', {}, v))));
  }

  addEvent(e: EventMsg): void {
    this.events.unshift(e);
    if (this.events.length > 200) this.events.length = 200;
    const period = this.info?.sample_period_s ?? 1e-4;
    fill(
      byId('events'),
      ...this.events.map((ev) =>
        h(
          'li',
          { class: 'event k' + ev.kind },
          h('span', { class: 'when' }, `${fmt(ev.plant_seq * period, 3)} s`),
          h('span', { class: 'kind' }, eventKindName(ev.kind)),
          h('span', { class: 'subject', title: ev.subject }, ev.subject),
          h('span', { class: 'text' }, ev.text),
        ),
      ),
    );
  }

  /** A request's progress, newest first; the last few stay listed. */
  showRequest(p: Pending): void {
    this.requests = [p, ...this.requests.filter((r) => r.ref !== p.ref)].slice(0, 6);
    fill(
      byId('requests'),
      ...this.requests.map((r) =>
        h(
          'li',
          {
            class: 'outcome ' + r.outcome.replace(' ', '-'),
            'data-action': r.action,
            'data-request-id': r.requestId,
          },
          h('b', {}, r.action),
          ` ${r.outcome}`,
          r.reason ? h('span', { class: 'reason' }, ': ' + r.reason) : null,
        ),
      ),
    );
  }

  /** The link to the gateway went down: the figures shown are stale. */
  setStale(stale: boolean): void {
    document.body.classList.toggle('stale', stale);
  }

  private buildControls(): void {
    const action = (label: string, a: Action, extra = '') =>
      h('button', { class: 'operator-only ' + extra, 'data-action': a, onclick: () => this.send(a) }, label);
    const stepInput = h('input', {
      id: 'step-mm',
      type: 'number',
      step: '0.1',
      value: '0.5',
      class: 'operator-only',
      title: 'reference offset from the operating gap [mm]',
    });
    const noteInput = h('input', {
      id: 'note-text',
      type: 'text',
      placeholder: 'note for the recording',
      class: 'operator-only',
    });
    fill(
      byId('controls'),
      h(
        'div',
        { class: 'row' },
        action('Arm', 'arm'),
        action('Levitate', 'levitate'),
        action('Land', 'land'),
        action('Reset', 'reset'),
        action('Disarm', 'disarm'),
      ),
      h(
        'div',
        { class: 'row' },
        h('label', {}, 'step ', stepInput, ' mm '),
        h(
          'button',
          {
            class: 'operator-only',
            'data-action': 'step',
            onclick: () => {
              const mm = Number(stepInput.value);
              if (!Number.isFinite(mm)) return;
              this.send('step', { value: mm * 1e-3 });
            },
          },
          'Step',
        ),
      ),
      h(
        'div',
        { class: 'row' },
        action('Start recording', 'start-recording'),
        action('Stop recording', 'stop-recording'),
      ),
      h(
        'div',
        { class: 'row' },
        noteInput,
        h(
          'button',
          {
            class: 'operator-only',
            'data-action': 'note',
            onclick: () => {
              if (!noteInput.value.trim()) return;
              this.send('note', { text: noteInput.value });
              noteInput.value = '';
            },
          },
          'Note',
        ),
      ),
    );
  }

  /**
   * Updates the controllers' rows in place: a status comes ~10 times a second per controller,
   * and a row rebuilt each time would replace its Activate button between a press and its
   * release, losing the click.
   */
  private renderControllers(): void {
    const table = byId('controllers');
    if (!table.firstChild) {
      table.append(
        h('tr', {}, ...['id', 'state', 'shadow', 'compute µs', 'skipped', ''].map((t) => h('th', {}, t))),
      );
    }
    const active = this.state?.active_controller ?? '';
    const ids = [...this.controllers.keys()].sort();
    for (const id of ids) {
      const c = this.controllers.get(id)!;
      let row = this.rows.get(id);
      if (!row) {
        const cells = Array.from({ length: 5 }, () => h('td', {}));
        const button = h(
          'button',
          {
            class: 'operator-only activate',
            'data-activate': id,
            onclick: () => this.send('activate', { argument: id }),
          },
          'activate',
        );
        const tr = h('tr', { 'data-controller': id }, ...cells, h('td', {}, button));
        row = { tr, cells, button };
        this.rows.set(id, row);
        // Rows in id order: insert before the first row whose id sorts after this one.
        const next = ids.slice(ids.indexOf(id) + 1).find((other) => this.rows.has(other));
        table.insertBefore(tr, next ? this.rows.get(next)!.tr : null);
      }
      row.tr.className = 'ctl ' + c.state;
      const texts = [
        c.id,
        c.state,
        c.state === 'active' ? '' : c.shadow_ok ? 'ok' : 'not ok',
        `${fmt(c.compute_p50_us, 1)} / ${fmt(c.compute_p99_us, 1)}`,
        String(c.samples_skipped),
      ];
      texts.forEach((t, k) => {
        if (row!.cells[k].textContent !== t) row!.cells[k].textContent = t;
      });
      row.cells[0].title = c.kind;
      row.cells[3].title = 'compute time p50 / p99';
      row.button.disabled = !this.operator || c.id === active || c.state === 'fault';
      row.button.textContent = c.id === active ? 'active' : 'activate';
    }
  }
}
