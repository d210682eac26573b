// The robot side's live view (colav-robot --foxglove) through the official client of the
// Foxglove WebSocket protocol (FoxgloveClient of @foxglove/ws-protocol over ws), with no operator
// on the link: it connects, lists the channels (the recording's, the foxglove.* ones with the
// official schemas of the pinned @foxglove/schemas), subscribes to /scan, /tf, /grid and
// /colav/cycle, decodes them (each valid by its channel's schema), counts scans over 2 s (the
// laser's 10 Hz) and their latency; then drives the robot as Foxglove's Teleop panel does: it
// advertises /cmd_vel and publishes a Twist (turn in place at 1 rad/s) at 20 Hz for 1.5 s, then
// stops. The cycles show the person's command taken (through Planner::limit), the robot turning
// in place, every command from 0.5 s after the last Twist zero and the robot standing; SIGTERM
// then stops colav-robot with exit status 0.
// Usage: node check_ws_robot.mjs COLAV_ROBOT SCENARIO. Exit 0: passed; 1: failed (why on stderr);
// 77: node_modules missing (skipped, unless CI=true).
import { spawn } from "node:child_process";
import { loadClient, publishTurn, requireModules, sleep } from "./ws_common.mjs";

requireModules("check_ws_robot", ["@foxglove/ws-protocol", "ws", "ajv", "@foxglove/schemas"]);
const { FoxgloveClient, WebSocket } = await loadClient();
const Ajv = (await import("ajv")).default;
const official = (await import("@foxglove/schemas/jsonschema.js")).default;

const [colavRobot, scenario] = process.argv.slice(2);
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };
const now = () => performance.timeOrigin + performance.now();  // ms since the epoch
const sortKeys = (v) => Array.isArray(v) ? v.map(sortKeys)
  : v && typeof v === "object" ? Object.fromEntries(Object.keys(v).sort().map((k) => [k, sortKeys(v[k])])) : v;
const sameJson = (a, b) => JSON.stringify(sortKeys(a)) === JSON.stringify(sortKeys(b));

const robot = spawn(colavRobot, [scenario, "--port", "0", "--foxglove", "0"], { stdio: ["ignore", "pipe", "pipe"] });
let stderr = "";
const exited = new Promise((resolve) => robot.on("exit", (code, signal) => resolve(code ?? signal)));
const url = await new Promise((resolve, reject) => {
  robot.stderr.on("data", (d) => {
    stderr += d;
    const m = /live view on (ws:\/\/[^ ]+)/.exec(stderr);
    if (m) resolve(m[1]);
  });
  robot.on("exit", () => reject(new Error(`colav-robot ended before serving: ${stderr}`)));
});
expect(/no authentication/.test(stderr), "no warning that the live view has no authentication");

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const ajv = new Ajv({ strict: false });
const text = new TextDecoder();
let info = null;
const subscriptions = new Map();  // subscription id -> channel
const validators = new Map();
const got = { "/scan": [], "/tf": [], "/grid": [], "/colav/cycle": [] };
let invalid = 0;
client.on("serverInfo", (i) => { info = i; });
const advertised = new Promise((resolve) => client.on("advertise", resolve));
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const c = subscriptions.get(subscriptionId);
  const arrival = now();
  const message = JSON.parse(text.decode(data));
  if (!validators.has(c.id)) validators.set(c.id, ajv.compile(JSON.parse(c.schema)));
  if (!validators.get(c.id)(message)) invalid += 1;
  got[c.topic].push({ arrival, log_time_ns: Number(timestamp), message });
});
client.on("error", (e) => problems.push(`client error: ${e.message ?? e}`));
const channels = await Promise.race([advertised, sleep(10000).then(() => { throw new Error("no advertise in 10 s"); })]);
expect(info?.capabilities?.includes("clientPublish"), "serverInfo without clientPublish");
const stampZero = Number(info?.metadata?.stamp_zero_unix_ns) / 1e6;  // ms since the epoch
const byTopic = new Map(channels.map((c) => [c.topic, c]));
console.log(`advertised: ${[...byTopic.keys()].sort().join(" ")}`);
for (const [topic, name] of [["/scan", "foxglove.LaserScan"], ["/tf", "foxglove.FrameTransforms"],
  ["/pose", "foxglove.PoseInFrame"], ["/grid", "foxglove.Grid"], ["/colav/scene", "foxglove.SceneUpdate"],
  ["/colav/plot", "colav.Plot"], ["/colav/cycle", "colav.Cycle"]]) {
  const c = byTopic.get(topic);
  expect(c !== undefined && c.schemaName === name, `${topic} not advertised as ${name}`);
  if (c && name.startsWith("foxglove.")) {
    expect(sameJson(JSON.parse(c.schema), official[name.slice("foxglove.".length)]),
      `${topic}: the schema is not the official ${name}`);
  }
}
for (const topic of Object.keys(got)) {
  const c = byTopic.get(topic);
  if (c) subscriptions.set(client.subscribe(c.id), c);
}

// The live channels at the laser's rate, over 2 s from the first scan.
const t0 = await Promise.race([
  new Promise((resolve) => {
    const poll = setInterval(() => { if (got["/scan"].length > 0) { clearInterval(poll); resolve(got["/scan"][0].arrival); } }, 5);
  }),
  sleep(10000).then(() => { throw new Error("no scan in 10 s"); })]);
