// sg's ROS 2 wire test, the half that no sg code touches: Foxglove's ROS 2
// message parser (@foxglove/rosmsg) and CDR reader/writer
// (@foxglove/rosmsg2-serialization) on the .msg files sg ships (idl/), read
// here at run time.
//
//   node ros2_wire.mjs decode IDL_DIR PKG/TYPE:FILE...
//     FILE: one sample's serialized payload as DDS carries it (4-byte
//     encapsulation header, then CDR) of type PKG/TYPE (sg_msgs/SceneGraph).
//     Prints one JSON line per FILE: the decoded message (uint64/int64 as
//     decimal strings), the bytes read and whether any were left over.
//     PKG/TYPE may be a service's half, PKG/Name_Request or PKG/Name_Response,
//     read from PKG/srv/Name.srv (the part before or after its '---' line,
//     as rosidl makes the two messages of a service).
//   node ros2_wire.mjs encode-message IDL_DIR PKG/TYPE JSON OUT_FILE
//     Serializes the message JSON (strings "123n" as 64-bit integers) of
//     type PKG/TYPE and writes the bytes (encapsulation header included).
//   node ros2_wire.mjs encode IDL_DIR POSE_LOG OUT_FILE SOURCE
//     POSE_LOG: sg-sim's JSON lines (t, objects[id, type, p, q, closed]).
//     Serializes each frame as an sg_msgs/PoseArray (stamp = t, frame_id
//     "world", source SOURCE, sequence numbers 1..n) and writes them to
//     OUT_FILE, each as a little-endian uint32 length and then the bytes
//     (encapsulation header included); prints {"frames": n}.
//
// Exit 0 on success; 1 with a message on stderr otherwise.
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import fs from "node:fs";
import path from "node:path";

const SEPARATOR = "=".repeat(80);

// Every .msg under IDL_DIR (idl/sg_msgs/msg/*.msg, idl/ros/*/msg/*.msg), by
// "pkg/Name" (the package is the folder above msg/).
function loadMsgFiles(idlDir) {
  const found = new Map();
  const walk = (dir) => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(full);
      else if (entry.name.endsWith(".msg") && path.basename(dir) === "msg") {
        const pkg = path.basename(path.dirname(dir));
        found.set(`${pkg}/${entry.name.slice(0, -4)}`, fs.readFileSync(full, "utf8"));
      } else if (entry.name.endsWith(".srv") && path.basename(dir) === "srv") {
        // A service is two messages, Name_Request and Name_Response.
        const pkg = path.basename(path.dirname(dir));
        const parts = fs.readFileSync(full, "utf8").split(/^---[ \t]*$/m);
        if (parts.length !== 2) throw new Error(`${full}: not one '---' line`);
        const name = entry.name.slice(0, -4);
        found.set(`${pkg}/${name}_Request`, parts[0]);
        found.set(`${pkg}/${name}_Response`, parts[1]);
      }
    }
  };
  walk(idlDir);
  return found;
}

const PRIMITIVES = new Set([
  "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
  "int64", "uint64", "string", "wstring",
]);

