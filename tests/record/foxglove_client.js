// The open-source Foxglove client (@foxglove/ws-protocol, as Lichtblick uses it) against
// `waiterbt run --live`: it asks for the protocol's older name, foxglove.websocket.v1,
// subscribes to every channel the server advertises and decodes every message it gets with
// Foxglove's own ROS 2 reader (@foxglove/rosmsg + @foxglove/rosmsg2-serialization). Prints
// one JSON line: the subprotocol, each channel and, per topic, the messages decoded and the
// first one (numbers and strings only, arrays cut to 3).
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const WebSocket = require("ws");

const [url, seconds] = [process.argv[2], Number(process.argv[3] || 4)];
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const subs = new Map();
const decoded = {};
const errors = [];
const brief = (v) =>
  Array.isArray(v) || ArrayBuffer.isView(v) ? Array.from(v).slice(0, 3).map(brief)
  : v && typeof v === "object" ? Object.fromEntries(Object.entries(v).map(([k, x]) => [k, brief(x)]))
  : typeof v === "bigint" ? Number(v) : v;

client.on("error", (e) => { console.error(String((e && e.message) || e)); process.exit(2); });
client.on("advertise", (channels) => {
  for (const ch of channels) {
    const reader = new MessageReader(parse(ch.schema, { ros2: true }));
    subs.set(client.subscribe(ch.id), { ch, reader });
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const { ch, reader } = subs.get(subscriptionId);
  const entry = (decoded[ch.topic] ??= { count: 0, first: null });
  try {
    const msg = reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    entry.count += 1;
    entry.first ??= brief(msg);
  } catch (e) {
    errors.push(`${ch.topic}: ${e.message}`);
  }
});
setTimeout(() => {
  const channels = [...subs.values()].map(({ ch }) => [ch.topic, ch.encoding, ch.schemaName]);
  console.log(JSON.stringify({ protocol: ws.protocol, channels, decoded, errors }));
  process.exit(0);
}, seconds * 1000);
