// The page's link to the node's live view: the Foxglove WebSocket protocol (docs/trainer.md).
// It subscribes to the topics the page draws, decodes them (ros2msg.js), sends the trainee's toggles
// as sensor_msgs/msg/Joy on the node's toggles topic, calls the node's Trigger services, and
// reconnects whenever the connection drops (the node restarting) or goes silent. A browser cannot
// ping, and over a link that carries nothing TCP tells it nothing: a cut connection stays "open"
// while its retransmissions back off (after a 30 s cut the next one comes up to 20 s after the link
// is back). So silence is the test: the node sends sim_status at 10 Hz of wall time whatever its
// run does (docs/interface.md), and a connection that brings nothing for DEAD_AFTER_S, or does not
// open within CONNECT_TIMEOUT_S, is dropped and a new one started. Silence is counted by the page's
// own checks, each adding at most CHECK_CAP_S: a page that stalls (a loaded software renderer can
// take seconds over a frame) finds its messages still queued behind the check, and must not take
// its own stall for the link's.
import { decoderFor, encodeJoy } from "./ros2msg.js";

const SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"];
const MESSAGE_DATA = 1, TIME = 2, SERVICE_RESPONSE = 3;       // server -> client binary opcodes
const CLIENT_MESSAGE_DATA = 1, SERVICE_CALL = 2;              // client -> server
const RECONNECT_S = 1.0;
const DEAD_AFTER_S = 2.0;
const CONNECT_TIMEOUT_S = 1.5;
const CHECK_PERIOD_S = 0.25, CHECK_CAP_S = 0.5;
const TOGGLES_CHANNEL = 1;
const EMPTY_TRIGGER_REQUEST = new Uint8Array([0, 1, 0, 0]);   // std_srvs/srv/Trigger's request has no fields

export class ViewLink {
  // topics: relative names the page draws ("odom", "phase", ...), looked for under the node's
  // namespace; onMessage(topic, message, stampNs); onState("connected" | "not connected", detail)
  constructor(url, topics, onMessage, onState) {
    Object.assign(this, { url, topics, onMessage, onState });
    this.socket = null;
    this.namespace = null;
    this._nextCall = 1;
    this._calls = new Map();   // call id -> resolve
    this._silentS = 0;         // silence since the socket's start or its newest message, as checked
    this._checkedAt = performance.now() / 1000;
    this._connect();
    setInterval(() => this._checkAlive(), CHECK_PERIOD_S * 1000);
  }

  get connected() { return this.socket !== null && this.socket.readyState === WebSocket.OPEN && this.namespace !== null; }

  _connect() {
    this.namespace = null;
    this.channels = new Map();      // channel id -> {topic, decode}
    this.services = new Map();      // relative name -> service id
    this.subscriptions = new Map(); // subscription id -> channel
    let socket;
    try {
      socket = new WebSocket(this.url, SUBPROTOCOLS);
    } catch (error) {
      this.onState("not connected", `${this.url}: ${error.message}`);
      return;
    }
    socket.binaryType = "arraybuffer";
    socket.onmessage = (event) => {
      this._silentS = 0;
      this._receive(event.data);
    };
    socket.onclose = () => this._drop(socket, `${this.url}: retrying every ${RECONNECT_S} s`);
    this.socket = socket;
    this._silentS = 0;
  }

  _checkAlive() {
    const nowS = performance.now() / 1000;
    this._silentS += Math.min(nowS - this._checkedAt, CHECK_CAP_S);
    this._checkedAt = nowS;
    const socket = this.socket, silentS = this._silentS;
    if (socket === null) return;
    if (socket.readyState === WebSocket.CONNECTING && silentS > CONNECT_TIMEOUT_S) {
      this._drop(socket, `${this.url}: no answer in ${CONNECT_TIMEOUT_S} s, retrying`);
    } else if (socket.readyState === WebSocket.OPEN && silentS > DEAD_AFTER_S) {
      this._drop(socket, `${this.url}: nothing for ${DEAD_AFTER_S} s, reconnecting`);
    }
  }

  // the socket given up (closed by either side, or silent): nothing it brings later is taken
  _drop(socket, detail) {
    if (this.socket !== socket) return;
    socket.onmessage = socket.onclose = null;
    // closed even while still connecting, which the browser logs as an error: it lets one WebSocket
    // to a host be connecting at a time (RFC 6455, 4.1), so one left to its SYN retries would hold
    // back every new one after the link is back
    socket.close();
    this.socket = null;
    for (const resolve of this._calls.values()) resolve({ success: false, message: "the connection closed" });
    this._calls.clear();
    this.onState("not connected", detail);
    setTimeout(() => this._connect(), RECONNECT_S * 1000);
  }

