// MCAP conformance against the MCAP project's own TypeScript library.
//
//   node conformance.mjs check FILE...      validate files Tendril wrote
//   node conformance.mjs scene FILE         validate only the /tendril/scene
//                                           SceneUpdates (indexed reader)
//                                           and print, per message with a
//                                           partial mesh, its sequence,
//                                           triangle count and bytes
//   node conformance.mjs write DIR          write reference files with
//                                           @mcap/core and the expected
//                                           reading of each (DIR/NAME.txt)
//
// check: every chunk CRC (McapStreamReader), the summary CRC
// (McapIndexedReader), the data section CRC (computed here), Statistics
// equal to what is read, and every message decodes with its channel's
// ros2msg schema (rosmsg2-serialization) and re-encodes to the same bytes
// (or, where Fast CDR left padding bytes unset, to bytes of the same length
// that decode to the same value);
// a JSON message validates (ajv) against its channel's jsonschema and, for
// foxglove.SceneUpdate, against the schema Foxglove publishes
// (@foxglove/schemas).
// Exit 0 on success, 1 with a message naming file and problem.

import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parse as parseMsg } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import foxgloveSchemas from "@foxglove/schemas/jsonschema.js";
import Ajv from "ajv";
import { isDeepStrictEqual } from "node:util";
import lz4js from "lz4js";
import { open, readFile, writeFile } from "node:fs/promises";

function fail(msg) {
  console.error(`conformance: ${msg}`);
  process.exit(1);
}

// A JSON message (the 3D view): a jsonschema schema, the message parses, and
// a foxglove.SceneUpdate has the shape Foxglove's SceneUpdate definition
// gives (entities with every primitive list; line strips with points;
// triangle lists whose indices name points and whose colours, if any, are
// one per point).
const ajv = new Ajv({ strict: false, allErrors: true });
const publishedSceneUpdate = ajv.compile(foxgloveSchemas.SceneUpdate);
const fileSchemas = new Map();  // compiled, by schema text
function validateWith(validate, m, where, what) {
  if (!validate(m)) {
    fail(`${where}: does not validate against ${what}: ` +
         JSON.stringify(validate.errors.slice(0, 3)));
  }
}

function checkJson(path, channel, schema, rec) {
  const where = `${path}: ${channel.topic} message ${rec.sequence}`;
  if (!schema || schema.encoding !== "jsonschema") fail(`${where}: no jsonschema schema`);
  const text = new TextDecoder().decode(schema.data);
  if (!fileSchemas.has(text)) fileSchemas.set(text, ajv.compile(JSON.parse(text)));
  let m;
  try {
    m = JSON.parse(new TextDecoder().decode(rec.data));
  } catch (e) {
    fail(`${where}: not JSON: ${e}`);
  }
  validateWith(fileSchemas.get(text), m, where, "the file's jsonschema");
  if (schema.name !== "foxglove.SceneUpdate") return;
  validateWith(publishedSceneUpdate, m, where, "Foxglove's published foxglove.SceneUpdate");
  if (!Array.isArray(m.deletions) || !Array.isArray(m.entities)) fail(`${where}: no deletions/entities`);
  for (const e of m.entities) {
    if (typeof e.id !== "string" || typeof e.frame_id !== "string") fail(`${where}: entity without id/frame_id`);
    if (typeof e.timestamp?.sec !== "number" || typeof e.timestamp?.nsec !== "number") fail(`${where}: entity ${e.id}: bad timestamp`);
    for (const k of ["arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"]) {
      if (!Array.isArray(e[k])) fail(`${where}: entity ${e.id} has no ${k} list`);
    }
    for (const l of e.lines) {
      if (l.points.length < 2 || !(l.thickness > 0)) fail(`${where}: entity ${e.id}: a line without points or thickness`);
    }
    for (const t of e.triangles) {
      if (t.indices.length % 3 !== 0 || t.indices.some((i) => i < 0 || i >= t.points.length)) {
        fail(`${where}: entity ${e.id}: triangle indices do not name points`);
      }
      if (t.colors.length !== 0 && t.colors.length !== t.points.length) fail(`${where}: entity ${e.id}: colours per point`);
    }
  }
}

