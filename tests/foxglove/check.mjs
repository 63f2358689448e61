// Reads acroboter's MCAP logs with the libraries Foxglove itself uses:
// @mcap/core (indexed and streamed readers), @mcap/support (its zstd
// decompressor), @foxglove/rosmsg's parse(text, {ros2: true}) on each
// channel's ros2msg schema and @foxglove/rosmsg2-serialization's
// MessageReader on every message.
//
// Usage: node tests/foxglove/check.mjs FILE.mcap... > OUT.json
//
// For each file it writes (as one JSON object keyed by the file's path;
// for a file the indexed reader refuses, what the streamed reader read of
// it, see streamedOnly):
// each channel's type, schema encoding, message encoding, the message count
// of the indexed read, of the streamed read and of the summary's statistics,
// the first and last log time and header stamp (ns, as strings), the first
// message decoded; whether the indexed and the streamed read gave the same
// messages (topic, log time, sequence, bytes); the /tf tree (each child's
// parents, the roots) and every frame_id any message names; the metadata
// records in the file's order (name, keys and values). A schema that does not parse or a message that does not decode
// ends the run: one line on stderr naming the file, the topic and the
// cause, exit 1.

import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const decompressHandlers = await loadDecompressHandlers();
const textDecoder = new TextDecoder();

/** A decoded value as JSON: bigints as strings, NaN and infinities as null, typed arrays as arrays. */
function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "number") return Number.isFinite(v) ? v : null;
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = plain(x);
    return o;
  }
  return v;
}

/** Every frame_id in a decoded message (header.frame_id, child_frame_id; not a marker's texture's). */
function frameIds(v, out) {
  if (!v || typeof v !== "object" || ArrayBuffer.isView(v)) return;
  if (Array.isArray(v)) {
    for (const x of v) frameIds(x, out);
    return;
  }
  for (const [k, x] of Object.entries(v)) {
    // A marker's texture is an image, not a place: its header names no frame.
    if (k === "texture") continue;
    // An empty frame_id (a JointState's, a DiagnosticArray's) names no frame.
    if ((k === "frame_id" || k === "child_frame_id") && typeof x === "string") {
      if (x !== "") out.add(x);
    }
    else frameIds(x, out);
  }
}

function stampNs(msg) {
  const s = msg?.header?.stamp ?? msg?.stamp ?? msg?.clock;
  if (!s || typeof s.sec !== "number") return undefined;
  return BigInt(s.sec) * 1000000000n + BigInt(s.nanosec ?? s.nsec ?? 0);
}

function fail(file, what) {
  process.stderr.write(`check.mjs: ${file}: ${what}\n`);
  process.exit(1);
}

