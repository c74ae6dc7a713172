// Conformance check of a maglev-hil MCAP file with the official TypeScript
// reader, independent of our own C++ reader.
//
// Usage: node check.mjs FILE.mcap EXPECTED.json
// EXPECTED.json (written by mcap_conformance_writer) lists the header,
// schemas, channels, metadata, attachments, every message (payload in hex)
// and the chunk count. The file is read twice: with McapIndexedReader (uses
// the footer, summary, chunk and message indexes) and with McapStreamReader
// (reads the data section record by record). Both validate CRCs. Exit status
// 0 = everything matches; 1 = a mismatch (each is printed) or an error
// raised by the reader itself (e.g. a CRC it rejects).
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { decompress } from "fzstd";

const [file, expectedPath] = process.argv.slice(2);
if (!file || !expectedPath) {
  console.error("usage: node check.mjs FILE.mcap EXPECTED.json");
  process.exit(2);
}
const bytes = new Uint8Array(await readFile(file));
const expected = JSON.parse(await readFile(expectedPath, "utf8"));
const problems = [];
const check = (ok, what) => { if (!ok) problems.push(what); };
const eq = (actual, want, what) => check(actual === want, `${what}: got ${actual}, want ${want}`);
const hex = (u8) => Buffer.from(u8.buffer, u8.byteOffset, u8.byteLength).toString("hex");
const text = (u8) => new TextDecoder().decode(u8);
const mapObj = (m) => JSON.stringify(Object.fromEntries([...m.entries()].sort()));
const objStr = (o) => JSON.stringify(Object.fromEntries(Object.entries(o).sort()));

const decompressHandlers = {
  zstd: (buf, size) => decompress(buf, new Uint8Array(Number(size))),
};

function checkSchemas(byId, where) {
  eq(byId.size, expected.schemas.length, `${where}: schema count`);
  for (const s of expected.schemas) {
    const got = byId.get(s.id);
    if (!got) { problems.push(`${where}: schema ${s.id} missing`); continue; }
    eq(got.name, s.name, `${where}: schema ${s.id} name`);
    eq(got.encoding, s.encoding, `${where}: schema ${s.id} encoding`);
    eq(text(got.data), s.data, `${where}: schema ${s.id} data`);
  }
}

function checkChannels(byId, where) {
  eq(byId.size, expected.channels.length, `${where}: channel count`);
  for (const c of expected.channels) {
    const got = byId.get(c.id);
    if (!got) { problems.push(`${where}: channel ${c.id} missing`); continue; }
    eq(got.topic, c.topic, `${where}: channel ${c.id} topic`);
    eq(got.schemaId, c.schemaId, `${where}: channel ${c.id} schemaId`);
    eq(got.messageEncoding, c.messageEncoding, `${where}: channel ${c.id} messageEncoding`);
    eq(mapObj(got.metadata), objStr(c.metadata), `${where}: channel ${c.id} metadata`);
  }
}

function checkMessages(got, want, where) {
  eq(got.length, want.length, `${where}: message count`);
  const n = Math.min(got.length, want.length);
  let bad = 0;
  for (let i = 0; i < n && bad < 5; ++i) {
    const g = got[i], w = want[i];
    const same = g.channelId === w.channelId && g.sequence === w.sequence &&
      g.logTime === BigInt(w.logTime) && g.publishTime === BigInt(w.publishTime) && hex(g.data) === w.data;
    if (!same) {
      ++bad;
      problems.push(`${where}: message ${i} differs: got channel ${g.channelId} seq ${g.sequence} ` +
        `log ${g.logTime} data ${hex(g.data)}, want ${JSON.stringify(w)}`);
    }
  }
}

function checkMetadata(got, where) {
  eq(got.length, expected.metadata.length, `${where}: metadata count`);
  expected.metadata.forEach((m, i) => {
    if (!got[i]) return;
    eq(got[i].name, m.name, `${where}: metadata ${i} name`);
    eq(mapObj(got[i].metadata), objStr(m.metadata), `${where}: metadata ${i} content`);
  });
}

function checkAttachments(got, where) {
  eq(got.length, expected.attachments.length, `${where}: attachment count`);
  expected.attachments.forEach((a, i) => {
    if (!got[i]) return;
    eq(got[i].name, a.name, `${where}: attachment ${i} name`);
    eq(got[i].mediaType, a.mediaType, `${where}: attachment ${i} mediaType`);
    eq(got[i].logTime, BigInt(a.logTime), `${where}: attachment ${i} logTime`);
    eq(got[i].createTime, BigInt(a.createTime), `${where}: attachment ${i} createTime`);
    eq(hex(got[i].data), a.data, `${where}: attachment ${i} data`);
  });
}

const perChannel = new Map();
for (const m of expected.messages) perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);

