// sg's MCAP test, the half that no sg code touches: Foxglove's MCAP library
// (@mcap/core, its indexed and its stream reader, and its writer), its ROS 2
// message parser (@foxglove/rosmsg) and CDR reader/writer
// (@foxglove/rosmsg2-serialization), on the .msg files sg ships (idl/), read
// here at run time; zstd from @foxglove/wasm-zstd.
//
//   node mcap_check.mjs read IDL_DIR FILE.mcap
//     Reads FILE.mcap twice: with McapIndexedReader (footer, summary,
//     statistics, chunk indexes, then every message through the message
//     indexes, and a seek to the middle third of the time span), and with
//     McapStreamReader from its first byte to its last (every record,
//     counted by type). Every message is decoded twice with
//     rosmsg2-serialization: by the definitions in the file's own schema
//     text, and by those built here from the shipped .msg files; the two
//     must agree, and the two definitions too. Prints one JSON object: the
//     records, channels, statistics, counts, and the poses channel's frames
//     as decoded (t in ns as a decimal string, source, sequence number,
//     objects, removed), for the C++ side to compare with sg's reading.
//   node mcap_check.mjs write IDL_DIR POSE_LOG OUT.mcap
//     Writes POSE_LOG (sg-sim's JSON lines) as an MCAP file with @mcap/core's
//     McapWriter: profile ros2, one channel /sg/thesis_cell/poses of schema
//     sg_msgs/msg/PoseArray (ros2msg, the full text built here), each frame
//     a PoseArray serialized by rosmsg2-serialization (stamp = t, frame_id
//     "world", source "node_writer", sequence 1..n; log and publish time =
//     t), in zstd-compressed chunks of 4 KiB (uncompressed with a last
//     argument "plain"). Prints {"frames": n, ...}.
//
// Exit 0 on success; 1 with a message on stderr otherwise.
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { FileHandleReadable, FileHandleWritable } from "@mcap/nodejs";
import assert from "node:assert/strict";
import fs from "node:fs";
import { open } from "node:fs/promises";
import path from "node:path";

const SEPARATOR = "=".repeat(80);
const PRIMITIVES = new Set([
  "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
  "int64", "uint64", "string", "wstring",
]);

// Every .msg under IDL_DIR by "pkg/Name" (the package is the folder above msg/).
function loadMsgFiles(idlDir) {
  const found = new Map();
  const walk = (dir) => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(full);
      else if (entry.name.endsWith(".msg") && path.basename(dir) === "msg") {
        found.set(`${path.basename(path.dirname(dir))}/${entry.name.slice(0, -4)}`, fs.readFileSync(full, "utf8"));
      }
    }
  };
  walk(idlDir);
  return found;
}

