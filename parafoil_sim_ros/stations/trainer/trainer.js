// The trainee's view (docs/trainer.md): under the canopy, looking out from the jumper's eyes, or
// a chase view; the scene in the node's map frame (REP-103 ENU, z up), drawn from what the node
// publishes: /odom for the body, /markers for the canopy, its lines, the jumper, the ground and the
// landing target and the planned landing pattern, air_data/wind for the windsock, phase, canopy and
// malfunction for the HUD, and sim_status for whether the run is paused and whether the node's
// watchdog has put the hands up.
import * as THREE from "./three.module.js";
import { ViewLink } from "./view_link.js";

const TOPICS = ["odom", "markers", "phase", "canopy", "malfunction", "toggles/applied", "air_data/wind",
                "air_data/velocity", "landing", "sim_status"];
const PULL_RATE_PER_S = 1.0;      // a held key moves its toggle through its whole travel in a second
const SEND_PERIOD_S = 0.05;       // held levels repeated at 20 Hz, as the console and joy_node's autorepeat
const INPUT_PERIOD_S = 0.01;      // the hands read at the node's 100 Hz step
// The body is drawn this far behind the newest state, between two received ones: the 95th percentile
// of the gaps between the last ARRIVAL_GAPS_KEPT states' arrivals (a jitter buffer's playout delay,
// chosen from the link's own jitter), so that 19 times in 20 the next state has come before the drawn
// time passes the newest; within the bounds, and INTERPOLATION_DELAY_S until there are gaps to measure.
const INTERPOLATION_DELAY_S = 0.05;
const MIN_INTERPOLATION_DELAY_S = 0.02, MAX_INTERPOLATION_DELAY_S = 0.5;
const ARRIVAL_GAPS_KEPT = 90;     // 3 s of the view's 30 Hz
// Nothing heard for this long and the picture is said to be frozen: the node sends sim_status every
// 0.1 s of wall time even while paused, so this is five of them missed (a stopped node, a cut link)
const STALE_AFTER_S = 0.5;
const EYE_ABOVE_PAYLOAD_M = 0.45;
const LOOK_RATE_RAD_PER_S = 1.5;
const WINDSOCK_FULL_MPS = 8;      // a windsock stands out straight from about 15 kt
const PULL_KEYS = { a: [1, 0], z: [-1, 0], l: [0, 1], ",": [0, -1], g: [1, 1] };
const ACTION_KEYS = { p: "deploy", c: "cutaway", s: "deploy_reserve", r: "reset" };

const params = new URLSearchParams(location.search);
const viewUrl = params.get("view") || `ws://${location.hostname || "127.0.0.1"}:8765`;

// -- the scene (map frame: x east, y north, z up) --------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.xr.enabled = true;
document.body.appendChild(renderer.domElement);

