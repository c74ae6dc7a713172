// Checks a Foxglove layout against the recording it is for, with Foxglove's own MCAP reader, IDL
// parser and CDR reader: every message path of every panel names a topic of the file and a
// field of that topic's schema, and yields a finite number from the topic's first message
// (RawMessages panels: the topic exists). Catches a layout that would open to empty plots.
//   node layout.mjs LAYOUT.json FILE.mcap
import { readFile } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const [layoutFile, file] = process.argv.slice(2);
const layout = JSON.parse(await readFile(layoutFile, "utf8"));
const bytes = new Uint8Array(await readFile(file));
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
  decompressHandlers: { zstd: (buf, size) => decompress(buf, new Uint8Array(Number(size))) },
});
const topics = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  topics.set(channel.topic, { id, schema });
}
const firstMessages = new Map();
async function firstMessageOf(topic) {
  if (firstMessages.has(topic)) return firstMessages.get(topic);
  const { schema } = topics.get(topic);
  const messageReader = new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data)));
  let decoded;
  for await (const m of reader.readMessages({ topics: [topic] })) {
    decoded = messageReader.readMessage(m.data);
    break;
  }
  firstMessages.set(topic, decoded);
  return decoded;
}
// "topic.field[2].sub": the topic is the longest topic of the file the path starts with.
function splitPath(value) {
  let topic;
  for (const t of topics.keys()) {
    if (value.startsWith(t + ".") && (!topic || t.length > topic.length)) topic = t;
  }
  return topic ? { topic, rest: value.slice(topic.length + 1) } : undefined;
}
const problems = [];
let checked = 0;
for (const [panel, config] of Object.entries(layout.configById ?? {})) {
  if (config.topicPath !== undefined && !topics.has(config.topicPath)) {
    problems.push(`${panel}: topic ${config.topicPath} is not in the recording`);
  }
  for (const p of config.paths ?? []) {
    checked += 1;
    const where = splitPath(p.value);
    if (!where) {
      problems.push(`${panel}: ${p.value} names no topic of the recording`);
      continue;
    }
    const message = await firstMessageOf(where.topic);
    if (message === undefined) {
      problems.push(`${panel}: ${where.topic} has no message`);
      continue;
    }
    let v = message;
    for (const part of where.rest.match(/[A-Za-z_][A-Za-z0-9_]*|\[\d+\]/g) ?? []) {
      v = part.startsWith("[") ? v?.[Number(part.slice(1, -1))] : v?.[part];
    }
    const n = typeof v === "bigint" ? Number(v) : v;
    if (typeof n !== "number" || !Number.isFinite(n)) {
      problems.push(`${panel}: ${p.value} is ${v === undefined ? "no field of the schema" : typeof v}`);
    }
  }
}
if (!layout.layout) problems.push("the layout has no panel arrangement");
console.log(`${layoutFile}: ${Object.keys(layout.configById ?? {}).length} panels, ${checked} paths checked against ${file}`);
for (const p of problems) console.error(`PROBLEM: ${p}`);
process.exit(problems.length ? 1 : 0);
