// Reads an MCAP file with the official reader (@mcap/core) twice — streamed record by record,
// and through its summary and indexes — and decodes every message with the schema embedded in
// the file (@foxglove/omgidl-parser + omgidl-serialization: an independent CDR decoder).
// Prints what it read, one fact per line (for the C++ tests to parse):
//   header PROFILE LIBRARY | schema ID ENCODING NAME | channel ID TOPIC SCHEMA MESSAGE_ENCODING |
//   count TOPIC N (indexed) | streamed TOPIC N | decoded N | statistics MESSAGES CHANNELS CHUNKS |
//   value TOPIC PATH JSON (for each --field TOPIC:PATH, from the topic's first message)
// or with --json one JSON object of it all. Exits 1 (with the error) if a reader or the decoder
// refuses the file, 2 on usage.
//   node tests/mcap/check_mcap.mjs FILE.mcap [--json] [--field /topic:a.b.3 ...]
import { open } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const args = process.argv.slice(2);
const path = args.find((a, i) => !a.startsWith("--") && (i === 0 || args[i - 1] !== "--field"));
const asJson = args.includes("--json");
const fields = args.flatMap((a, i) => (a === "--field" && args[i + 1] ? [args[i + 1]] : []));
if (!path) {
  console.error("usage: node check_mcap.mjs FILE.mcap [--json] [--field TOPIC:PATH ...]");
  process.exit(2);
}

const json = (value) =>
  JSON.stringify(value, (_, v) =>
    typeof v === "bigint" ? Number(v) : v instanceof Map ? Object.fromEntries(v) : v instanceof Uint8Array || ArrayBuffer.isView(v) ? Array.from(v) : v);

try {
  const handle = await open(path, "r");
  const bytes = await handle.readFile();

  // 1. Streamed: every record, CRCs of chunks checked.
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
  const streamed = {};
  const streamedTopics = {};
  let header = null;
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Header") header = { profile: r.profile, library: r.library };
    if (r.type === "Channel") streamedTopics[r.id] = r.topic;
    if (r.type === "Message") streamed[streamedTopics[r.channelId]] = (streamed[streamedTopics[r.channelId]] ?? 0) + 1;
  }
  if (!stream.done()) throw new Error("the stream reader did not reach a valid end of file");

  // 2. Indexed: summary, statistics, chunk and message indexes.
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  const schemas = [...reader.schemasById.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding }));
  const channels = [...reader.channelsById.values()].map((c) => ({
    id: c.id,
    topic: c.topic,
    schema: reader.schemasById.get(c.schemaId)?.name ?? null,
    messageEncoding: c.messageEncoding,
    metadata: Object.fromEntries(c.metadata),
  }));

  // 3. Decode every message with its channel's embedded IDL.
  const decoders = new Map();
  for (const c of reader.channelsById.values()) {
    const schema = reader.schemasById.get(c.schemaId);
    if (!schema || schema.encoding !== "omgidl") continue;
    const text = new TextDecoder().decode(schema.data);
    decoders.set(c.id, new MessageReader(schema.name, parseIDL(text)));
  }
  const counts = {};
  const first = {};
  const logTimes = {};
  let decoded = 0;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(m.channelId).topic;
    counts[topic] = (counts[topic] ?? 0) + 1;
    (logTimes[topic] ??= []).push(Number(m.logTime));
    const decoder = decoders.get(m.channelId);
    if (!decoder) continue;
    const value = decoder.readMessage(m.data);
    ++decoded;
    if (!(topic in first)) first[topic] = value;
  }
  if (!asJson) {
    const out = [`header ${header.profile} ${header.library}`];
    for (const s of schemas) out.push(`schema ${s.id} ${s.encoding} ${s.name}`);
    for (const c of channels) out.push(`channel ${c.id} ${c.topic} ${c.schema} ${c.messageEncoding}`);
    for (const [t, n] of Object.entries(counts)) out.push(`count ${t} ${n}`);
    for (const [t, n] of Object.entries(streamed)) out.push(`streamed ${t} ${n}`);
    out.push(`decoded ${decoded}`);
    const st = reader.statistics;
    if (st) out.push(`statistics ${st.messageCount} ${st.channelCount} ${st.chunkCount}`);
    for (const f of fields) {
      const colon = f.lastIndexOf(":");
      const topic = f.slice(0, colon);
      let v = first[topic];
      for (const key of f.slice(colon + 1).split(".")) v = v?.[key];
      out.push(`value ${topic} ${f.slice(colon + 1)} ${json(v)}`);
    }
    console.log(out.join("\n"));
    process.exit(0);
  }
  console.log(
    json({
      header,
      statistics: reader.statistics,
      schemas,
      channels,
      counts,
      streamedCounts: streamed,
      decoded,
      first,
      logTimes,
    }),
  );
} catch (e) {
  console.error(`check_mcap: ${path}: ${e?.stack ?? e}`);
  process.exit(1);
}
