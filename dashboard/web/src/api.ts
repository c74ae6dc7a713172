// The gateway's HTTP API for recordings (dashboard/README.md), typed for the review view.
import { decodePlotFrame, type PlotFrame } from './protocol';

export class ApiError extends Error {
  constructor(
    public readonly status: number,
    message: string,
  ) {
    super(message);
  }
}

/** GETs `path` (the token travels in the gateway's cookie); a non-2xx answer throws its text. */
export async function get(path: string): Promise<Response> {
  const res = await fetch(path, { credentials: 'same-origin' });
  if (!res.ok) throw new ApiError(res.status, `${res.status}: ${(await res.text()).trim()}`);
  return res;
}

export async function getJson<T>(path: string): Promise<T> {
  return (await (await get(path)).json()) as T;
}

/** The decimated series of a recording over [t0, t1] at `width` buckets. */
export async function getSeries(
  name: string,
  t0: number | undefined,
  t1: number | undefined,
  width: number,
): Promise<PlotFrame> {
  const q = new URLSearchParams({ width: String(Math.round(width)) });
  if (t0 !== undefined) q.set('t0', String(t0));
  if (t1 !== undefined) q.set('t1', String(t1));
  const res = await get(`/api/recordings/${encodeURIComponent(name)}/series?${q}`);
  return decodePlotFrame(await res.arrayBuffer());
}

/** A decoded frame as plot columns (NaN: no value). */
export function frameColumns(f: PlotFrame): {
  t: number[];
  min: (number | null)[][];
  max: (number | null)[][];
  last: (number | null)[][];
} {
  const nn = (a: Float32Array) => Array.from(a, (v) => (Number.isFinite(v) ? v : null));
  return { t: Array.from(f.t0), min: f.min.map(nn), max: f.max.map(nn), last: f.last.map(nn) };
}