  _receive(data) {
    if (typeof data === "string") {
      const message = JSON.parse(data);
      if (message.op === "advertise") this._advertised(message.channels);
      else if (message.op === "advertiseServices") {
        for (const service of message.services) this.services.set(service.name.replace(/^.*\//, ""), service.id);
      } else if (message.op === "serviceCallFailure") this._answer(message.callId, { success: false, message: message.message });
      return;
    }
    const view = new DataView(data);
    const op = view.getUint8(0);
    if (op === MESSAGE_DATA) {
      const channel = this.subscriptions.get(view.getUint32(1, true));
      if (channel === undefined) return;
      const stampNs = Number(view.getBigUint64(5, true));
      this.onMessage(channel.topic, channel.decode(new Uint8Array(data, 13)), stampNs);
    } else if (op === SERVICE_RESPONSE) {
      const callId = view.getUint32(5, true), encodingLength = view.getUint32(9, true);
      const bytes = new Uint8Array(data, 13 + encodingLength);
      // std_srvs/srv/Trigger's response: bool success, string message
      const response = decoderFor("std_srvs/msg/Trigger_Response", "bool success\nstring message")(bytes);
      this._answer(callId, response);
    } else if (op === TIME) {
      this.serverTimeNs = Number(view.getBigUint64(1, true));
    }
  }

  _advertised(channels) {
    // the node's namespace: where its odom is ("/odom", "/jumper2/odom")
    const odom = channels.find((channel) => channel.topic.endsWith("/odom"));
    if (this.namespace === null && odom !== undefined) {
      this.namespace = odom.topic.slice(0, -"odom".length);
      this.socket.send(JSON.stringify({ op: "advertise", channels: [{ id: TOGGLES_CHANNEL,
        topic: `${this.namespace}toggles`, encoding: "cdr", schemaName: "sensor_msgs/msg/Joy" }] }));
      this.onState("connected", this.url);
    }
    const subscriptions = [];
    for (const channel of channels) {
      const relative = this.namespace !== null && channel.topic.startsWith(this.namespace)
        ? channel.topic.slice(this.namespace.length) : null;
      if (!this.topics.includes(relative) || channel.encoding !== "cdr") continue;
      const id = this.subscriptions.size + 1;
      this.subscriptions.set(id, { topic: relative, decode: decoderFor(channel.schemaName, channel.schema) });
      subscriptions.push({ id, channelId: channel.id });
    }
    if (subscriptions.length) this.socket.send(JSON.stringify({ op: "subscribe", subscriptions }));
  }

  // true when the toggles went out (false while not connected)
  sendToggles(left, right) {
    if (!this.connected) return false;
    const header = new Uint8Array([CLIENT_MESSAGE_DATA, TOGGLES_CHANNEL, 0, 0, 0]);
    const joy = encodeJoy([left, right], Date.now() / 1000);
    const frame = new Uint8Array(header.length + joy.length);
    frame.set(header);
    frame.set(joy, header.length);
    this.socket.send(frame);
    return true;
  }

  // deploy, cutaway, deploy_reserve or reset: resolves to {success, message}
  call(name) {
    const serviceId = this.services.get(name);
    if (!this.connected || serviceId === undefined) {
      return Promise.resolve({ success: false, message: `${name}: the node offers no such call here` });
    }
    const callId = this._nextCall++;
    const encoding = new TextEncoder().encode("cdr");
    const frame = new DataView(new ArrayBuffer(13 + encoding.length + EMPTY_TRIGGER_REQUEST.length));
    frame.setUint8(0, SERVICE_CALL);
    frame.setUint32(1, serviceId, true);
    frame.setUint32(5, callId, true);
    frame.setUint32(9, encoding.length, true);
    new Uint8Array(frame.buffer, 13).set(encoding);
    new Uint8Array(frame.buffer, 13 + encoding.length).set(EMPTY_TRIGGER_REQUEST);
    return new Promise((resolve) => {
      this._calls.set(callId, resolve);
      this.socket.send(frame.buffer);
    });
  }

  _answer(callId, response) {
    const resolve = this._calls.get(callId);
    this._calls.delete(callId);
    if (resolve) resolve(response);
  }
}