await sleep(2000 - (now() - t0));
const scans = got["/scan"].filter((s) => s.arrival <= t0 + 2000);
const tfs = got["/tf"].filter((s) => s.arrival <= t0 + 2000);
const scanHz = (scans.length - 1) / 2, tfHz = (tfs.length - 1) / 2;
console.log(`in 2 s: ${scans.length} scans (${scanHz.toFixed(1)} Hz), ${tfs.length} transforms (${tfHz.toFixed(1)} Hz), ${got["/grid"].length} grids`);
expect(scanHz >= 5 && scanHz <= 15, `scans at ${scanHz} Hz, not about the laser's 10`);
expect(tfHz >= 5 && tfHz <= 15, `transforms at ${tfHz} Hz, not about 10`);
expect(got["/grid"].length > 0, "no grid from the robot's planner");
expect(scans.at(-1)?.message?.frame_id === "laser", "a scan not in the laser frame");
expect(tfs.at(-1)?.message?.transforms?.map((t) => `${t.parent_frame_id}>${t.child_frame_id}`).join() === "odom>base_link,base_link>laser",
  "a /tf without odom>base_link, base_link>laser");
const latencies = scans.map((s) => s.arrival - (stampZero + s.log_time_ns / 1e6)).slice(5).sort((a, b) => a - b);
const q = (p) => latencies[Math.min(latencies.length - 1, Math.floor(p * latencies.length))];
console.log(`latency scan stamp -> client: median ${q(0.5)?.toFixed(2)} ms, p95 ${q(0.95)?.toFixed(2)} ms (${latencies.length} scans)`);
// A sanity bound, not a figure: colav-robot's real-time loop lags the wall clock when the machine
// is starved (it runs a planner on every scan), and its scans then arrive that much later.
expect(Number.isFinite(q(0.5)) && q(0.5) > -5 && q(0.5) < 2000, `scans arrive ${q(0.5)} ms after their stamp: not live`);

// Teleop: turn in place at 1 rad/s for 1.5 s, then nothing.
const { first, last } = await publishTurn(client, now);
await sleep(1500);
client.close();
robot.kill("SIGTERM");
const code = await Promise.race([exited, sleep(10000).then(() => "timeout")]);
if (code === "timeout") robot.kill("SIGKILL");
expect(code === 0, `colav-robot ended with ${code} on SIGTERM: ${stderr}`);
expect(/live view: \d+ messages sent/.test(stderr), "no live view counts at the end");

// In the robot's time (its stamps): on a loaded machine the robot's real-time loop may lag the
// wall clock, so the cycles are told apart by what the robot took, not by the wall clock.
const cycles = got["/colav/cycle"].map((c) => c.message);
const driven = cycles.filter((c) => c.teleop_wanted !== undefined);
const lastDriven = driven.at(-1);
const during = driven.filter((c) => c.stamp >= driven[0].stamp + 0.5);
const after = lastDriven ? cycles.filter((c) => c.stamp > lastDriven.stamp) : [];
const end = cycles.at(-1);
console.log(`${cycles.length} cycles; ${driven.length} took the Twist, ${after.length} after the last that did`);
expect(during.length >= 3, "too few cycles while the Twists came");
for (const c of during) {
  expect(Math.abs(c.teleop_wanted.omega - 1.0) < 1e-9 && c.teleop_wanted.v === 0,
    `cycle at ${c.stamp} s: the Twist not the person's command (${JSON.stringify(c.teleop_wanted)})`);
  expect(c.command.omega > 0.5 && c.command.omega <= 1.0 + 1e-9 && Math.abs(c.command.v) < 1e-9,
    `cycle at ${c.stamp} s: command ${JSON.stringify(c.command)}, not turning in place`);
}
const turning = during.at(-1);
console.log(`turning: velocity ${JSON.stringify(turning?.velocity)}; at the end: ${JSON.stringify(end?.velocity)}`);
expect(turning && turning.velocity.omega > 0.7 && Math.abs(turning.velocity.v) < 0.2, "the robot not turning in place");
expect(after.length >= 3, "too few cycles after the Twists stopped");
for (const c of after) {
  expect(c.command.v === 0 && c.command.omega === 0,
    `cycle at ${c.stamp} s, after the last Twist: command ${JSON.stringify(c.command)}`);
}
// The last Twist reached the robot after the last cycle that took it and before the next scan:
// the stop is commanded at the first cycle after it, at most kTeleopHoldS (0.25 s) and a scan
// period (0.1 s) of robot time later.
const stopAt = after[0];
console.log(`stop commanded ${stopAt ? ((stopAt.stamp - lastDriven.stamp) * 1e3).toFixed(0) : "never"} ms (robot time) after the last cycle that took a Twist`);
expect(stopAt && stopAt.stamp - lastDriven.stamp <= 0.5, "the stop not commanded within 0.5 s of the last Twist");
expect(end && Math.abs(end.velocity.omega) < 0.05 && Math.abs(end.velocity.v) < 0.05, "the robot not standing at the end");
expect(invalid === 0, `${invalid} messages invalid by their channel's schema`);
console.log(stderr.trim());
if (problems.length > 0) {
  console.error(`check_ws_robot: FAILED\n  ${problems.join("\n  ")}`);
  process.exit(1);
}
console.log("check_ws_robot: passed");
process.exit(0);
