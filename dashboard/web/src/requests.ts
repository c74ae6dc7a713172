// An operator's requests and what became of each: sent, accepted or rejected by the supervisor.
import {
  EVENT_NOTE,
  EVENT_OPERATOR_ACTION,
  EVENT_REQUEST_REJECTED,
  type Action,
  type EventMsg,
  type RefusedMsg,
  type SentMsg,
} from './protocol';

export type Outcome = 'waiting' | 'sent' | 'accepted' | 'rejected' | 'refused' | 'no answer';

export interface Pending {
  ref: number;
  action: Action;
  requestId?: number;
  outcome: Outcome;
  /** Why it was rejected or refused, or what the supervisor said. */
  reason: string;
  sentAtMs: number;
}

/**
 * Follows each request from the button to the supervisor's verdict. The browser tags a request
 * with its own `ref`; the gateway echoes it in `sent` (with the request id it gave the
 * SupervisorRequest) or `refused` (a viewer's request, an unknown action); the supervisor then
 * answers with an event carrying that request id: accepted (EVENT_OPERATOR_ACTION) or rejected
 * with its reason (EVENT_REQUEST_REJECTED); a note's verdict is its EVENT_NOTE. A request that hears nothing within `timeoutMs` is
 * marked "no answer" (a supervisor that is not running). Every change is reported to `onChange`.
 */
export class RequestTracker {
  private nextRef = 1;
  private byRef = new Map<number, Pending>();
  private byRequestId = new Map<number, Pending>();
  /** Verdicts with a request id not (yet) announced to this browser: the newest 64. */
  private unclaimed = new Map<number, EventMsg>();

  constructor(
    private readonly onChange: (p: Pending) => void,
    private readonly timeoutMs = 5000,
    private readonly now: () => number = () => Date.now(),
  ) {}

  /** A new request; returns its ref, to send with it. */
  start(action: Action): Pending {
    const p: Pending = {
      ref: this.nextRef++,
      action,
      outcome: 'waiting',
      reason: '',
      sentAtMs: this.now(),
    };
    this.byRef.set(p.ref, p);
    this.onChange(p);
    return p;
  }

  onSent(m: SentMsg): void {
    const p = m.ref !== undefined ? this.byRef.get(m.ref) : undefined;
    if (!p) return;
    p.requestId = m.request_id;
    p.outcome = 'sent';
    this.byRequestId.set(m.request_id, p);
    this.onChange(p);
    // Its verdict may have come first (a gateway that announces the id after sending).
    const early = this.unclaimed.get(m.request_id);
    if (early) {
      this.unclaimed.delete(m.request_id);
      this.onEvent(early);
    }
  }

  onRefused(m: RefusedMsg): void {
    const p = m.ref !== undefined ? this.byRef.get(m.ref) : undefined;
    if (!p) return;
    this.finish(p, 'refused', m.reason);
  }

  /** True when the event answered one of this browser's requests. */
  onEvent(e: EventMsg): boolean {
    const p = e.request_id ? this.byRequestId.get(e.request_id) : undefined;
    if (!p) {
      if (
        e.request_id &&
        (e.kind === EVENT_REQUEST_REJECTED || e.kind === EVENT_OPERATOR_ACTION || e.kind === EVENT_NOTE)
      ) {
        this.unclaimed.set(e.request_id, e);
        if (this.unclaimed.size > 64) this.unclaimed.delete(this.unclaimed.keys().next().value!);
      }
      return false;
    }
    if (e.kind === EVENT_REQUEST_REJECTED) this.finish(p, 'rejected', e.text);
    // A note's verdict is the note itself, recorded; other events of the request (the state
    // change it caused) come besides the verdict.
    else if (e.kind === EVENT_OPERATOR_ACTION || e.kind === EVENT_NOTE) this.finish(p, 'accepted', e.text);
    return true;
  }

  /**
   * Marks requests older than the timeout as unanswered; call now and then. They stay followed
   * for a while longer, so a verdict that comes late (a supervisor busy closing a recording)
   * still replaces the "no answer".
   */
  expire(): void {
    const t = this.now();
    for (const p of [...this.byRef.values()]) {
      if (p.outcome !== 'no answer' && t - p.sentAtMs > this.timeoutMs) {
        p.outcome = 'no answer';
        p.reason = `no verdict from the supervisor within ${this.timeoutMs / 1000} s`;
        this.onChange(p);
      } else if (t - p.sentAtMs > 12 * this.timeoutMs) {
        this.finish(p, 'no answer', p.reason);
      }
    }
  }

  /** Requests still waiting for a verdict. */
  open(): Pending[] {
    return [...this.byRef.values()];
  }

  /** A lost connection: nothing in flight will be answered on it. */
  abandonAll(reason: string): void {
    for (const p of [...this.byRef.values()]) this.finish(p, 'no answer', reason);
  }

  private finish(p: Pending, outcome: Outcome, reason: string): void {
    p.outcome = outcome;
    p.reason = reason;
    this.byRef.delete(p.ref);
    if (p.requestId !== undefined) this.byRequestId.delete(p.requestId);
    this.onChange(p);
  }
}