const scene = new THREE.Scene();
const SKY = new THREE.Color(0x7fb2e5);
scene.background = SKY;
scene.fog = new THREE.Fog(SKY, 2000, 9000);  // its range grows with the eye's height (fitFog)
scene.add(new THREE.HemisphereLight(0xdfefff, 0x556633, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(300, -200, 800);
scene.add(sun);

// The ground, kept under the eye in whole cells (fitFog): near the eye 8 km in 400 m cells, and
// beyond them to 200 km a backdrop drawn first and writing no depth, so the near cells cover it.
// (Seen from a standing eye's height, one large quad alone shows sky where its near part should be,
// in Chromium's software rasteriser at least.)
const GROUND_CELL_M = 400;
const GROUND_RGB = 0x5a8c4a;
const ground = new THREE.Group();
const groundBeyond = new THREE.Mesh(new THREE.PlaneGeometry(200000, 200000),
  new THREE.MeshLambertMaterial({ color: GROUND_RGB, depthWrite: false }));
groundBeyond.renderOrder = -1;
ground.add(groundBeyond, new THREE.Mesh(new THREE.PlaneGeometry(8000, 8000, 20, 20),
  new THREE.MeshLambertMaterial({ color: GROUND_RGB })));
scene.add(ground);
const fields = new THREE.GridHelper(4000, 40, 0x46703a, 0x46703a);  // field edges: motion and height cues
fields.rotation.x = Math.PI / 2;
fields.position.z = 0.05;
scene.add(fields);

const target = new THREE.Group();  // the drop zone: a red disc and its white ring
target.visible = false;
const targetDisc = new THREE.Mesh(new THREE.CircleGeometry(1, 48), new THREE.MeshBasicMaterial({ color: 0xe02020 }));
const targetRing = new THREE.Mesh(new THREE.RingGeometry(1.0, 1.25, 48), new THREE.MeshBasicMaterial({ color: 0xffffff }));
targetDisc.position.z = targetRing.position.z = 0.1;
target.add(targetDisc, targetRing);
scene.add(target);

// the planned landing pattern (markers.py `pattern`, core/pattern.py): its legs from the downwind
// checkpoint through base and final to the target, each turn point at its height on a post from the
// ground, so the trainee sees where to turn and how high to be there
const PATTERN_RGB = 0xffffff;
const patternLegs = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: PATTERN_RGB }));
const patternPosts = new THREE.LineSegments(new THREE.BufferGeometry(),
  new THREE.LineBasicMaterial({ color: PATTERN_RGB, transparent: true, opacity: 0.6 }));
patternLegs.visible = patternPosts.visible = false;
scene.add(patternLegs, patternPosts);
const PATTERN_LEGS = ["downwind", "base", "final"];
let patternPoints = [];     // the checkpoints' and the target's {x, y, z}, map frame, in the order flown

const windsock = new THREE.Group();  // a pole and a cone blown downwind
const pole = new THREE.Mesh(new THREE.CylinderGeometry(0.05, 0.05, 6, 8), new THREE.MeshLambertMaterial({ color: 0xdddddd }));
pole.rotation.x = Math.PI / 2;
pole.position.z = 3;
const sock = new THREE.Mesh(new THREE.ConeGeometry(0.4, 2.5, 16, 1, true),
  new THREE.MeshLambertMaterial({ color: 0xff7a00, side: THREE.DoubleSide }));
const sockPivot = new THREE.Group();
sockPivot.position.z = 6;
sock.rotation.z = -Math.PI / 2;  // the cone's tip (+y) along the pivot's +x, downwind; its mouth at the pole
sock.position.x = 1.25;
sockPivot.add(sock);
windsock.add(pole, sockPivot);
scene.add(windsock);

// the body: placed at the jumper (odom's point) with the body's attitude (FLU axes), carrying canopy, lines, jumper
const body = new THREE.Group();
scene.add(body);
// the fabric's colour (markers.CANOPY_RGBA); lit from within too, as daylight through the cloth shows
// a canopy's underside to the jumper
const canopyMesh = new THREE.Mesh(new THREE.BufferGeometry(),
  new THREE.MeshLambertMaterial({ color: 0xf25a1a, emissive: 0x8a3010, side: THREE.DoubleSide }));
const lines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xdddddd }));
const jumper = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshLambertMaterial({ color: 0x3350cc }));
canopyMesh.visible = lines.visible = false;
body.add(canopyMesh, lines, jumper);

// the trainee's head: at the jumper's eyes, facing forward; the camera turns within it (keys,
// mouse, or a headset's tracking). Camera axes: -z forward, +y up; body FLU: +x forward, +z up.
const head = new THREE.Group();
head.quaternion.setFromRotationMatrix(new THREE.Matrix4().makeBasis(
  new THREE.Vector3(0, -1, 0), new THREE.Vector3(0, 0, 1), new THREE.Vector3(-1, 0, 0)));
body.add(head);
const camera = new THREE.PerspectiveCamera(75, window.innerWidth / window.innerHeight, 0.1, 120000);
head.add(camera);
const look = { yaw: 0, pitch: params.get("look") === "up" ? 1.2 : 0 };
let chase = params.get("camera") === "chase";

