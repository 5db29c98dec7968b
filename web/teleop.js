// Teleop as turtlebot3_teleop does it: each press steps the target speed
// (0.01 m/s forward, 0.1 rad/s turning) up to the robot's limits (0.26 m/s,
// 1.82 rad/s), stop zeroes both. The target is re-published at 10 Hz while
// it is not zero, since the firmware stops a robot whose command lapses
// for 0.5 s; a zero is sent a few times, then nothing.

export const LINEAR_STEP = 0.01;
export const ANGULAR_STEP = 0.1;
export const MAX_LINEAR = 0.26;
export const MAX_ANGULAR = 1.82;
const PERIOD_MS = 100;
const ZEROS_SENT = 3;

// Keys to actions (arrows and WASD, x back, s or space stop).
export const KEYS = {
  ArrowUp: "faster", w: "faster", W: "faster",
  ArrowDown: "slower", x: "slower", X: "slower",
  ArrowLeft: "left", a: "left", A: "left",
  ArrowRight: "right", d: "right", D: "right",
  " ": "stop", s: "stop", S: "stop",
};

const clamp = (v, limit) => Math.round(Math.min(limit, Math.max(-limit, v)) * 100) / 100;

export class Teleop extends EventTarget {
  // `send(linear, angular)` publishes one command.
  constructor(send) {
    super();
    this.send = send;
    this.linear = 0;
    this.angular = 0;
    this.enabled = false;
    this.zerosLeft = 0;
    setInterval(() => this.tick(), PERIOD_MS);
  }

  // Applies "faster", "slower", "left", "right" or "stop"; false when
  // teleop is off (auto mode, no connection).
  act(action) {
    if (!this.enabled && action !== "stop") return false;
    if (action === "faster") this.linear = clamp(this.linear + LINEAR_STEP, MAX_LINEAR);
    else if (action === "slower") this.linear = clamp(this.linear - LINEAR_STEP, MAX_LINEAR);
    else if (action === "left") this.angular = clamp(this.angular + ANGULAR_STEP, MAX_ANGULAR);
    else if (action === "right") this.angular = clamp(this.angular - ANGULAR_STEP, MAX_ANGULAR);
    else if (action === "stop") this.stop();
    this.publish();
    return true;
  }

  stop() {
    if (this.linear !== 0 || this.angular !== 0) this.zerosLeft = ZEROS_SENT;
    this.linear = 0;
    this.angular = 0;
    this.dispatchEvent(new Event("changed"));
  }

  // Turns teleop on or off (off stops first).
  setEnabled(on) {
    if (!on) this.stop();
    this.enabled = on;
    this.dispatchEvent(new Event("changed"));
  }

  publish() {
    this.dispatchEvent(new Event("changed"));
    if (!this.enabled) return;
    if (this.linear === 0 && this.angular === 0) {
      if (this.zerosLeft <= 0) return;
      this.zerosLeft -= 1;
    } else {
      this.zerosLeft = ZEROS_SENT;
    }
    this.send(this.linear, this.angular);
  }

  tick() {
    if (this.linear !== 0 || this.angular !== 0 || this.zerosLeft > 0) this.publish();
  }
}