// The full text of a type built from the .msg files: the root, then each
// type it uses (in the order met, once) after the separator lines.
function fullText(msgs, rootType) {
  const root = rootType.replace("/msg/", "/");
  if (!msgs.has(root)) throw new Error(`no .msg file for ${rootType}`);
  const order = [];
  const seen = new Set([root]);
  const visit = (type) => {
    for (const raw of msgs.get(type).split("\n")) {
      const line = raw.replace(/#.*/, "").trim();
      if (line === "" || /^\S+\s+\w+\s*=/.test(line)) continue;  // blank, comment, constant
      let dep = line.split(/\s+/)[0].replace(/\[.*$/, "").replace(/<=.*$/, "");
      if (PRIMITIVES.has(dep)) continue;
      if (!dep.includes("/")) dep = `${type.split("/")[0]}/${dep}`;
      if (seen.has(dep)) continue;
      if (!msgs.has(dep)) throw new Error(`${type} uses ${dep}: no .msg file for it`);
      seen.add(dep);
      order.push(dep);
      visit(dep);
    }
  };
  visit(root);
  let text = msgs.get(root);
  for (const dep of order) text += `\n${SEPARATOR}\nMSG: ${dep}\n${msgs.get(dep)}`;
  return text;
}

// Parsed definitions as a map by type name ("pkg/Name"), for comparing two
// texts whose types come in different orders.
function definitionsByName(text) {
  const out = new Map();
  for (const d of parse(text, { ros2: true })) out.set((d.name ?? "").replace("/msg/", "/"), d.definitions);
  return out;
}

function jsonOf(value) {
  return JSON.parse(
    JSON.stringify(value, (_key, v) => {
      if (typeof v === "bigint") return v.toString();
      if (ArrayBuffer.isView(v)) return Array.from(v, (x) => (typeof x === "bigint" ? x.toString() : x));
      return v;
    }),
  );
}

const decompressHandlers = {
  zstd: (buffer, decompressedSize) => zstd.decompress(buffer, Number(decompressedSize)),
};

async function read(idlDir, file) {
  await zstd.isLoaded;
  const msgs = loadMsgFiles(idlDir);
  const handle = await open(file, "r");
  const out = { records: {}, channels: [], messages: {}, chunk_indexes: 0 };
  try {
    // The indexed reader: footer, summary, indexes.
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
    out.header = reader.header;
    out.chunk_indexes = reader.chunkIndexes.length;
    out.statistics = jsonOf(reader.statistics);
    out.summary_offsets = [...reader.summaryOffsetsByOpcode.keys()].sort((a, b) => a - b);
    const readers = new Map();  // channel id -> {fromFile, fromShipped, topic, type}
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      assert.ok(schema, `channel ${channel.topic}: no schema ${channel.schemaId} in the summary`);
      assert.equal(schema.encoding, "ros2msg", `${channel.topic}: schema encoding`);
      assert.equal(channel.messageEncoding, "cdr", `${channel.topic}: message encoding`);
      const text = new TextDecoder().decode(schema.data);
      const shipped = fullText(msgs, schema.name);
      assert.deepEqual(definitionsByName(text), definitionsByName(shipped),
        `${schema.name}: the schema in the file and the shipped .msg files define different types`);
      readers.set(channel.id, {
        topic: channel.topic,
        type: schema.name,
        fromFile: new MessageReader(parse(text, { ros2: true })),
        fromShipped: new MessageReader(parse(shipped, { ros2: true })),
      });
      out.channels.push({
        id: channel.id, topic: channel.topic, schema: schema.name, message_encoding: channel.messageEncoding,
        metadata: Object.fromEntries(channel.metadata), schema_text_bytes: schema.data.length,
      });
    }
    let padded = 0;
    const decode = (message) => {
      const r = readers.get(message.channelId);
      const a = r.fromFile.readMessage(message.data);
      // Cyclone pads a serialized sample to a multiple of 4 and says how
      // many bytes it added in the encapsulation options (XCDR2's rule):
      // those, and only those, may follow the message.
      const trailing = message.data.length - r.fromFile.lastReadByteLength();
      const padding = message.data[3] & 3;
      assert.ok(trailing === 0 || trailing === padding,
        `${r.topic}: ${trailing} bytes after the message, the header says ${padding} of padding`);
      padded += trailing > 0 ? 1 : 0;
      const b = r.fromShipped.readMessage(message.data);
      assert.deepEqual(jsonOf(a), jsonOf(b), `${r.topic}: the two decodings differ`);
      return { topic: r.topic, type: r.type, value: a };
    };
    let indexed = 0;
    const poses = [];
    // The events, replayed onto the empty graph, must give sgd's last
    // snapshot; their numbers must run 1, 2, 3, ... however sgd's cycles
    // gathered the changes.
    const eventNumbers = [];
    const fromEvents = new Set();
    let lastSnapshot = null;
    const key = (t) => `${t.subject} ${t.relation} ${t.object}`;
    let first = null, last = null;
    for await (const message of reader.readMessages()) {
      const { topic, type, value } = decode(message);
      out.messages[topic] = (out.messages[topic] ?? 0) + 1;
      indexed += 1;
      if (first === null || message.logTime < first) first = message.logTime;
      if (last === null || message.logTime > last) last = message.logTime;
      // publish time = the header's stamp
      const stamp = BigInt(value.header.stamp.sec) * 1000000000n + BigInt(value.header.stamp.nanosec);
      if (stamp >= 0n) assert.equal(message.publishTime, stamp, `${topic}: publish time is not the stamp`);
      if (type === "sg_msgs/msg/SceneGraphEvent") {
        eventNumbers.push(Number(value.event_number));
        for (const t of value.removed) fromEvents.delete(key(t));
        for (const t of value.added) fromEvents.add(key(t));
      }
      if (type === "sg_msgs/msg/SceneGraph") {
        lastSnapshot = { event_number: Number(value.event_number), triplets: value.triplets.map(key).sort() };
      }
      if (type === "sg_msgs/msg/PoseArray") {
        poses.push({
          t: stamp.toString(), source: value.source, sequence_number: value.sequence_number.toString(),
          objects: value.objects.map((o) => ({
            id: o.id, type: o.type,
            p: [o.pose.position.x, o.pose.position.y, o.pose.position.z],
            q: [o.pose.orientation.x, o.pose.orientation.y, o.pose.orientation.z, o.pose.orientation.w],
            closed: o.closed,
          })),
          removed: value.removed,
        });
      }
    }
    out.indexed_messages = indexed;
    out.padded_messages = padded;
    out.poses = poses;
    out.events = { numbers: eventNumbers, graph: [...fromEvents].sort(), last_snapshot: lastSnapshot };
    // A seek: the middle third of the span, by the indexes, against the
    // messages of that span read from the start.
    if (first !== null) {
      const span = last - first;
      const from = first + span / 3n, to = first + (2n * span) / 3n;
      let seeked = 0;
      for await (const message of reader.readMessages({ startTime: from, endTime: to })) {
        assert.ok(message.logTime >= from && message.logTime <= to, "a seek gave a message outside its range");
        seeked += 1;
      }
      let inRange = 0;
      for await (const message of reader.readMessages()) if (message.logTime >= from && message.logTime <= to) inRange += 1;
      assert.equal(seeked, inRange, "a seek gave other messages than the span holds");
      out.seek = { from: from.toString(), to: to.toString(), messages: seeked };
    }
  } finally {
    await handle.close();
  }
  // The stream reader: every record from the first byte to the last.
  const stream = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  stream.append(fs.readFileSync(file));
  let streamed = 0;
  for (let record; (record = stream.nextRecord()); ) {
    out.records[record.type] = (out.records[record.type] ?? 0) + 1;
    if (record.type === "Message") streamed += 1;
  }
  assert.ok(stream.done(), "the stream reader did not reach the end (trailing magic)");
  out.stream_messages = streamed;
  process.stdout.write(JSON.stringify(out) + "\n");
}

function nanosecondsOfText(text) {
  const m = /^(-?)(\d+)(?:\.(\d+))?$/.exec(text);
  if (!m) throw new Error(`t '${text}' is not a plain decimal number`);
  const ns = BigInt(m[2]) * 1000000000n + BigInt(((m[3] ?? "") + "000000000").slice(0, 9));
  return m[1] === "-" ? -ns : ns;
}

async function write(idlDir, poseLog, outFile, plain = false) {
  await zstd.isLoaded;
  const text = fullText(loadMsgFiles(idlDir), "sg_msgs/msg/PoseArray");
  const encoder = new MessageWriter(parse(text, { ros2: true }));
  const handle = await open(outFile, "w");
  const writer = new McapWriter({
    writable: new FileHandleWritable(handle),
    chunkSize: 4096,
    compressChunk: plain ? undefined : (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  });
  await writer.start({ profile: "ros2", library: "@mcap/core (sg tests/mcap)" });
  const schemaId = await writer.registerSchema({
    name: "sg_msgs/msg/PoseArray", encoding: "ros2msg", data: new TextEncoder().encode(text),
  });
  const channelId = await writer.registerChannel({
    schemaId, topic: "/sg/thesis_cell/poses", messageEncoding: "cdr", metadata: new Map([["offered_qos_profiles", ""]]),
  });
  let sequence = 0;
  for (const line of fs.readFileSync(poseLog, "utf8").split("\n")) {
    if (line.trim() === "") continue;
    const frame = JSON.parse(line);
    const t = nanosecondsOfText(/"t"\s*:\s*(-?[0-9.]+)/.exec(line)[1]);
    let sec = t / 1000000000n, nanosec = t % 1000000000n;
    if (nanosec < 0n) { nanosec += 1000000000n; sec -= 1n; }
    sequence += 1;
    const data = encoder.writeMessage({
      header: { stamp: { sec: Number(sec), nanosec: Number(nanosec) }, frame_id: "world" },
      source: "node_writer",
      sequence_number: BigInt(sequence),
      objects: (frame.objects ?? []).map((o) => ({
        id: o.id, type: o.type,
        pose: { position: { x: o.p[0], y: o.p[1], z: o.p[2] }, orientation: { x: o.q[0], y: o.q[1], z: o.q[2], w: o.q[3] } },
        closed: o.closed === undefined ? -1 : o.closed ? 1 : 0,
      })),
      removed: frame.removed ?? [],
    });
    const time = t < 0n ? 0n : t;
    await writer.addMessage({ channelId, sequence, logTime: time, publishTime: time, data });
  }
  await writer.end();
  await handle.close();
  process.stdout.write(JSON.stringify({ frames: sequence, bytes: fs.statSync(outFile).size }) + "\n");
}

try {
  const [command, ...args] = process.argv.slice(2);
  if (command === "read" && args.length === 2) await read(args[0], args[1]);
  else if (command === "write" && args.length === 3) await write(args[0], args[1], args[2]);
  else if (command === "write" && args.length === 4 && args[3] === "plain") await write(args[0], args[1], args[2], true);
  else throw new Error("usage: mcap_check.mjs read IDL_DIR FILE.mcap | write IDL_DIR POSE_LOG OUT.mcap [plain]");
} catch (e) {
  process.stderr.write(`mcap_check.mjs: ${e.stack ?? e}\n`);
  process.exit(1);
}