// -- what the node says ---------------------------------------------------------------------------
const states = [];          // [{t (s of sim time), position, quaternion}], newest last
const shown = { phase: "?", canopy: "?", malfunction: "?", applied: [NaN, NaN], wind: null, airspeed: NaN,
                landing: null, answer: "", status: null };
let newestArrival = null;   // performance.now() / 1000 of the newest state
const arrivalGaps = [];     // [s] between the last states' arrivals, oldest first
let interpolationDelayS = INTERPOLATION_DELAY_S;
let heardAt = null;         // performance.now() / 1000 of the newest message of any topic

function vector(p) { return new THREE.Vector3(p.x, p.y, p.z); }
function quaternion(q) { return new THREE.Quaternion(q.x, q.y, q.z, q.w); }

function onMarkers(array) {
  const parts = Object.fromEntries(array.markers.map((marker) => [marker.ns, marker]));
  const canopyOut = parts.canopy !== undefined && parts.canopy.action === 0;
  // the jumper's parts are in base_link, FLU about the point odom gives: their poses are the offsets
  if (canopyOut) {  // its points as sent: smaller while it inflates (markers.py)
    setPoints(canopyMesh, parts.canopy.points);
    canopyMesh.position.copy(vector(parts.canopy.pose.position));
    setPoints(lines, parts.lines.points);
  }
  canopyMesh.visible = lines.visible = canopyOut;
  jumper.position.copy(vector(parts.payload.pose.position));
  jumper.scale.set(parts.payload.scale.x, parts.payload.scale.y, parts.payload.scale.z);
  head.position.copy(jumper.position).add(new THREE.Vector3(0, 0, EYE_ABOVE_PAYLOAD_M * parts.payload.scale.z));
  const drawn = parts.pattern !== undefined ? parts.pattern.points : [];
  if (drawn.length !== patternPoints.length || drawn.some((p, i) => p.x !== patternPoints[i].x || p.y !== patternPoints[i].y)) {
    patternPoints = drawn;  // a new plan (the wind or the canopy changed), or none
    setPoints(patternLegs, drawn);
    setPoints(patternPosts, drawn.slice(0, -1).flatMap((p) => [{ x: p.x, y: p.y, z: 0 }, p]));
    patternLegs.visible = patternPosts.visible = drawn.length > 0;
    document.body.dataset.patternPoints = String(drawn.length);
  }
  if (parts.target !== undefined) {
    target.visible = true;
    target.position.set(parts.target.pose.position.x, parts.target.pose.position.y, 0);
    target.scale.set(parts.target.scale.x / 2, parts.target.scale.x / 2, 1);
    windsock.position.set(target.position.x + 1.6 * parts.target.scale.x, target.position.y, 0);
  }
}

function setPoints(object, points) {
  const flat = new Float32Array(points.length * 3);
  points.forEach((p, i) => flat.set([p.x, p.y, p.z], 3 * i));
  object.geometry.setAttribute("position", new THREE.BufferAttribute(flat, 3));
  object.geometry.computeVertexNormals();
  object.geometry.computeBoundingSphere();
}

function onMessage(topic, message, stampNs) {
  heardAt = performance.now() / 1000;
  if (topic === "odom") {
    const t = message.header.stamp.sec + message.header.stamp.nanosec * 1e-9;
    if (states.length && t < states[states.length - 1].t) states.length = 0;  // a reset: a new run's clock
    states.push({ t, position: vector(message.pose.pose.position), quaternion: quaternion(message.pose.pose.orientation) });
    if (states.length > 64) states.shift();
    noteArrival(performance.now() / 1000);
  } else if (topic === "markers") onMarkers(message);
  else if (topic === "phase" || topic === "canopy" || topic === "malfunction") {
    shown[topic] = message.data;
    if (topic === "phase" && message.data !== "landed") shown.landing = null;  // a new run: the last one's report goes
  }
  else if (topic === "toggles/applied") shown.applied = message.axes;
  else if (topic === "air_data/wind") shown.wind = message.vector;
  else if (topic === "air_data/velocity") shown.airspeed = Math.hypot(message.vector.x, message.vector.y, message.vector.z);
  else if (topic === "landing") { try { shown.landing = JSON.parse(message.data); } catch { shown.landing = null; } }
  else if (topic === "sim_status") { try { shown.status = JSON.parse(message.data); } catch { shown.status = null; } }
}