// The complex types a .msg text uses, fully qualified ("pkg/Name"; a bare
// name is of the message's own package, as rosidl resolves it).
function dependenciesOf(text, pkg) {
  const out = [];
  for (const raw of text.split("\n")) {
    const line = raw.replace(/#.*/, "").trim();
    if (line === "" || /^\S+\s+\w+\s*=/.test(line)) continue;  // blank, comment, constant
    let type = line.split(/\s+/)[0].replace(/\[.*$/, "").replace(/<=.*$/, "");
    if (PRIMITIVES.has(type)) continue;
    if (!type.includes("/")) type = `${pkg}/${type}`;
    out.push(type.replace("/msg/", "/"));
  }
  return out;
}

// The ROS 2 "full text" of a type, as rosbag2 and Foxglove carry it: the
// root's .msg, then each type it uses (depth-first, once) after a line of 80
// '=' and "MSG: pkg/Name".
function fullText(msgs, rootType) {
  if (!msgs.has(rootType)) throw new Error(`no .msg file for ${rootType}`);
  const order = [];
  const seen = new Set([rootType]);
  const visit = (type) => {
    for (const dep of dependenciesOf(msgs.get(type), type.split("/")[0])) {
      if (seen.has(dep)) continue;
      if (!msgs.has(dep)) throw new Error(`${type} uses ${dep}: no .msg file for it`);
      seen.add(dep);
      order.push(dep);
      visit(dep);
    }
  };
  visit(rootType);
  let text = msgs.get(rootType);
  for (const dep of order) text += `\n${SEPARATOR}\nMSG: ${dep}\n${msgs.get(dep)}`;
  return text;
}

function definitions(idlDir, rootType) {
  return parse(fullText(loadMsgFiles(idlDir), rootType), { ros2: true });
}

// JSON with 64-bit integers (BigInt) as decimal strings and byte arrays as
// plain arrays.
function toJson(value) {
  return JSON.stringify(value, (_key, v) => {
    if (typeof v === "bigint") return v.toString();
    if (ArrayBuffer.isView(v)) return Array.from(v, (x) => (typeof x === "bigint" ? x.toString() : x));
    return v;
  });
}

function decode(idlDir, pairs) {
  const msgs = loadMsgFiles(idlDir);
  const readers = new Map();
  for (const pair of pairs) {
    const colon = pair.indexOf(":");
    if (colon < 0) throw new Error(`'${pair}' is not PKG/TYPE:FILE`);
    const type = pair.slice(0, colon);
    const file = pair.slice(colon + 1);
    if (!readers.has(type)) readers.set(type, new MessageReader(parse(fullText(msgs, type), { ros2: true })));
    const reader = readers.get(type);
    const bytes = fs.readFileSync(file);
    const message = reader.readMessage(bytes);
    process.stdout.write(
      toJson({
        type,
        file,
        bytes: bytes.length,
        bytes_read: reader.lastReadByteLength(),
        trailing_bytes: reader.lastReadHadTrailingBytes(),
        message,
      }) + "\n",
    );
  }
}

// sg-sim's "t" is seconds as a JSON number: taken from its text (no float
// rounding), as sg reads it.
function nanosecondsOfText(text) {
  const m = /^(-?)(\d+)(?:\.(\d+))?$/.exec(text);
  if (!m) throw new Error(`t '${text}' is not a plain decimal number`);
  const frac = ((m[3] ?? "") + "000000000").slice(0, 9);
  const ns = BigInt(m[2]) * 1000000000n + BigInt(frac);
  return m[1] === "-" ? -ns : ns;
}

function encodeMessage(idlDir, type, json, outFile) {
  const writer = new MessageWriter(definitions(idlDir, type));
  const message = JSON.parse(json, (_key, v) => (typeof v === "string" && /^-?\d+n$/.test(v) ? BigInt(v.slice(0, -1)) : v));
  const bytes = writer.writeMessage(message);
  fs.writeFileSync(outFile, bytes);
  process.stdout.write(JSON.stringify({ bytes: bytes.length }) + "\n");
}

function encode(idlDir, poseLog, outFile, source) {
  const writer = new MessageWriter(definitions(idlDir, "sg_msgs/PoseArray"));
  const chunks = [];
  let sequence = 0n;
  for (const line of fs.readFileSync(poseLog, "utf8").split("\n")) {
    if (line.trim() === "") continue;
    const frame = JSON.parse(line);
    const tText = /"t"\s*:\s*(-?[0-9.]+)/.exec(line)?.[1];
    if (tText === undefined) throw new Error(`a frame without "t": ${line}`);
    const t = nanosecondsOfText(tText);
    // builtin_interfaces/Time: sec floored, nanosec in [0, 1e9).
    let sec = t / 1000000000n;
    let nanosec = t % 1000000000n;
    if (nanosec < 0n) {
      nanosec += 1000000000n;
      sec -= 1n;
    }
    sequence += 1n;
    const message = {
      header: { stamp: { sec: Number(sec), nanosec: Number(nanosec) }, frame_id: "world" },
      source,
      sequence_number: sequence,
      objects: (frame.objects ?? []).map((o) => ({
        id: o.id,
        type: o.type,
        pose: {
          position: { x: o.p[0], y: o.p[1], z: o.p[2] },
          orientation: { x: o.q[0], y: o.q[1], z: o.q[2], w: o.q[3] },
        },
        closed: o.closed === undefined ? -1 : o.closed === true ? 1 : o.closed === false ? 0 : o.closed,
      })),
      removed: frame.removed ?? [],
    };
    const bytes = writer.writeMessage(message);
    const length = Buffer.alloc(4);
    length.writeUInt32LE(bytes.length);
    chunks.push(length, bytes);
  }
  fs.writeFileSync(outFile, Buffer.concat(chunks));
  process.stdout.write(JSON.stringify({ frames: chunks.length / 2 }) + "\n");
}

try {
  const [command, ...args] = process.argv.slice(2);
  if (command === "decode" && args.length >= 2) decode(args[0], args.slice(1));
  else if (command === "encode" && args.length === 4) encode(...args);
  else if (command === "encode-message" && args.length === 4) encodeMessage(...args);
  else throw new Error("usage: ros2_wire.mjs decode IDL_DIR PKG/TYPE:FILE... | encode IDL_DIR POSE_LOG OUT_FILE SOURCE | encode-message IDL_DIR PKG/TYPE JSON OUT_FILE");
} catch (e) {
  process.stderr.write(`ros2_wire.mjs: ${e instanceof Error ? e.stack ?? e.message : String(e)}\n`);
  process.exit(1);
}