async function check(path, handlers) {
  const bytes = new Uint8Array(await readFile(path));
  // 1. Stream every record, validating chunk CRCs.
  const stream = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map();
  const channels = new Map();
  const counts = new Map();
  let messages = 0;
  let start, end;
  let chunks = 0;
  let metadata = 0;
  let statistics;
  let inSummary = false;
  let paddingDiffers = 0;  // Messages equal to their re-encoding but for padding.
  let rec;
  const decoders = new Map();
  while ((rec = stream.nextRecord())) {
    switch (rec.type) {
      case "Schema": schemas.set(rec.id, rec); break;
      case "Channel": channels.set(rec.id, rec); break;
      case "Metadata": metadata++; break;
      case "DataEnd": inSummary = true; break;
      case "Statistics": statistics = rec; break;
      case "ChunkIndex": chunks++; break;
      case "Message": {
        if (inSummary) fail(`${path}: message in the summary`);
        messages++;
        counts.set(rec.channelId, (counts.get(rec.channelId) ?? 0n) + 1n);
        if (start === undefined || rec.logTime < start) start = rec.logTime;
        if (end === undefined || rec.logTime > end) end = rec.logTime;
        const channel = channels.get(rec.channelId);
        if (!channel) fail(`${path}: message on unknown channel ${rec.channelId}`);
        if (channel.messageEncoding === "json") {
          checkJson(path, channel, schemas.get(channel.schemaId), rec);
          break;
        }
        if (channel.messageEncoding !== "cdr") fail(`${path}: ${channel.topic} is not cdr`);
        let codec = decoders.get(rec.channelId);
        if (!codec) {
          const schema = schemas.get(channel.schemaId);
          if (!schema || schema.encoding !== "ros2msg") {
            fail(`${path}: ${channel.topic} has no ros2msg schema`);
          }
          const defs = parseMsg(new TextDecoder().decode(schema.data), { ros2: true });
          codec = { reader: new MessageReader(defs), writer: new MessageWriter(defs), name: schema.name };
          decoders.set(rec.channelId, codec);
        }
        let decoded, again;
        try {
          decoded = codec.reader.readMessage(rec.data);
          again = codec.writer.writeMessage(decoded);
        } catch (e) {
          fail(`${path}: ${channel.topic} message ${rec.sequence} does not decode as ${codec.name}: ${e}`);
        }
        // Re-encoding may differ only by trailing alignment padding, or in
        // padding between fields: Fast CDR leaves those bytes as they were
        // in its buffer, the JS writer zeroes them. Then the re-encoded
        // bytes must decode to the same value and be as long.
        const sameLength = again.length <= rec.data.length &&
          rec.data.subarray(again.length).every((b) => b === 0) &&
          rec.data.length - again.length < 8;
        const sameBytes = sameLength && again.every((b, i) => b === rec.data[i]);
        if (!sameBytes) {
          let sameValue = false;
          try {
            sameValue = sameLength && isDeepStrictEqual(codec.reader.readMessage(again), decoded);
          } catch (e) {
            sameValue = false;
          }
          if (!sameValue) {
            fail(`${path}: ${channel.topic} message ${rec.sequence} (${codec.name}) re-encodes ` +
                 `to ${again.length} bytes of another value, recorded ${rec.data.length}`);
          }
          paddingDiffers++;
        }
        break;
      }
      default: break;
    }
  }
  if (!stream.done()) fail(`${path}: stream reader did not reach the end`);
  // 2. The indexed reader: footer, summary CRC, chunk indexes.
  const handle = await open(path, "r");
  let indexed;
  try {
    indexed = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle), decompressHandlers: handlers });
    let viaIndex = 0;
    for await (const m of indexed.readMessages()) viaIndex += m ? 1 : 0;
    // Messages outside chunks cannot be indexed (specification).
    if (chunks > 0 && viaIndex !== messages) fail(`${path}: indexed reader gives ${viaIndex} messages, stream ${messages}`);
  } catch (e) {
    fail(`${path}: McapIndexedReader: ${e.message ?? e}`);
  } finally {
    await handle.close();
  }
  // 3. Data section CRC: every byte before the Data End record.
  const dataEnd = Number(indexed.footer.summaryStart) - 13;
  if (bytes[dataEnd] !== 0x0f) fail(`${path}: no Data End record before the summary`);
  const dataCrc = new DataView(bytes.buffer).getUint32(dataEnd + 9, true);
  if (dataCrc === 0) fail(`${path}: data section CRC not written`);
  if (crc32(bytes.subarray(0, dataEnd)) !== dataCrc) fail(`${path}: data section CRC mismatch`);
  if (indexed.footer.summaryCrc === 0) fail(`${path}: summary CRC not written`);
  // 4. Statistics equal what was read.
  if (!statistics) fail(`${path}: no Statistics record`);
  const expect = (what, got, want) => {
    if (got !== want) fail(`${path}: Statistics ${what} = ${got}, read ${want}`);
  };
  expect("messageCount", statistics.messageCount, BigInt(messages));
  expect("schemaCount", statistics.schemaCount, schemas.size);
  expect("channelCount", statistics.channelCount, channels.size);
  expect("chunkCount", statistics.chunkCount, chunks);
  expect("metadataCount", statistics.metadataCount, metadata);
  expect("messageStartTime", statistics.messageStartTime, start ?? 0n);
  expect("messageEndTime", statistics.messageEndTime, end ?? 0n);
  for (const [id] of channels) {
    expect(`channelMessageCounts[${id}]`, statistics.channelMessageCounts.get(id) ?? 0n,
           counts.get(id) ?? 0n);
  }
  if (indexed.chunkIndexes.length !== chunks) fail(`${path}: chunk index count mismatch`);
  console.log(`conformance: ${path}: ok (${messages} messages, ${chunks} chunks, ` +
              `${channels.size} channels, all CRCs valid, all messages decode` +
              (paddingDiffers ? `; ${paddingDiffers} differ from their re-encoding in padding only` : "") + ")");
}

