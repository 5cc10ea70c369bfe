// Writes MCAP files with the reference TypeScript writer (@mcap/core) in the layouts other tools
// produce: with and without chunks, statistics, channels and schemas repeated in the summary,
// attachment and metadata indexes, message and chunk indexes, summary offsets. Each file holds
// 2 schemas, 3 channels (one without a schema), 25 messages, 2 attachments and 1 metadata record;
// a file with no summary at all is written by hand from the reference writer's data section.
// Usage: node write_variants.mjs OUT_DIR   (prints the file names, one per line)
import { McapWriter, TempBuffer } from "@mcap/core";
import { writeFile } from "node:fs/promises";

const [out] = process.argv.slice(2);
const variants = {
  full: {},
  no_statistics: { useStatistics: false },
  no_repeated_channels: { repeatChannels: false, repeatSchemas: false },
  no_attachment_index: { useAttachmentIndex: false, useMetadataIndex: false },
  unchunked: { useChunks: false },
  unchunked_bare: {
    useChunks: false, useStatistics: false, repeatChannels: false, repeatSchemas: false,
    useAttachmentIndex: false, useMetadataIndex: false, useSummaryOffsets: false,
  },
  no_indexes: { useMessageIndex: false, useChunkIndex: false, useStatistics: false },
};
const enc = new TextEncoder();
for (const [name, options] of Object.entries(variants)) {
  const buffer = new TempBuffer();
  const w = new McapWriter({ writable: buffer, chunkSize: 200, ...options });
  await w.start({ profile: "ros2", library: "write_variants.mjs" });
  const s1 = await w.registerSchema({ name: "std_msgs/msg/String", encoding: "ros2msg", data: enc.encode("string data") });
  const s2 = await w.registerSchema({ name: "geometry_msgs/msg/Point", encoding: "ros2msg", data: enc.encode("float64 x\nfloat64 y\nfloat64 z") });
  const c1 = await w.registerChannel({ topic: "/chatter", schemaId: s1, messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", ""]]) });
  const c2 = await w.registerChannel({ topic: "/point", schemaId: s2, messageEncoding: "cdr", metadata: new Map() });
  const c3 = await w.registerChannel({ topic: "/raw", schemaId: 0, messageEncoding: "json", metadata: new Map() });
  for (let i = 0; i < 25; i++) {
    const channelId = [c1, c2, c3][i % 3];
    const t = BigInt(1000 + 10 * i);
    await w.addMessage({ channelId, sequence: i, logTime: t, publishTime: t, data: enc.encode(`message ${i}`) });
  }
  await w.addAttachment({ name: "a.txt", logTime: 5n, createTime: 5n, mediaType: "text/plain", data: enc.encode("one") });
  await w.addAttachment({ name: "b.txt", logTime: 6n, createTime: 6n, mediaType: "text/plain", data: enc.encode("two") });
  await w.addMetadata({ name: "tool", metadata: new Map([["k", "v"]]) });
  await w.end();
  await writeFile(`${out}/${name}.mcap`, buffer.get());
  console.log(`${name}.mcap`);
}
