// The browser's one WebSocket to the gateway, re-opened with backoff when it drops.
import { decodePlotFrame, type ControlMsg, type PlotFrame } from './protocol';

export type LinkState = 'connecting' | 'open' | 'closed';

export interface ConnectionHandlers {
  onControl(m: ControlMsg): void;
  onFrame(f: PlotFrame): void;
  onLink(state: LinkState, detail: string): void;
  /** Called on every (re)open, before anything arrives: the place to send the view. */
  onOpen(send: (m: object) => void): void;
}

/**
 * Opens `url` and keeps it open: after a close it waits 0.5 s, then twice as long each time up
 * to 10 s, and starts over at 0.5 s once a connection has lasted. The gateway greets every new
 * connection with a snapshot (hello, plant info, state, each controller, loop figures), so a
 * reconnect needs nothing else. Text messages are JSON control messages, binary ones plot frames;
 * a frame that does not decode is reported, never drawn.
 */
export class Connection {
  private ws?: WebSocket;
  private delayMs = 500;
  private stopped = false;
  private timer?: ReturnType<typeof setTimeout>;

  constructor(
    private readonly url: string,
    private readonly h: ConnectionHandlers,
  ) {}

  start(): void {
    this.stopped = false;
    this.open();
  }

  stop(): void {
    this.stopped = true;
    clearTimeout(this.timer);
    this.ws?.close();
  }

  /** Sends a JSON message; false when the link is down. */
  send(m: object): boolean {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(m));
    return true;
  }

  private open(): void {
    this.h.onLink('connecting', this.url.replace(/token=[^&]*/, 'token=…'));
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    let openedAt = 0;
    ws.onopen = () => {
      openedAt = Date.now();
      this.h.onLink('open', '');
      this.h.onOpen((m) => ws.send(JSON.stringify(m)));
    };
    ws.onmessage = (ev: MessageEvent) => {
      if (typeof ev.data === 'string') {
        try {
          this.h.onControl(JSON.parse(ev.data) as ControlMsg);
        } catch (e) {
          console.error('gateway sent text that is not JSON', e);
        }
        return;
      }
      try {
        this.h.onFrame(decodePlotFrame(ev.data as ArrayBuffer));
      } catch (e) {
        console.error(String(e));
      }
    };
    ws.onclose = (ev: CloseEvent) => {
      if (this.ws !== ws) return;
      if (openedAt && Date.now() - openedAt > 5000) this.delayMs = 500;
      const why = ev.reason || (ev.code === 1006 ? 'the gateway is unreachable' : `code ${ev.code}`);
      this.h.onLink('closed', `${why}; retrying in ${(this.delayMs / 1000).toFixed(1)} s`);
      if (this.stopped) return;
      this.timer = setTimeout(() => this.open(), this.delayMs);
      this.delayMs = Math.min(this.delayMs * 2, 10000);
    };
  }
}