// The banner: not connected, or connected and hearing nothing (the picture frozen on its last state).
// body.dataset.link is the link's state, body.dataset.data "live" or "stale" (for tests and tools).
const status = document.getElementById("status");
let linkState = "not connected", linkDetail = "";
function onState(state, detail) {
  [linkState, linkDetail] = [state, detail];
  document.body.dataset.link = state;
  heardAt = state === "connected" ? performance.now() / 1000 : null;  // silence counts from the connection
  if (state !== "connected") {  // what came before the link went is not drawn as live after it, nor timed
    states.length = arrivalGaps.length = 0;
    newestArrival = null;
  }
  drawStatus(performance.now() / 1000);
}
function drawStatus(nowS) {
  const silentS = heardAt === null ? Infinity : nowS - heardAt;
  const stale = linkState === "connected" && silentS > STALE_AFTER_S;
  status.textContent = linkState !== "connected" ? `NOT CONNECTED to the simulator (${linkDetail})`
    : stale ? `NO DATA from the simulator for ${Number.isFinite(silentS) ? silentS.toFixed(1) : "?"} s: the picture is frozen` : "";
  status.style.display = status.textContent ? "block" : "none";
  const data = stale ? "stale" : linkState === "connected" ? "live" : "none";
  if (document.body.dataset.data !== data) {
    document.body.dataset.data = data;
    if (stale) document.body.dataset.staleAfterS = silentS.toFixed(3);  // how long the silence was when said
  }
}
const link = new ViewLink(viewUrl, TOPICS, onMessage, onState);
onState("not connected", `${viewUrl}: connecting`);

function noteArrival(nowS) {
  if (newestArrival !== null) {
    arrivalGaps.push(nowS - newestArrival);
    if (arrivalGaps.length > ARRIVAL_GAPS_KEPT) arrivalGaps.shift();
    const sorted = [...arrivalGaps].sort((a, b) => a - b);
    const p95 = sorted[Math.min(sorted.length - 1, Math.floor(0.95 * sorted.length))];
    interpolationDelayS = Math.min(MAX_INTERPOLATION_DELAY_S, Math.max(MIN_INTERPOLATION_DELAY_S, p95));
  }
  newestArrival = nowS;
}

// the body's pose drawn: between the two received states around (newest - delay), at the wall
// clock's pace since the newest arrived; held at the newest (a stall) if the next is later than that
function drawnState(nowS) {
  if (!states.length) return null;
  const newest = states[states.length - 1];
  const t = newest.t - interpolationDelayS + Math.min(nowS - newestArrival, 0.25);
  let i = states.length - 1;
  while (i > 0 && states[i - 1].t > t) i--;
  const after = states[i], before = states[Math.max(0, i - 1)];
  const span = after.t - before.t;
  const f = span > 0 ? Math.min(1, Math.max(0, (t - before.t) / span)) : 1;
  return { position: before.position.clone().lerp(after.position, f),
           quaternion: before.quaternion.clone().slerp(after.quaternion, f), t, newest, held: t > newest.t };
}

