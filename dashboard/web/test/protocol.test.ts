import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { BadFrame, decodePlotFrame, eventKindName, parseSignalName } from '../src/protocol';

// The same bytes tests/dashboard/test_frame_codec.cpp checks the C++ encoder writes, so the two
// sides of the wire are held to one layout.
const fixture = readFileSync(new URL('./fixtures/frame_v1.bin', import.meta.url));
const buffer = () => fixture.buffer.slice(fixture.byteOffset, fixture.byteOffset + fixture.byteLength);

describe('decodePlotFrame', () => {
  it("reads the C++ encoder's frame field by field", () => {
    const f = decodePlotFrame(buffer());
    expect(f.signals).toBe(2);
    expect(f.frameSeq).toBe(5);
    expect(f.droppedBefore).toBe(2);
    expect(f.firstTick).toBe(100);
    expect(f.lastTick).toBe(399);
    expect(Array.from(f.t0)).toEqual([0.01, 0.02, 0.03]);
    expect(Array.from(f.min[0])).toEqual([1, 2, 3]);
    expect(Array.from(f.max[0])).toEqual([1.5, 2.5, 3.5]);
    expect(Array.from(f.last[0])).toEqual([1.25, 2.25, 3.25]);
    expect(f.min[1][0]).toBe(-1);
    expect(Number.isNaN(f.min[1][1])).toBe(true);
    expect(f.last[1][2]).toBe(0);
  });

  it('refuses a truncated, padded, foreign or newer frame, saying why', () => {
    const good = new Uint8Array(buffer());
    expect(() => decodePlotFrame(good.slice(0, good.length - 1).buffer)).toThrow(/header says/);
    const padded = new Uint8Array(good.length + 4);
    padded.set(good);
    expect(() => decodePlotFrame(padded.buffer)).toThrow(BadFrame);
    const foreign = good.slice();
    foreign[0] = 'X'.charCodeAt(0);
    expect(() => decodePlotFrame(foreign.buffer)).toThrow(/no MGLF header/);
    const newer = good.slice();
    newer[4] = 2;
    expect(() => decodePlotFrame(newer.buffer)).toThrow(/version 2/);
    expect(() => decodePlotFrame(new ArrayBuffer(10))).toThrow(BadFrame);
  });
});

describe('names', () => {
  it('splits signal names into base and channel', () => {
    expect(parseSignalName('gap_m[3]')).toEqual({ base: 'gap_m', channel: 3 });
    expect(parseSignalName('plain')).toEqual({ base: 'plain', channel: 0 });
  });
  it("reads a controller's command slot out of its signal name", () => {
    expect(parseSignalName('command_v.slot2[5]')).toEqual({ base: 'command_v', channel: 5, slot: 2 });
    expect(parseSignalName('command_v[1]')).toEqual({ base: 'command_v', channel: 1 });
  });
  it('names event kinds as the IDL numbers them', () => {
    expect(eventKindName(1)).toBe('trip');
    expect(eventKindName(4)).toBe('rejected');
    expect(eventKindName(42)).toBe('kind 42');
  });
});