class MemoryWritable {
  constructor() { this.parts = []; this.size = 0n; }
  position() { return this.size; }
  async write(buffer) { this.parts.push(Buffer.from(buffer)); this.size += BigInt(buffer.byteLength); }
  bytes() { return Buffer.concat(this.parts); }
}

const STRING_SCHEMA = "string data\n";
const POINT_SCHEMA = "float64 x\nfloat64 y\nfloat64 z\n";

// Deterministic messages: 60 strings and 25 points with repeating and
// decreasing log times, and the expected reading in log-time order.
function referenceMessages() {
  const out = [];
  const strWriter = new MessageWriter(parseMsg(STRING_SCHEMA, { ros2: true }));
  const ptWriter = new MessageWriter(parseMsg(POINT_SCHEMA, { ros2: true }));
  for (let i = 0; i < 85; i++) {
    const isPoint = i % 7 === 3 || i >= 60 && i % 2 === 0;
    const logTime = BigInt(2_000_000_000 + 1000 * i - (i % 9 === 8 ? 4000 : 0) - (i % 4 === 3 ? 1000 : 0));
    const data = isPoint
      ? ptWriter.writeMessage({ x: i * 0.5, y: -i, z: 1 / (i + 1) })
      : strWriter.writeMessage({ data: `message ${i} `.repeat(1 + (i % 13)) });
    out.push({ topic: isPoint ? "/tendril/point" : "/tendril/text", sequence: i, logTime,
               publishTime: logTime - 5n, data });
  }
  return out;
}