// -- the trainee's hands --------------------------------------------------------------------------
const toggles = { left: 0, right: 0 };
// A held key counts the time it is held, by the events' own clock (performance.now's), not by frames:
// at the few frames a second of a loaded software renderer a frame-by-frame count, capped so that a
// stalled page cannot jump, lost a third of a 0.8 s pull. A page that loses focus lets go of every key.
const held = new Map();   // key -> the time [s] up to which its hold has been counted
function holdFor(key, seconds) {
  if (key in PULL_KEYS) {
    toggles.left = Math.min(1, Math.max(0, toggles.left + PULL_KEYS[key][0] * PULL_RATE_PER_S * seconds));
    toggles.right = Math.min(1, Math.max(0, toggles.right + PULL_KEYS[key][1] * PULL_RATE_PER_S * seconds));
  }
  if (key === "arrowleft") look.yaw += LOOK_RATE_RAD_PER_S * seconds;
  if (key === "arrowright") look.yaw -= LOOK_RATE_RAD_PER_S * seconds;
  if (key === "arrowup") look.pitch = Math.min(1.5, look.pitch + LOOK_RATE_RAD_PER_S * seconds);
  if (key === "arrowdown") look.pitch = Math.max(-1.5, look.pitch - LOOK_RATE_RAD_PER_S * seconds);
}
addEventListener("keydown", (event) => {
  const key = event.key.toLowerCase();
  if (event.repeat) return;
  if (key in ACTION_KEYS) {
    const action = ACTION_KEYS[key];
    link.call(action).then((answer) => {
      shown.answer = `${action}: ${answer.success ? answer.message : "refused: " + answer.message}`;
    });
  } else if (key === " ") { toggles.left = toggles.right = 0; }
  else if (key === "v") { chase = !chase; }
  else if (!held.has(key)) held.set(key, event.timeStamp / 1000);
});
addEventListener("keyup", (event) => {
  const key = event.key.toLowerCase();
  if (!held.has(key)) return;
  holdFor(key, Math.max(0, event.timeStamp / 1000 - held.get(key)));
  held.delete(key);
});
addEventListener("blur", () => held.clear());
addEventListener("visibilitychange", () => { if (document.hidden) held.clear(); });
let dragging = null;
renderer.domElement.addEventListener("pointerdown", (event) => { dragging = [event.clientX, event.clientY]; });
addEventListener("pointerup", () => { dragging = null; });
addEventListener("pointermove", (event) => {
  if (!dragging) return;
  look.yaw -= (event.clientX - dragging[0]) * 0.005;
  look.pitch = Math.max(-1.5, Math.min(1.5, look.pitch - (event.clientY - dragging[1]) * 0.005));
  dragging = [event.clientX, event.clientY];
});

let gamepadTriggers = null;  // the last (left, right) a gamepad's or the headset's controllers' triggers gave
// (left, right) trigger values: a standard gamepad's buttons 6 and 7, or in an immersive session the
// left- and right-hand controllers' triggers (WebXR's xr-standard mapping: button 0); null if none
function triggerValues() {
  const session = renderer.xr.getSession();
  if (session) {
    const hands = { left: null, right: null };
    for (const source of session.inputSources) {
      if (source.gamepad && source.gamepad.mapping === "xr-standard" && source.handedness in hands) {
        hands[source.handedness] = source.gamepad.buttons[0].value;
      }
    }
    if (hands.left !== null || hands.right !== null) return [hands.left ?? 0, hands.right ?? 0];
  }
  for (const pad of navigator.getGamepads ? navigator.getGamepads() : []) {
    if (pad && pad.mapping === "standard") return [pad.buttons[6].value, pad.buttons[7].value];
  }
  return null;
}
function readHands(nowS) {
  for (const [key, sinceS] of held) {
    holdFor(key, Math.max(0, nowS - sinceS));
    held.set(key, nowS);
  }
  // the triggers are the toggles while they move, so a key or a console can set them between moves
  const triggers = triggerValues();
  if (triggers && (gamepadTriggers === null || triggers.some((v, i) => Math.abs(v - gamepadTriggers[i]) > 0.01))) {
    [toggles.left, toggles.right] = triggers;
    gamepadTriggers = triggers;
  }
  toggles.left = Math.min(1, Math.max(0, toggles.left));
  toggles.right = Math.min(1, Math.max(0, toggles.right));
}

