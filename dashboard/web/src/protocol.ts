// What the gateway and the browser say to each other (dashboard/README.md): the JSON control
// messages, the names of the supervisor's wire enumerations, and the binary plot frame.

/** The supervisor's states, by their SUPERVISOR_STATE_* value (idl/maglev.idl). */
export const STATE_NAMES = ['IDLE', 'ARMED', 'LEVITATING', 'TRIPPED', 'LANDING', 'ESTOP'] as const;

/** SupervisorEvent.kind, by its EVENT_* value (idl/maglev.idl). */
export const EVENT_KIND_NAMES: Record<number, string> = {
  0: 'state',
  1: 'trip',
  2: 'accepted',
  3: 'switch',
  4: 'rejected',
  5: 'info',
  6: 'recording failed',
  7: 'duplicate controller',
  8: 'refused by plant',
  9: 'note',
};
export const EVENT_OPERATOR_ACTION = 2;
export const EVENT_REQUEST_REJECTED = 4;
export const EVENT_NOTE = 9;

export function eventKindName(kind: number): string {
  return EVENT_KIND_NAMES[kind] ?? `kind ${kind}`;
}

/** The actions an operator may ask for (supervisor/names.cpp request_name()). */
export type Action =
  | 'arm'
  | 'disarm'
  | 'levitate'
  | 'land'
  | 'estop'
  | 'reset'
  | 'activate'
  | 'step'
  | 'start-recording'
  | 'stop-recording'
  | 'note';

export interface Hello {
  type: 'hello';
  client: number;
  role: 'viewer' | 'operator';
  signals: string[];
  /** The rig this connection shows, and every rig the gateway serves (several: --rig A --rig B). */
  rig?: string;
  rigs?: string[];
}
export interface PlantInfoMsg {
  type: 'plant_info';
  rig: string;
  model: string;
  mode: string;
  channels: number;
  channel_names: string[];
  sample_period_s: number;
  scenario: string;
}
export interface Trip {
  cause: number;
  cause_name: string;
  plant_seq: number;
  subject: string;
  detail: string;
}
export interface StateMsg {
  type: 'state';
  state: string;
  heartbeat: number;
  active_controller: string;
  plant_seq: number;
  trips: Trip[];
  recording: string;
  recording_error: string;
}
export interface ControllerMsg {
  type: 'controller';
  id: string;
  kind: string;
  state: 'active' | 'standby' | 'fault';
  tracking: boolean;
  shadow_ok: boolean;
  last_sample_seq: number;
  samples_skipped: number;
  compute_p50_us: number;
  compute_p99_us: number;
}
export interface LoopMsg {
  type: 'loop';
  ticks: number;
  deadline_misses: number;
  deadline_misses_window: number;
  round_trip_p50_us: number;
  round_trip_p99_us: number;
  guard_engagements: number;
  trace_dropped: number;
}
export interface EventMsg {
  type: 'event';
  event_seq: number;
  plant_seq: number;
  request_id: number;
  wall_ns: number;
  kind: number;
  trip_cause: number;
  subject: string;
  text: string;
}
export interface SentMsg {
  type: 'sent';
  request_id: number;
  action: string;
  ref?: number;
}
export interface RefusedMsg {
  type: 'refused';
  reason: string;
  ref?: number;
}
/** Which controller each command slot of the live signals ("command_v.slot0[0]", ...) plots. */
export interface CommandSlot {
  slot: number;
  key: number;
  /** Its id once its status came; empty before. */
  controller: string;
}
export interface CommandSlotsMsg {
  type: 'command_slots';
  slots: CommandSlot[];
}
export type ControlMsg =
  | Hello
  | PlantInfoMsg
  | StateMsg
  | ControllerMsg
  | LoopMsg
  | EventMsg
  | SentMsg
  | RefusedMsg
  | CommandSlotsMsg;

/** A decoded plot frame (dashboard/gateway/frame_codec.h has the byte layout). */
export interface PlotFrame {
  frameSeq: number;
  droppedBefore: number;
  firstTick: number;
  lastTick: number;
  signals: number;
  /** Bucket start times [s of plant time]. */
  t0: Float64Array;
  /** Per signal, one value per bucket; NaN where the bucket had no value. */
  min: Float32Array[];
  max: Float32Array[];
  last: Float32Array[];
}

export const FRAME_VERSION = 1;
export const FRAME_HEADER_BYTES = 44;

export class BadFrame extends Error {}

/** Reads what encode_plot_frame() writes; throws BadFrame for anything else, as the C++ does. */
export function decodePlotFrame(buffer: ArrayBuffer): PlotFrame {
  const bytes = new Uint8Array(buffer);
  const view = new DataView(buffer);
  if (
    bytes.length < FRAME_HEADER_BYTES ||
    String.fromCharCode(bytes[0], bytes[1], bytes[2], bytes[3]) !== 'MGLF'
  ) {
    throw new BadFrame(`plot frame: no MGLF header in ${bytes.length} bytes`);
  }
  const version = view.getUint16(4, true);
  if (version !== FRAME_VERSION) {
    throw new BadFrame(`plot frame: version ${version}, this decoder reads ${FRAME_VERSION}`);
  }
  const signals = view.getUint16(6, true);
  const buckets = view.getUint32(8, true);
  const want = FRAME_HEADER_BYTES + 8 * buckets + 12 * buckets * signals;
  if (bytes.length !== want) {
    throw new BadFrame(`plot frame: ${bytes.length} bytes, its header says ${want}`);
  }
  // Tick numbers stay far below 2^53 (28 years at 10 kHz), so numbers hold them exactly.
  const u64 = (at: number) => Number(view.getBigUint64(at, true));
  const frame: PlotFrame = {
    frameSeq: u64(12),
    droppedBefore: u64(20),
    firstTick: u64(28),
    lastTick: u64(36),
    signals,
    t0: new Float64Array(buckets),
    min: [],
    max: [],
    last: [],
  };
  let at = FRAME_HEADER_BYTES;
  for (let b = 0; b < buckets; ++b, at += 8) frame.t0[b] = view.getFloat64(at, true);
  const floats = () => {
    const a = new Float32Array(buckets);
    for (let b = 0; b < buckets; ++b, at += 4) a[b] = view.getFloat32(at, true);
    return a;
  };
  for (let s = 0; s < signals; ++s) {
    frame.min.push(floats());
    frame.max.push(floats());
    frame.last.push(floats());
  }
  return frame;
}

/** "gap_m[2]" → { base: "gap_m", channel: 2 }. */
export function parseSignalName(name: string): { base: string; channel: number; slot?: number } {
  const m = /^(.*)\[(\d+)\]$/.exec(name);
  if (!m) return { base: name, channel: 0 };
  const slot = /^command_v\.slot(\d+)$/.exec(m[1]);
  return slot
    ? { base: 'command_v', channel: Number(m[2]), slot: Number(slot[1]) }
    : { base: m[1], channel: Number(m[2]) };
}
