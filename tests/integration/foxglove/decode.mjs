// Decodes every message of a maglev-hil recording the way Foxglove does: the schema is
// parsed from the omgidl text stored in the file (@foxglove/omgidl-parser) and each CDR
// payload is read with @foxglove/omgidl-serialization. Independent of our C++ reader and
// of Fast DDS. Checks that every channel decodes, that the plant trace holds every seq
// from its first to its last without a gap, that plant/sample has every one of those ticks
// as a message of its own, one sample period of log time apart, and that the figures agree with the
// recording's own "recording_summary" metadata (a recovered file has a "recovery" record
// instead).
//   node decode.mjs FILE.mcap
import { readFile } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const file = process.argv[2];
const bytes = new Uint8Array(await readFile(file));
const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (buf, size) => decompress(buf, new Uint8Array(Number(size))) },
});
const problems = [];
const readers = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr") {
    problems.push(`${channel.topic}: encodings ${schema.encoding}/${channel.messageEncoding}`);
    continue;
  }
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  readers.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, definitions) });
}
const counts = {};
let first = null, last = null, samples = 0, gaps = 0, lastGap = null;
// plant/sample as a generic tool sees it: one message per tick, in log-time order.
let tick = null, tickFirst = null, tickCount = 0, tickGaps = 0, tickSpacing = 0, tickSequence = 0;
for await (const m of reader.readMessages()) {
  const r = readers.get(m.channelId);
  if (!r) continue;
  let msg;
  try {
    msg = r.reader.readMessage(m.data);
  } catch (e) {
    problems.push(`${r.topic} sequence ${m.sequence}: ${e.message}`);
    continue;
  }
  counts[r.topic] = (counts[r.topic] ?? 0) + 1;
  if (r.topic === "plant/sample") {
    const seq = BigInt(msg.seq), t = BigInt(msg.t_ns);
    if (tick !== null) {
      if (seq !== tick.seq + 1n) tickGaps += 1;
      else if (m.logTime - tick.logTime !== t - tick.t) tickSpacing += 1;
    }
    if (BigInt(m.sequence) !== (seq & 0xffffffffn)) tickSequence += 1;
    if (tickFirst === null) tickFirst = { t, logTime: m.logTime };
    tick = { seq, t, logTime: m.logTime };
    tickCount += 1;
  }
  if (r.topic === "plant/trace") {
    for (const s of msg.samples) {
      const seq = BigInt(s.seq);
      if (last !== null && seq !== last + 1n) {
        gaps += 1;
        lastGap = `${last} -> ${seq}`;
      }
      if (first === null) first = seq;
      last = seq;
      samples += 1;
      if (s.gap_m.length !== 8 || !Number.isFinite(s.gap_m[0])) problems.push(`bad gap_m at seq ${seq}`);
    }
  }
}
let summary;
for await (const record of reader.readMetadata({ name: "recording_summary" })) summary = record.metadata;
if (!counts["plant/trace"]) problems.push("no plant/trace message decoded");
const recoveredFile = summary === undefined;
let tickLine = "no plant/sample";
if (tickCount > 0) {
  const spanNs = Number(tick.logTime - tickFirst.logTime);
  const hz = tickCount > 1 ? (1e9 * (tickCount - 1)) / spanNs : NaN;
  tickLine = `plant/sample ${tickCount} messages at ${hz.toFixed(1)} Hz of log time, ${tickGaps} gaps`;
  // A recovered file may have lost the chunk with the last batch's ticks (written after it),
  // never more than one batch of 100; a complete file has every one.
  const short = samples - tickCount;
  if (short !== 0 && !(recoveredFile && short > 0 && short <= 100 && tick.seq <= last)) {
    problems.push(`plant/sample has ${tickCount} messages, plant/trace ${samples} samples`);
  }
  if (tickGaps) problems.push(`plant/sample has ${tickGaps} gap(s) in log-time order`);
  if (tickSpacing) problems.push(`plant/sample: ${tickSpacing} log-time steps differ from plant time`);
  if (tickSequence) problems.push(`plant/sample: ${tickSequence} message sequences are not the tick`);
} else if (samples > 0) {
  problems.push("plant/trace has samples but plant/sample has no message");
}
if (gaps) problems.push(`plant/trace has ${gaps} seq gap(s), last ${lastGap}`);
if (summary) {
  const get = (k) => summary.get(k);
  const want = { plant_samples: String(samples), first_plant_seq: String(first), last_plant_seq: String(last) };
  for (const [k, v] of Object.entries(want)) {
    if (get(k) !== undefined && get(k) !== v) problems.push(`recording_summary ${k} = ${get(k)}, decoded ${v}`);
  }
} else {
  // A file rebuilt by `maglev-review recover` from a crashed recorder's: the summary was never
  // written, and the "recovery" record says so.
  let recovery;
  for await (const record of reader.readMetadata({ name: "recovery" })) recovery = record.metadata;
  if (recovery) {
    console.log(`${file}: recovered from ${recovery.get("source")} (no recording_summary)`);
  } else {
    problems.push("no recording_summary metadata");
  }
}
console.log(`${file}: decoded ${Object.entries(counts).map(([t, n]) => `${t} ${n}`).join(", ")}; ` +
            `plant seqs ${first}..${last}, ${samples} samples, ${gaps} gaps; ${tickLine}`);
for (const p of problems) console.error(`PROBLEM: ${p}`);
process.exit(problems.length ? 1 : 0);