// -- the HUD --------------------------------------------------------------------------------------
const hud = document.getElementById("hud");
function bar(value) {
  if (!Number.isFinite(value)) return "[  ?  ]";
  const n = Math.round(Math.min(1, Math.max(0, value)) * 10);
  return `[${"#".repeat(n)}${".".repeat(10 - n)}]`;
}
function drawHud(state) {
  const lines = [`phase ${shown.phase}   canopy ${shown.canopy}   malfunction ${shown.malfunction}`];
  if (state) {
    const p = state.position;
    lines.push(`altitude ${p.z.toFixed(0)} m   airspeed ${Number.isFinite(shown.airspeed) ? shown.airspeed.toFixed(1) : "?"} m/s`);
  }
  if (shown.wind) {
    const speed = Math.hypot(shown.wind.x, shown.wind.y);
    const from = (Math.atan2(-shown.wind.x, -shown.wind.y) * 180 / Math.PI + 360) % 360;  // compass, from
    lines.push(`wind ${speed.toFixed(1)} m/s from ${from.toFixed(0)} deg`);
  }
  const s = shown.status;
  if (s) {
    lines.push(`run ${s.run}   sim time ${s.sim_time_s.toFixed(1)} s${s.paused ? "   PAUSED" : ""}`
               + (heardAt !== null ? `   data ${Math.round(1000 * (performance.now() / 1000 - heardAt))} ms old` : ""));
    if (s.toggles_released_by_watchdog) {
      lines.push(`toggles RELEASED by the simulator: no command for ${s.command_age_s.toFixed(1)} s`);
    }
  }
  lines.push(`left  ${bar(toggles.left)} applied ${bar(shown.applied[0])}`);
  lines.push(`right ${bar(toggles.right)} applied ${bar(shown.applied[1])}`);
  const next = patternPoints.findIndex((p, i) => i < PATTERN_LEGS.length && state && p.z < state.position.z);
  if (!shown.landing && state && next >= 0) {  // the checkpoints below: the next turn and its height
    lines.push(`pattern: ${PATTERN_LEGS[next]} at ${patternPoints[next].z.toFixed(0)} m`);
  }
  if (shown.landing) {
    const l = shown.landing;
    lines.push(`landed: grade ${l.grade}, score ${l.score.toFixed(0)}; flare ${l.flare_verdict}`
               + (l.pattern ? `; pattern ${l.pattern.verdict}` : ""));
    if (l.pattern && l.pattern.verdict !== "pass") lines.push(`  ${l.pattern.reasons[0]}`);
  }
  if (shown.answer) lines.push(shown.answer);
  lines.push(`${chase ? "chase" : "eye"} view (v)   a/z l/, g space toggles   p c s r jump   arrows look`);
  hud.textContent = lines.join("\n");
}

// -- the hands, read and sent apart from the frames -------------------------------------------------
// A software renderer's frames come 30-100 ms apart (docs/trainer.md): read only in the frame loop, a
// moved toggle waited for the next frame before it went out. So the hands are read at the node's
// step (INPUT_PERIOD_S) and in each frame as well (an immersive session's controllers update with
// its frames); a change goes out when it is read, a level held is repeated at SEND_PERIOD_S.
let lastSendS = 0;
const sent = { left: NaN, right: NaN };
function takeHands(nowS) {
  readHands(nowS);
  if (toggles.left !== sent.left || toggles.right !== sent.right || nowS - lastSendS >= SEND_PERIOD_S) {
    const wentOut = link.sendToggles(toggles.left, toggles.right);
    [sent.left, sent.right, lastSendS] = [toggles.left, toggles.right, nowS];
    if (wentOut) dispatchEvent(new CustomEvent("trainer-sent", { detail: { timeS: nowS, toggles: { ...toggles } } }));
  }
}
setInterval(() => takeHands(performance.now() / 1000), INPUT_PERIOD_S * 1000);