async function check(file) {
  const buf = await readFile(file);
  const readable = {
    size: async () => BigInt(buf.length),
    read: async (offset, length) => buf.subarray(Number(offset), Number(offset + length)),
  };
  let indexed;
  try {
    indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  } catch (e) {
    return streamedOnly(file, buf, e.message);
  }
  const readers = new Map();
  const reader = (channel) => {
    let r = readers.get(channel.id);
    if (!r) {
      const schema = indexed.schemasById.get(channel.schemaId);
      if (!schema) fail(file, `${channel.topic}: no schema ${channel.schemaId}`);
      if (schema.encoding !== "ros2msg") fail(file, `${channel.topic}: schema encoding ${schema.encoding}`);
      if (channel.messageEncoding !== "cdr") fail(file, `${channel.topic}: message encoding ${channel.messageEncoding}`);
      try {
        r = new MessageReader(parse(textDecoder.decode(schema.data), { ros2: true }));
      } catch (e) {
        fail(file, `${channel.topic} (${schema.name}): the schema does not parse: ${e.message}`);
      }
      readers.set(channel.id, r);
    }
    return r;
  };
  const channels = {};
  for (const c of indexed.channelsById.values()) {
    const schema = indexed.schemasById.get(c.schemaId);
    channels[c.topic] = {
      type: schema?.name ?? "",
      schema_encoding: schema?.encoding ?? "",
      message_encoding: c.messageEncoding,
      indexed_count: 0,
      streamed_count: 0,
      statistics_count: Number(indexed.statistics?.channelMessageCounts.get(c.id) ?? -1),
      first_log_ns: null,
      last_log_ns: null,
      first_stamp_ns: null,
      last_stamp_ns: null,
      max_stamp_gap_ns: "0",
      first: null,
    };
  }
  const framesUsed = new Set();
  const parents = {};
  const indexedList = [];
  for await (const m of indexed.readMessages()) {
    const c = indexed.channelsById.get(m.channelId);
    const ch = channels[c.topic];
    let msg;
    try {
      msg = reader(c).readMessage(m.data);
    } catch (e) {
      fail(file, `${c.topic} message ${ch.indexed_count} (log time ${m.logTime}): ${e.message}`);
    }
    ch.indexed_count += 1;
    if (ch.first_log_ns === null) {
      ch.first_log_ns = m.logTime.toString();
      ch.first = plain(msg);
    }
    ch.last_log_ns = m.logTime.toString();
    const st = stampNs(msg);
    if (st !== undefined) {
      if (ch.first_stamp_ns === null) ch.first_stamp_ns = st.toString();
      ch.last_stamp_ns = st.toString();
      const gap = st > m.logTime ? st - m.logTime : m.logTime - st;
      if (gap > BigInt(ch.max_stamp_gap_ns)) ch.max_stamp_gap_ns = gap.toString();
    }
    frameIds(msg, framesUsed);
    if (c.topic === "/tf" || c.topic === "/tf_static") {
      for (const t of msg.transforms) {
        (parents[t.child_frame_id] ??= new Set()).add(t.header.frame_id);
      }
    }
    indexedList.push([c.topic, m.logTime, m.sequence, m.data]);
  }
  // The same file streamed record by record, as Foxglove reads a file it cannot index.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(buf);
  const streamChannels = new Map();
  const streamedList = [];
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Channel") streamChannels.set(rec.id, rec);
    if (rec.type === "Message") {
      const c = streamChannels.get(rec.channelId);
      if (!c) fail(file, `streamed: a message on channel ${rec.channelId} before its Channel record`);
      channels[c.topic].streamed_count += 1;
      streamedList.push([c.topic, rec.logTime, rec.sequence, rec.data]);
    }
  }
  if (!stream.done()) fail(file, "streamed: the file ends before its footer and closing magic");
  const key = (a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : a[1] < b[1] ? -1 : a[1] > b[1] ? 1 : a[2] - b[2]);
  indexedList.sort(key);
  streamedList.sort(key);
  let agree = indexedList.length === streamedList.length;
  for (let i = 0; agree && i < indexedList.length; i++) {
    const [a, b] = [indexedList[i], streamedList[i]];
    agree = a[0] === b[0] && a[1] === b[1] && a[2] === b[2] && Buffer.compare(a[3], b[3]) === 0;
  }
  const frames = new Set(Object.keys(parents));
  for (const ps of Object.values(parents)) for (const p of ps) frames.add(p);
  const roots = [...frames].filter((f) => !(f in parents)).sort();
  const metadata = [];
  for await (const m of indexed.readMetadata()) {
    metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });
  }
  return {
    profile: indexed.header.profile,
    message_count: Number(indexed.statistics?.messageCount ?? -1),
    indexed_messages: indexedList.length,
    streamed_messages: streamedList.length,
    indexed_and_streamed_agree: agree,
    channels,
    tf: {
      parents: Object.fromEntries(Object.entries(parents).map(([k, v]) => [k, [...v].sort()])),
      roots,
      frames: [...frames].sort(),
    },
    frames_used: [...framesUsed].sort(),
    metadata,
  };
}

/**
 * A file the indexed reader refuses (one cut short: no summary, no footer):
 * what the streamed reader, as Foxglove reads a file it cannot index, gets
 * of it up to its break, every message decoded with its channel's schema.
 */
function streamedOnly(file, buf, why) {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(buf);
  const schemas = new Map();
  const channels = new Map();
  const readers = new Map();
  const counts = {};
  let messages = 0;
  let broke = null;
  try {
    for (let rec; (rec = stream.nextRecord()); ) {
      if (rec.type === "Schema") schemas.set(rec.id, rec);
      if (rec.type === "Channel") channels.set(rec.id, rec);
      if (rec.type !== "Message") continue;
      const c = channels.get(rec.channelId);
      let r = readers.get(c.id);
      if (!r) {
        const schema = schemas.get(c.schemaId);
        r = new MessageReader(parse(textDecoder.decode(schema.data), { ros2: true }));
        readers.set(c.id, r);
      }
      r.readMessage(rec.data);
      counts[c.topic] = (counts[c.topic] ?? 0) + 1;
      messages += 1;
    }
  } catch (e) {
    broke = e.message;
  }
  return {
    indexed_error: why,
    streamed_done: stream.done(),
    streamed_error: broke,
    streamed_messages: messages,
    streamed_counts: counts,
  };
}

const files = process.argv.slice(2);
if (files.length === 0) fail("check.mjs", "usage: node tests/foxglove/check.mjs FILE.mcap...");
const out = {};
for (const f of files) out[f] = await check(f);
process.stdout.write(JSON.stringify(out));
