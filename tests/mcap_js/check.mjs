// Reads an affordflow-written MCAP file with the reference TypeScript reader (@mcap/core), both
// indexed (summary, chunk indexes, message indexes) and streamed (every record, CRCs), and checks
// it against what the recording should hold.
// Usage: node check.mjs FILE.mcap EXPECTED.json
//   EXPECTED.json: {"profile": "ros2", "channels": {"/topic": {"schema": "pkg/msg/T",
//                   "messages": N}}, "attachment": {"name": "graph.resolved.yaml", "file": PATH},
//                   "metadata": {"name": "affordflow", "keys": ["command_line", ...]}}
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";

const require = createRequire(import.meta.url);
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");
await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

const [file, expectedFile] = process.argv.slice(2);
const expected = JSON.parse(await readFile(expectedFile, "utf8"));
let failures = 0;
function check(name, ok, detail = "") {
  if (ok) {
    console.log(`ok: ${name}`);
  } else {
    failures++;
    console.log(`FAIL: ${name} ${detail}`);
  }
}

// --- indexed ---
const handle = await open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buf = Buffer.alloc(Number(size));
    await handle.read(buf, 0, Number(size), Number(offset));
    return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
  },
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
check("profile", reader.header.profile === expected.profile, reader.header.profile);
const topics = new Map();
for (const ch of reader.channelsById.values()) topics.set(ch.topic, ch);
check(
  "channel topics",
  JSON.stringify([...topics.keys()].sort()) === JSON.stringify(Object.keys(expected.channels).sort()),
  JSON.stringify([...topics.keys()]),
);
const counts = new Map();
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  counts.set(topic, (counts.get(topic) ?? 0) + 1);
}
for (const [topic, want] of Object.entries(expected.channels)) {
  const ch = topics.get(topic);
  if (!ch) {
    check(`channel ${topic}`, false, "missing");
    continue;
  }
  const schema = reader.schemasById.get(ch.schemaId);
  check(`${topic}: schema name`, schema?.name === want.schema, schema?.name);
  check(`${topic}: schema encoding ros2msg`, schema?.encoding === "ros2msg", schema?.encoding);
  check(`${topic}: schema text`, new TextDecoder().decode(schema?.data).includes("std_msgs/Header header"));
  check(`${topic}: message encoding cdr`, ch.messageEncoding === "cdr", ch.messageEncoding);
  check(`${topic}: offered_qos_profiles`, ch.metadata.get("offered_qos_profiles")?.includes("reliability:"));
  check(`${topic}: messages read`, counts.get(topic) === want.messages, `${counts.get(topic)}`);
  check(
    `${topic}: statistics count`,
    reader.statistics?.channelMessageCounts.get(ch.id) === BigInt(want.messages),
    `${reader.statistics?.channelMessageCounts.get(ch.id)}`,
  );
}
const total = Object.values(expected.channels).reduce((a, c) => a + c.messages, 0);
check("statistics message count", reader.statistics?.messageCount === BigInt(total));
const attachments = [];
for await (const a of reader.readAttachments({ name: expected.attachment.name, validateCrcs: true }))
  attachments.push(a);
check("graph attachment present", attachments.length === 1, `${attachments.length}`);
if (attachments.length === 1) {
  const text = new TextDecoder().decode(attachments[0].data);
  const want = await readFile(expected.attachment.file, "utf8");
  check("graph attachment equals the resolved graph", text === want);
  check("graph attachment media type", attachments[0].mediaType === "application/yaml");
}
const metadata = [];
for await (const m of reader.readMetadata({ name: expected.metadata.name })) metadata.push(m);
check("metadata record present", metadata.length === 1, `${metadata.length}`);
if (metadata.length === 1)
  for (const key of expected.metadata.keys)
    check(`metadata ${key}`, (metadata[0].metadata.get(key) ?? "") !== "", metadata[0].metadata.get(key));
await handle.close();

// --- streamed: every record, chunk and data-section CRCs ---
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(new Uint8Array(await readFile(file)));
let messages = 0;
let footer = false;
let dataEnd = false;
try {
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Message") messages++;
    if (r.type === "Footer") footer = true;
    if (r.type === "DataEnd") dataEnd = true;
  }
  check("stream reader: every message", messages === total, `${messages}`);
  check("stream reader: data end and footer", dataEnd && footer && stream.done());
} catch (e) {
  check("stream reader", false, String(e));
}

console.log(failures === 0 ? "all checks passed" : `${failures} check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