// -- the frame loop: the display's rate (a headset's own in VR) -------------------------------------
const chaseOffset = new THREE.Vector3();
renderer.setAnimationLoop(() => {
  const nowS = performance.now() / 1000;
  takeHands(nowS);
  const state = drawnState(nowS);
  if (state) {
    body.position.copy(state.position);
    body.quaternion.copy(state.quaternion);
  }
  if (shown.wind) {  // the sock streams downwind (the wind's ENU vector is where the air goes), limp in a calm
    const speed = Math.hypot(shown.wind.x, shown.wind.y);
    sockPivot.rotation.set(0, (1 - Math.min(1, speed / WINDSOCK_FULL_MPS)) * 1.2, Math.atan2(shown.wind.y, shown.wind.x), "ZYX");
  }
  if (chase && !renderer.xr.isPresenting) {
    // behind and above the jumper, following its heading, looking at it
    const forward = new THREE.Vector3(1, 0, 0).applyQuaternion(body.quaternion).setZ(0).normalize();
    chaseOffset.copy(forward).multiplyScalar(-18).add(new THREE.Vector3(0, 0, 6));
    scene.attach(camera);
    camera.position.copy(body.position).add(chaseOffset);
    camera.up.set(0, 0, 1);
    camera.lookAt(body.position.clone().add(new THREE.Vector3(0, 0, 2)));
  } else {
    head.attach(camera);
    camera.position.set(0, 0, 0);
    camera.quaternion.setFromEuler(new THREE.Euler(look.pitch, look.yaw, 0, "YXZ"));
  }
  fitFog();
  renderer.render(scene, camera);
  drawHud(state);
  drawStatus(nowS);
  document.body.dataset.frames = String(Number(document.body.dataset.frames || 0) + 1);
  // for a front-end's tests and benchmarks: what this frame showed, when (performance.now's clock)
  const heading = new THREE.Euler().setFromQuaternion(body.quaternion, "ZYX").z;
  dispatchEvent(new CustomEvent("trainer-frame", { detail: { timeS: nowS, toggles: { ...toggles },
    applied: shown.applied, yawDeg: THREE.MathUtils.radToDeg(heading), phase: shown.phase,
    simTimeS: state ? state.t : null, data: document.body.dataset.data, xr: renderer.xr.isPresenting,
    viewYawDeg: viewYawDeg(), delayS: interpolationDelayS, held: state ? state.held : null,
    newestAgeS: newestArrival === null ? null : nowS - newestArrival } }));
});

// The ENU yaw the drawn view looked along [deg]: the camera's, which three.js sets to the headset's
// pose as it renders an immersive session.
const viewDirection = new THREE.Vector3();
function viewYawDeg() {
  camera.getWorldDirection(viewDirection);
  return THREE.MathUtils.radToDeg(Math.atan2(viewDirection.y, viewDirection.x));
}

// Haze as far as a clear day's view from the eye's height: at 1000 m the drop zone is clear and
// the horizon hazy; from the door at 4000 m the ground shows to the horizon, as it does to a jumper.
// The ground moves with the eye in whole cells, so its edge stays beyond the haze.
const eyeWorld = new THREE.Vector3();
function fitFog() {
  camera.getWorldPosition(eyeWorld);
  const heightM = Math.max(0, eyeWorld.z);
  scene.fog.near = 2000 + 3 * heightM;
  scene.fog.far = 9000 + 15 * heightM;
  ground.position.set(Math.round(eyeWorld.x / GROUND_CELL_M) * GROUND_CELL_M,
                      Math.round(eyeWorld.y / GROUND_CELL_M) * GROUND_CELL_M, 0);
}

addEventListener("resize", () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

// -- WebXR: the headset looks around by head tracking, the camera's pose within the head ------------
const vr = document.getElementById("vr");
if (navigator.xr) {
  navigator.xr.isSessionSupported("immersive-vr").then((supported) => {
    vr.disabled = !supported;
    vr.textContent = supported ? "Enter VR" : "VR not available";
  });
  vr.onclick = async () => {
    const session = await navigator.xr.requestSession("immersive-vr", { optionalFeatures: ["local-floor"] });
    await renderer.xr.setSession(session);
  };
} else {
  vr.disabled = true;
  vr.textContent = "VR not available (no WebXR)";
}
