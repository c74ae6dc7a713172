import { describe, expect, it } from 'vitest';
import { RequestTracker, type Pending } from '../src/requests';
import type { EventMsg } from '../src/protocol';

const event = (request_id: number, kind: number, text = ''): EventMsg => ({
  type: 'event',
  event_seq: 1,
  plant_seq: 1,
  request_id,
  wall_ns: 0,
  kind,
  trip_cause: 0,
  subject: 'x',
  text,
});

describe('RequestTracker', () => {
  it("follows a request from sent to the supervisor's verdict", () => {
    const seen: string[] = [];
    const t = new RequestTracker((p: Pending) => seen.push(`${p.action}:${p.outcome}`));
    const a = t.start('land');
    const b = t.start('activate');
    t.onSent({ type: 'sent', request_id: 77, action: 'land', ref: a.ref });
    t.onSent({ type: 'sent', request_id: 78, action: 'activate', ref: b.ref });
    expect(t.onEvent(event(78, 4, 'controller "zz" is not running'))).toBe(true);
    expect(t.onEvent(event(77, 2))).toBe(true);
    expect(t.onEvent(event(12345, 2))).toBe(false);
    expect(seen).toEqual([
      'land:waiting',
      'activate:waiting',
      'land:sent',
      'activate:sent',
      'activate:rejected',
      'land:accepted',
    ]);
    expect(b.reason).toMatch(/not running/);
    expect(t.open()).toEqual([]);
  });

  it("takes a note's recorded event as its verdict, and ignores the state change a request caused", () => {
    const t = new RequestTracker(() => {});
    const n = t.start('note');
    t.onSent({ type: 'sent', request_id: 5, action: 'note', ref: n.ref });
    t.onEvent(event(5, 9, 'pd step done'));
    expect(n.outcome).toBe('accepted');
    const l = t.start('levitate');
    t.onSent({ type: 'sent', request_id: 6, action: 'levitate', ref: l.ref });
    t.onEvent(event(6, 0, 'ARMED -> LEVITATING'));
    expect(l.outcome).toBe('sent');
  });

  it('matches a verdict that came before the gateway announced the request id', () => {
    const t = new RequestTracker(() => {});
    const a = t.start('stop-recording');
    expect(t.onEvent(event(41, 2, 'stop-recording: stop recording'))).toBe(false);
    t.onSent({ type: 'sent', request_id: 41, action: 'stop-recording', ref: a.ref });
    expect(a.outcome).toBe('accepted');
  });

  it("shows the gateway's refusal, and a missing verdict after the timeout", () => {
    let now = 0;
    const t = new RequestTracker(
      () => {},
      5000,
      () => now,
    );
    const a = t.start('levitate');
    t.onRefused({ type: 'refused', reason: 'a viewer may not change the rig', ref: a.ref });
    expect(a.outcome).toBe('refused');
    const b = t.start('arm');
    t.onSent({ type: 'sent', request_id: 9, action: 'arm', ref: b.ref });
    now = 6000;
    t.expire();
    expect(b.outcome).toBe('no answer');
    t.onEvent(event(9, 2));
    expect(b.outcome).toBe('accepted');
  });

  it('gives up on everything in flight when the link drops', () => {
    const t = new RequestTracker(() => {});
    const a = t.start('step');
    t.abandonAll('the connection to the gateway was lost');
    expect(a.outcome).toBe('no answer');
    expect(a.reason).toMatch(/connection/);
  });
});