// ---- Indexed reader: footer, summary (CRC-checked), chunk + message indexes.
{
  const where = "McapIndexedReader";
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const r = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  eq(r.header.profile, expected.profile, `${where}: profile`);
  eq(r.header.library, expected.library, `${where}: library`);
  checkSchemas(r.schemasById, where);
  checkChannels(r.channelsById, where);
  eq(r.chunkIndexes.length, expected.chunkCount, `${where}: chunk index count`);
  for (const ci of r.chunkIndexes) {
    eq(ci.compression, expected.compression, `${where}: chunk at ${ci.chunkStartOffset} compression`);
  }
  check(r.footer.summaryCrc !== 0, `${where}: footer has no summary CRC`);
  for (const op of [0x03, 0x04, 0x0b, 0x0d]) {
    if (op === 0x03 && expected.schemas.length === 0) continue;
    if (op === 0x04 && expected.channels.length === 0) continue;
    if (op === 0x0d && expected.metadata.length === 0) continue;
    check(r.summaryOffsetsByOpcode.has(op), `${where}: no summary offset for opcode ${op}`);
  }
  if (expected.chunkCount > 0) check(r.summaryOffsetsByOpcode.has(0x08), `${where}: no chunk index summary offset`);

  const st = r.statistics;
  check(st !== undefined, `${where}: no statistics`);
  if (st) {
    const msgs = expected.messages;
    eq(st.messageCount, BigInt(msgs.length), `${where}: statistics messageCount`);
    eq(st.schemaCount, expected.schemas.length, `${where}: statistics schemaCount`);
    eq(st.channelCount, expected.channels.length, `${where}: statistics channelCount`);
    eq(st.metadataCount, expected.metadata.length, `${where}: statistics metadataCount`);
    eq(st.attachmentCount, expected.attachments.length, `${where}: statistics attachmentCount`);
    eq(st.chunkCount, expected.chunkCount, `${where}: statistics chunkCount`);
    if (msgs.length > 0) {
      eq(st.messageStartTime, BigInt(msgs[0].logTime), `${where}: statistics messageStartTime`);
      eq(st.messageEndTime, BigInt(msgs[msgs.length - 1].logTime), `${where}: statistics messageEndTime`);
    }
    for (const [ch, n] of perChannel) eq(st.channelMessageCounts.get(ch), n, `${where}: statistics count of channel ${ch}`);
  }

  // Data section CRC (the reader exposes it but does not check it).
  check(r.dataSectionCrc !== undefined, `${where}: DataEnd has no data section CRC`);
  if (r.dataSectionCrc !== undefined) {
    eq(crc32(bytes.subarray(0, Number(r.dataEndOffset))), r.dataSectionCrc, `${where}: data section CRC`);
  }

  const all = [];
  for await (const m of r.readMessages({ validateCrcs: true })) all.push(m);
  checkMessages(all, expected.messages, `${where}.readMessages`);
  const reversed = [];
  for await (const m of r.readMessages({ reverse: true })) reversed.push(m);
  checkMessages(reversed, [...expected.messages].reverse(), `${where}.readMessages(reverse)`);
  // Per-topic reads go through the message indexes of each chunk.
  for (const c of expected.channels) {
    const got = [];
    for await (const m of r.readMessages({ topics: [c.topic] })) got.push(m);
    checkMessages(got, expected.messages.filter((m) => m.channelId === c.id), `${where}.readMessages(${c.topic})`);
  }
  // A time window in the middle of the file.
  if (expected.messages.length > 10) {
    const lo = BigInt(expected.messages[3].logTime), hi = BigInt(expected.messages[expected.messages.length - 4].logTime);
    const got = [];
    for await (const m of r.readMessages({ startTime: lo, endTime: hi })) got.push(m);
    checkMessages(got, expected.messages.slice(3, expected.messages.length - 3), `${where}.readMessages(window)`);
  }
  const meta = [];
  for await (const m of r.readMetadata()) meta.push(m);
  checkMetadata(meta, where);
  const att = [];
  for await (const a of r.readAttachments({ validateCrcs: true })) att.push(a);
  checkAttachments(att, where);
}

// ---- Stream reader: every record of the file in order.
{
  const where = "McapStreamReader";
  const r = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  r.append(bytes);
  const counts = {};
  const schemas = new Map(), channels = new Map(), messages = [], metadata = [], attachments = [];
  for (let rec; (rec = r.nextRecord()); ) {
    counts[rec.type] = (counts[rec.type] ?? 0) + 1;
    if (rec.type === "Header") {
      eq(rec.profile, expected.profile, `${where}: profile`);
      eq(rec.library, expected.library, `${where}: library`);
    } else if (rec.type === "Schema") schemas.set(rec.id, rec);
    else if (rec.type === "Channel") channels.set(rec.id, rec);
    else if (rec.type === "Message") messages.push(rec);
    else if (rec.type === "Metadata") metadata.push(rec);
    else if (rec.type === "Attachment") attachments.push(rec);
  }
  check(r.done(), `${where}: did not reach the footer (${r.bytesRemaining()} bytes unparsed)`);
  checkSchemas(schemas, where);
  checkChannels(channels, where);
  checkMessages(messages, expected.messages, where);
  checkMetadata(metadata, where);
  checkAttachments(attachments, where);
  eq(counts.Header, 1, `${where}: Header records`);
  eq(counts.DataEnd, 1, `${where}: DataEnd records`);
  eq(counts.Footer, 1, `${where}: Footer records`);
  eq(counts.Statistics, 1, `${where}: Statistics records`);
  eq(counts.ChunkIndex ?? 0, expected.chunkCount, `${where}: ChunkIndex records`);
  // Schemas and channels appear once in the data section and once in the summary.
  eq(counts.Schema ?? 0, 2 * expected.schemas.length, `${where}: Schema records (data + summary)`);
  eq(counts.Channel ?? 0, 2 * expected.channels.length, `${where}: Channel records (data + summary)`);
  eq(counts.MetadataIndex ?? 0, expected.metadata.length, `${where}: MetadataIndex records`);
}

if (problems.length > 0) {
  for (const p of problems) console.error(`MISMATCH ${file}: ${p}`);
  process.exit(1);
}
console.log(`OK ${file}: ${expected.messages.length} messages, ${expected.channels.length} channels, ` +
  `${expected.schemas.length} schemas, ${expected.chunkCount} chunks (${expected.compression || "none"})`);
