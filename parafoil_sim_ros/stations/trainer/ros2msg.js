// Reading the node's live view (docs/trainer.md): each channel is advertised with its ROS 2 type as
// `ros2msg` schema text (the type's .msg, then each type it uses after a `===` line and
// `MSG: pkg/Type`, as rosbag2 stores them) and its messages are CDR (OMG XCDR1, little-endian, as
// rmw publishes them). `decoderFor(schemaName, schemaText)` turns that text into a function from a
// message's bytes to a plain object; `encodeJoy` writes the one message the page sends.

const PRIMITIVES = {
  bool: [1, (v, o) => v.getUint8(o) !== 0], byte: [1, (v, o) => v.getUint8(o)], char: [1, (v, o) => v.getUint8(o)],
  int8: [1, (v, o) => v.getInt8(o)], uint8: [1, (v, o) => v.getUint8(o)],
  int16: [2, (v, o) => v.getInt16(o, true)], uint16: [2, (v, o) => v.getUint16(o, true)],
  int32: [4, (v, o) => v.getInt32(o, true)], uint32: [4, (v, o) => v.getUint32(o, true)],
  int64: [8, (v, o) => Number(v.getBigInt64(o, true))], uint64: [8, (v, o) => Number(v.getBigUint64(o, true))],
  float32: [4, (v, o) => v.getFloat32(o, true)], float64: [8, (v, o) => v.getFloat64(o, true)],
};

// {"pkg/msg/Type": [{name, type, array: null | "sequence" | N}]} from ros2msg text
export function parseDefinitions(schemaName, text) {
  const definitions = {};
  let current = schemaName.includes("/msg/") ? schemaName : schemaName.replace("/", "/msg/");
  definitions[current] = [];
  for (const raw of text.split("\n")) {
    const line = raw.replace(/#.*/, "").trim();
    if (!line) continue;
    if (line.startsWith("===")) continue;
    if (line.startsWith("MSG:")) {
      current = line.slice(4).trim().replace(/^(\w+)\/(?!msg\/)/, "$1/msg/");
      definitions[current] = [];
      continue;
    }
    const [typeToken, name, ...rest] = line.split(/\s+/);
    if (name === undefined || name.includes("=") || rest[0] === "=" || (rest[0] || "").startsWith("=")) continue;  // a constant
    const match = typeToken.match(/^([\w/]+?)(<=\d+)?(\[(<=)?(\d*)\])?$/);
    if (!match) throw new Error(`cannot read the field "${line}" of ${current}`);
    let type = match[1];
    if (type === "string" || type === "wstring") type = "string";
    else if (!(type in PRIMITIVES)) {
      const pkg = current.split("/")[0];
      type = type.includes("/") ? type.replace(/^(\w+)\/(?!msg\/)/, "$1/msg/") : `${pkg}/msg/${type}`;
    }
    const array = match[3] === undefined ? null : (match[4] || !match[5] ? "sequence" : Number(match[5]));
    definitions[current].push({ name: name.replace(/^(\w+).*$/, "$1"), type, array });
  }
  return definitions;
}

class Reader {
  constructor(bytes) {
    this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    this.offset = 4;  // the encapsulation header; alignment counts from after it
  }
  align(size) {
    const misalign = (this.offset - 4) % size;
    if (misalign) this.offset += size - misalign;
  }
  primitive(type) {
    const [size, read] = PRIMITIVES[type];
    this.align(size);
    const value = read(this.view, this.offset);
    this.offset += size;
    return value;
  }
  string() {
    const length = this.primitive("uint32");
    const bytes = new Uint8Array(this.view.buffer, this.view.byteOffset + this.offset, Math.max(0, length - 1));
    this.offset += length;
    return new TextDecoder().decode(bytes);
  }
}

export function decoderFor(schemaName, schemaText) {
  const definitions = parseDefinitions(schemaName, schemaText);
  const root = Object.keys(definitions)[0];
  const one = (reader, type) => {
    if (type === "string") return reader.string();
    if (type in PRIMITIVES) return reader.primitive(type);
    const fields = definitions[type];
    if (!fields) throw new Error(`the schema of ${root} does not define ${type}`);
    const out = {};
    for (const field of fields) {
      if (field.array === null) out[field.name] = one(reader, field.type);
      else {
        const count = field.array === "sequence" ? reader.primitive("uint32") : field.array;
        const items = new Array(count);
        for (let i = 0; i < count; i++) items[i] = one(reader, field.type);
        out[field.name] = items;
      }
    }
    return out;
  };
  return (bytes) => one(new Reader(bytes), root);
}

// sensor_msgs/msg/Joy with these axes (the node reads axes 0 and 1 as left and right toggles)
export function encodeJoy(axes, stampSeconds, frameId = "joy") {
  const frame = new TextEncoder().encode(frameId);
  const size = 4 + 8 + 4 + frame.length + 1 + 8 + 4 + 4 * axes.length + 4 + 8;
  const view = new DataView(new ArrayBuffer(size));
  let offset = 0;
  view.setUint8(1, 1);  // CDR little-endian
  offset = 4;
  const align = (n) => { const m = (offset - 4) % n; if (m) offset += n - m; };
  const seconds = Math.floor(stampSeconds);
  view.setInt32(offset, seconds, true); offset += 4;
  view.setUint32(offset, Math.round((stampSeconds - seconds) * 1e9) % 1e9, true); offset += 4;
  view.setUint32(offset, frame.length + 1, true); offset += 4;
  new Uint8Array(view.buffer, offset, frame.length).set(frame); offset += frame.length + 1;
  align(4);
  view.setUint32(offset, axes.length, true); offset += 4;
  for (const axis of axes) { view.setFloat32(offset, axis, true); offset += 4; }
  view.setUint32(offset, 0, true); offset += 4;  // no buttons
  return new Uint8Array(view.buffer, 0, offset);
}
