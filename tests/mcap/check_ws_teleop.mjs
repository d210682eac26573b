// Driving the simulated robot from a live-view client, as Foxglove's Teleop panel does: the
// official client (FoxgloveClient of @foxglove/ws-protocol over ws) advertises /cmd_vel and
// publishes a Twist (turn in place at 1 rad/s) at 20 Hz for 1.5 s, then stops. The cycles on
// /colav/cycle show the person's command taken (through Planner::limit), the robot turning in
// place, and every command after 0.5 s without a Twist zero, the robot standing.
// Usage: node check_ws_teleop.mjs COLAV_SIM SCENARIO. Exit 0: passed; 1: failed; 77: skipped.
import { spawn } from "node:child_process";
import { loadClient, publishTurn, requireModules, sleep } from "./ws_common.mjs";

requireModules("check_ws_teleop", ["@foxglove/ws-protocol", "ws"]);
const { FoxgloveClient, WebSocket } = await loadClient();

const [colavSim, scenario] = process.argv.slice(2);
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };
const now = () => performance.timeOrigin + performance.now();

const sim = spawn(colavSim, ["run", scenario, "--foxglove", "0"], { stdio: ["ignore", "pipe", "pipe"] });
let stderr = "";
const url = await new Promise((resolve, reject) => {
  sim.stderr.on("data", (d) => {
    stderr += d;
    const m = /live view on (ws:\/\/[^ ]+)/.exec(stderr);
    if (m) resolve(m[1]);
  });
  sim.on("exit", () => reject(new Error(`colav-sim ended before serving: ${stderr}`)));
});
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let info = null;
const cycles = [];
client.on("serverInfo", (i) => { info = i; });
const advertised = new Promise((resolve) => client.on("advertise", resolve));
client.on("message", ({ data }) => cycles.push(JSON.parse(new TextDecoder().decode(data))));
client.on("error", (e) => problems.push(`client error: ${e.message ?? e}`));
const channels = await Promise.race([advertised, sleep(10000).then(() => { throw new Error("no advertise in 10 s"); })]);
expect(info?.capabilities?.includes("clientPublish"), "serverInfo without clientPublish");
expect(info?.supportedEncodings?.includes("json"), "serverInfo without the json encoding");
const stampZero = Number(info.metadata.stamp_zero_unix_ns) / 1e6;
client.subscribe(channels.find((c) => c.topic === "/colav/cycle").id);

const { first, last } = await publishTurn(client, now);
await sleep(1200);
client.close();
sim.kill();

const wall = (c) => stampZero + c.stamp * 1e3;
const during = cycles.filter((c) => wall(c) > first + 1000 && wall(c) <= last);
const after = cycles.filter((c) => wall(c) > last + 500);
const end = cycles.at(-1);
console.log(`${cycles.length} cycles; ${during.length} in the last 0.5 s of the Twists, ${after.length} from 0.5 s after them`);
expect(during.length >= 3, "too few cycles while the Twists came");
for (const c of during) {
  expect(c.teleop_wanted && Math.abs(c.teleop_wanted.omega - 1.0) < 1e-9 && c.teleop_wanted.v === 0,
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
    `cycle at ${c.stamp} s, ${(wall(c) - last).toFixed(0)} ms after the last Twist: command ${JSON.stringify(c.command)}`);
}
const stopAt = cycles.find((c) => wall(c) > last && c.command.v === 0 && c.command.omega === 0);
console.log(`stop commanded ${stopAt ? (wall(stopAt) - last).toFixed(0) : "never"} ms after the last Twist`);
expect(stopAt && wall(stopAt) - last <= 500, "the stop not commanded within 0.5 s of the last Twist");
expect(end && Math.abs(end.velocity.omega) < 0.1 && Math.abs(end.velocity.v) < 0.05, "the robot not standing at the end");
if (problems.length > 0) {
  console.error(`check_ws_teleop: FAILED\n  ${problems.join("\n  ")}`);
  process.exit(1);
}
console.log("check_ws_teleop: passed");
process.exit(0);
