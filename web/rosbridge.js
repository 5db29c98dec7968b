// A small rosbridge v2 client over the browser's WebSocket: subscribe,
// advertise, publish and call_service, as JSON text frames. It reconnects
// by itself (backing off to 5 s) and then subscribes and advertises again,
// so the page survives a server that goes away and comes back.

const BACKOFF_MS = [500, 1000, 2000, 4000, 5000];

export class Rosbridge extends EventTarget {
  constructor(url) {
    super();
    this.url = url;
    this.ws = null;
    this.state = "closed";
    this.subscriptions = new Map(); // topic -> {type, options, handlers}
    this.advertised = new Map(); // topic -> type
    this.pending = new Map(); // call id -> {resolve, reject, timer}
    this.nextId = 1;
    this.failures = 0;
    this.retryTimer = null;
    this.retryAt = 0;
  }

  // Connects now (dropping any wait for a retry).
  connect() {
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    if (this.ws) return;
    this.setState("connecting");
    const ws = new WebSocket(this.url);
    this.ws = ws;
    ws.onopen = () => {
      this.failures = 0;
      for (const [topic, type] of this.advertised) this.send({ op: "advertise", topic, type });
      for (const [topic, s] of this.subscriptions) this.sendSubscribe(topic, s);
      this.setState("connected");
    };
    ws.onmessage = (event) => {
      if (typeof event.data === "string") this.receive(event.data);
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      for (const [, call] of this.pending) {
        clearTimeout(call.timer);
        call.reject(new Error("connection lost"));
      }
      this.pending.clear();
      const wait = BACKOFF_MS[Math.min(this.failures, BACKOFF_MS.length - 1)];
      this.failures += 1;
      this.retryAt = performance.now() + wait;
      this.retryTimer = setTimeout(() => this.connect(), wait);
      this.setState("lost");
    };
  }

  setState(state) {
    this.state = state;
    this.dispatchEvent(new CustomEvent("state", { detail: state }));
  }

  send(frame) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) {
      this.ws.send(JSON.stringify(frame));
      return true;
    }
    return false;
  }

  sendSubscribe(topic, s) {
    this.send({ op: "subscribe", id: `panel:${topic}`, topic, type: s.type, ...s.options });
  }

  receive(text) {
    let frame;
    try {
      frame = JSON.parse(text);
    } catch {
      return;
    }
    if (frame.op === "publish") {
      const s = this.subscriptions.get(frame.topic);
      if (s) for (const handler of s.handlers) handler(frame.msg);
    } else if (frame.op === "service_response") {
      const call = this.pending.get(frame.id);
      if (!call) return;
      this.pending.delete(frame.id);
      clearTimeout(call.timer);
      if (frame.result === false) {
        call.reject(new Error(typeof frame.values === "string" ? frame.values : JSON.stringify(frame.values)));
      } else {
        call.resolve(frame.values ?? {});
      }
    } else if (frame.op === "status") {
      this.dispatchEvent(new CustomEvent("status", { detail: frame }));
    }
  }

  // Calls `handler(msg)` for each message on `topic` (now and after every
  // reconnect); options are rosbridge's (throttle_rate, queue_length).
  subscribe(topic, type, handler, options = {}) {
    let s = this.subscriptions.get(topic);
    if (!s) {
      s = { type, options, handlers: [] };
      this.subscriptions.set(topic, s);
      this.sendSubscribe(topic, s);
    }
    s.handlers.push(handler);
  }

  // Declares that the page publishes `topic` as `type`.
  advertise(topic, type) {
    if (this.advertised.get(topic) === type) return;
    if (this.advertised.has(topic)) this.send({ op: "unadvertise", topic });
    this.advertised.set(topic, type);
    this.send({ op: "advertise", topic, type });
  }

  // Publishes `msg` on an advertised topic; false when not connected.
  publish(topic, msg) {
    return this.send({ op: "publish", topic, msg });
  }

  // Calls `service`; resolves to its response, rejects with an Error on a
  // failed call, a lost connection or no answer within `timeoutMs`.
  call(service, type, args = {}, timeoutMs = 10000) {
    return new Promise((resolve, reject) => {
      const id = `panel:call:${this.nextId++}`;
      if (!this.send({ op: "call_service", id, service, type, args })) {
        reject(new Error("not connected"));
        return;
      }
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`${service}: no answer within ${timeoutMs / 1000} s`));
      }, timeoutMs);
      this.pending.set(id, { resolve, reject, timer });
    });
  }
}
