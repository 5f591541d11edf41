// A Foxglove WebSocket client under Node, made of Foxglove's own packages: @foxglove/ws-protocol's
// FoxgloveClient speaks the protocol, @foxglove/rosmsg parses each channel's advertised ros2msg
// schema and @foxglove/rosmsg2-serialization decodes its CDR messages, as the Foxglove app does.
//
// usage: node client.mjs URL TOPIC [TOPIC ...]
//
// Once the server has advertised every TOPIC, subscribes to them in the order given and prints
// one JSON line per event on stdout: {"event":"serverInfo",...}, {"event":"channel",...} per
// TOPIC, {"event":"subscribed","topics":[...]}, {"event":"time","timestamp":"ns"} per server
// time, and {"event":"message","topic":...,"logTime":"ns","unreadBytes":0,"message":{...}} per
// message (unreadBytes: what the decoder left of the payload, at most CDR's end padding; numbers
// JSON cannot hold as "Infinity", "-Infinity", "NaN"; 64-bit integers and times in ns as
// strings). Runs until its standard input closes (then closes the connection and exits 0);
// exits 1 on an error or if the server closes the connection.
import pkg from "@foxglove/ws-protocol";
import rosmsg from "@foxglove/rosmsg";
import serialization from "@foxglove/rosmsg2-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = pkg;
const { parse } = rosmsg;
const { MessageReader } = serialization;
// The Foxglove SDK's server speaks this subprotocol (the client's default is
// FoxgloveClient.SUPPORTED_SUBPROTOCOL, "foxglove.websocket.v1").
const SUBPROTOCOL = "foxglove.sdk.v1";

const [url, ...topics] = process.argv.slice(2);
if (!url || topics.length === 0) {
  console.error("usage: node client.mjs URL TOPIC [TOPIC ...]");
  process.exit(2);
}

function plain(key, value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value) && !(value instanceof DataView)) return Array.from(value);
  if (typeof value === "number" && !Number.isFinite(value)) return String(value);
  return value;
}

function emit(record) {
  process.stdout.write(JSON.stringify(record, plain) + "\n");
}

function fail(message) {
  emit({ event: "error", message });
  process.exit(1);
}

let closing = false;
const client = new FoxgloveClient({ ws: new WebSocket(url, [SUBPROTOCOL]) });
const advertised = new Map(); // topic -> channel
const subscriptions = new Map(); // subscription id -> { topic, reader }

client.on("error", (error) => fail(`client error: ${error?.message ?? error}`));
client.on("close", (event) => {
  if (closing) process.exit(0);
  fail(`the server closed the connection (code ${event?.code ?? "?"})`);
});
client.on("serverInfo", (info) => {
  emit({ event: "serverInfo", name: info.name, capabilities: info.capabilities });
});
client.on("time", (time) => emit({ event: "time", timestamp: time.timestamp }));
client.on("advertise", (channels) => {
  for (const channel of channels) {
    if (topics.includes(channel.topic) && !advertised.has(channel.topic)) {
      advertised.set(channel.topic, channel);
      emit({
        event: "channel", topic: channel.topic, encoding: channel.encoding,
        schemaName: channel.schemaName, schemaEncoding: channel.schemaEncoding,
        schema: channel.schema,
      });
    }
  }
  if (subscriptions.size > 0 || advertised.size < topics.length) return;
  for (const topic of topics) {
    const channel = advertised.get(topic);
    if (channel.schemaEncoding !== "ros2msg" || channel.encoding !== "cdr") {
      fail(`${topic}: expected ros2msg schemas and cdr messages, got ` +
           `${channel.schemaEncoding} and ${channel.encoding}`);
    }
    const reader = new MessageReader(parse(channel.schema, { ros2: true }));
    subscriptions.set(client.subscribe(channel.id), { topic, reader });
  }
  emit({ event: "subscribed", topics });
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const subscription = subscriptions.get(subscriptionId);
  if (!subscription || closing) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const message = subscription.reader.readMessage(bytes);
  emit({
    event: "message", topic: subscription.topic, logTime: timestamp,
    unreadBytes: bytes.byteLength - subscription.reader.lastReadByteLength(), message,
  });
});

process.stdin.resume();
process.stdin.on("end", () => {
  closing = true;
  client.close(); // exits on "close", once the closing handshake is over
  setTimeout(() => process.exit(0), 2000).unref();
});
