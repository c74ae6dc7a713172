// The dashboard's entry point: one connection to the gateway, the live view, the panels, review.
import './style.css';
import { Connection } from './connection';
import { byId } from './dom';
import { LiveView } from './live';
import { Panels } from './panels';
import type { Action, ControlMsg } from './protocol';
import { RequestTracker } from './requests';
import { ReviewView } from './review';

// The gateway set a cookie with the token on this page's load; keep the token out of the address
// bar (and of screenshots and bookmarks shared with others).
const params = new URLSearchParams(location.search);
if (params.has('token')) {
  params.delete('token');
  history.replaceState(null, '', location.pathname + (params.size ? '?' + params : '') + location.hash);
}

// A gateway may serve several rigs: ?rig=NAME picks one (the gateway's first by default).
const rig = params.get('rig');
const wsUrl =
  `${location.protocol === 'https:' ? 'wss:' : 'ws:'}//${location.host}/ws` +
  (rig ? `?rig=${encodeURIComponent(rig)}` : '');
let connection: Connection;

const tracker = new RequestTracker((p) => panels.showRequest(p), 10000);
const send = (action: Action, fields: { value?: number; argument?: string; text?: string } = {}) => {
  const p = tracker.start(action);
  if (!connection.send({ type: 'request', action, ref: p.ref, ...fields })) {
    tracker.onRefused({ type: 'refused', ref: p.ref, reason: 'not connected to the gateway' });
  }
};
const panels = new Panels(send);
const live = new LiveView(byId('live-plots'), (window_s, width_px) =>
  connection?.send({ type: 'view', window_s, width_px }),
);

connection = new Connection(wsUrl, {
  onOpen: () => live.announceView(),
  onLink: (state, detail) => {
    const el = byId('link');
    el.className = 'link ' + state;
    el.textContent =
      state === 'open' ? 'live' : state === 'connecting' ? 'connecting…' : 'disconnected: ' + detail;
    panels.setStale(state !== 'open');
    if (state === 'closed') console.warn(`gateway link closed: ${detail}`);
    if (state === 'closed') tracker.abandonAll('the connection to the gateway was lost');
  },
  onFrame: (f) => live.onFrame(f),
  onControl: (m: ControlMsg) => {
    switch (m.type) {
      case 'hello':
        panels.setRole(m.role);
        panels.setRigs(m.rig, m.rigs);
        live.setSignals(m.signals);
        break;
      case 'command_slots':
        live.setCommandSlots(m.slots);
        break;
      case 'plant_info':
        panels.setPlantInfo(m);
        break;
      case 'state':
        panels.setState(m);
        break;
      case 'controller':
        panels.setController(m);
        break;
      case 'loop':
        panels.setLoop(m);
        break;
      case 'event':
        tracker.onEvent(m);
        panels.addEvent(m);
        break;
      case 'sent':
        tracker.onSent(m);
        break;
      case 'refused':
        tracker.onRefused(m);
        break;
    }
  },
});
connection.start();
setInterval(() => tracker.expire(), 1000);

const review = new ReviewView(byId('review-section'));
const show = (tab: 'live' | 'review') => {
  byId('live-section').hidden = tab !== 'live';
  byId('review-section').hidden = tab !== 'review';
  byId('tab-live').classList.toggle('on', tab === 'live');
  byId('tab-review').classList.toggle('on', tab === 'review');
  if (tab === 'review') review.show();
  location.hash = tab === 'review' ? '#review' : '';
};
byId('tab-live').addEventListener('click', () => show('live'));
byId('tab-review').addEventListener('click', () => show('review'));
if (location.hash === '#review') show('review');