async function writeReference(dir) {
  await zstd.isLoaded;
  const variants = [
    { name: "js_zstd", useChunks: true,
      compress: (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }) },
    { name: "js_lz4", useChunks: true,
      compress: (d) => ({ compression: "lz4", compressedData: new Uint8Array(lz4js.compress(d)) }) },
    { name: "js_none", useChunks: true, compress: undefined },
    { name: "js_unchunked", useChunks: false, compress: undefined },
  ];
  const msgs = referenceMessages();
  for (const v of variants) {
    const writable = new MemoryWritable();
    const writer = new McapWriter({ writable, useChunks: v.useChunks, chunkSize: 600,
                                    compressChunk: v.compress });
    await writer.start({ profile: "ros2", library: "@mcap/core reference" });
    const s1 = await writer.registerSchema({ name: "std_msgs/msg/String", encoding: "ros2msg",
      data: new TextEncoder().encode(STRING_SCHEMA) });
    const s2 = await writer.registerSchema({ name: "geometry_msgs/msg/Point", encoding: "ros2msg",
      data: new TextEncoder().encode(POINT_SCHEMA) });
    const ids = {
      "/tendril/text": await writer.registerChannel({ schemaId: s1, topic: "/tendril/text",
        messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", ""]]) }),
      "/tendril/point": await writer.registerChannel({ schemaId: s2, topic: "/tendril/point",
        messageEncoding: "cdr", metadata: new Map() }),
    };
    for (const m of msgs) {
      await writer.addMessage({ channelId: ids[m.topic], sequence: m.sequence, logTime: m.logTime,
                                publishTime: m.publishTime, data: m.data });
    }
    await writer.addMetadata({ name: "reference", metadata: new Map([["writer", v.name]]) });
    await writer.end();
    await writeFile(`${dir}/${v.name}.mcap`, writable.bytes());
    // The expected reading: log-time order, ties in file order.
    const sorted = msgs.map((m, i) => ({ ...m, i })).sort((a, b) =>
      a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : a.i - b.i);
    const lines = sorted.map((m) =>
      `${m.topic} ${m.sequence} ${m.logTime} ${m.publishTime} ${m.data.length} ${crc32(m.data)}`);
    await writeFile(`${dir}/${v.name}.txt`, lines.join("\n") + "\n");
  }
  console.log(`conformance: wrote ${variants.length} reference files to ${dir}`);
}

// The 3D view of a large recording without decoding its images: the
// SceneUpdates through the indexed reader (the summary's chunk indexes),
// each validated as `check` does; a line "mesh SEQUENCE TRIANGLES" per
// message that draws the partial mesh (and the message's JSON bytes).
async function checkScene(path, handlers) {
  const handle = await open(path, "r");
  const indexed = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle), decompressHandlers: handlers });
  let n = 0;
  for await (const rec of indexed.readMessages({ topics: ["/tendril/scene"] })) {
    const channel = indexed.channelsById.get(rec.channelId);
    checkJson(path, channel, indexed.schemasById.get(channel.schemaId), rec);
    n++;
    const m = JSON.parse(new TextDecoder().decode(rec.data));
    for (const e of m.entities) {
      if (e.id !== "partial_mesh") continue;
      const triangles = e.triangles.reduce((sum, t) => sum + t.indices.length / 3, 0);
      console.log(`mesh ${rec.sequence} ${triangles} ${rec.data.length}`);
    }
  }
  await handle.close();
  if (n === 0) fail(`${path}: no message on /tendril/scene`);
  console.log(`conformance: ${path}: ${n} SceneUpdates on /tendril/scene validate`);
}

const [mode, ...args] = process.argv.slice(2);
if (mode === "check") {
  const handlers = await loadDecompressHandlers();
  for (const f of args) await check(f, handlers);
} else if (mode === "scene" && args.length === 1) {
  await checkScene(args[0], await loadDecompressHandlers());
} else if (mode === "write" && args.length === 1) {
  await writeReference(args[0]);
} else {
  fail("usage: conformance.mjs check FILE... | scene FILE | write DIR");
}
