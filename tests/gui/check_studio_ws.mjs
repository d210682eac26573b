// The studio's live view (colav-studio --foxglove 0, as its "Serve live view" toggle does)
// through the official client of the Foxglove WebSocket protocol, FoxgloveClient of
// @foxglove/ws-protocol (tests/mcap/node_modules): the studio, offscreen, plays a drive; the
// client connects, lists the channels (the recording's, as colav-sim run --foxglove serves them),
// subscribes to /scan and /colav/cycle and receives scans at about the laser's rate; then it
// publishes a Twist on /cmd_vel (Foxglove's Teleop panel) for 1.5 s: the cycles carry it as the
// person's command and turn the robot in place, capped by the planner (Planner::limit); 0.5 s
// after the last Twist every cycle commands a stop.
// Usage: node check_studio_ws.mjs COLAV_STUDIO SCENARIO. Exit 0: passed; 1: failed (why on
// stderr); 77: node_modules missing (skipped, unless CI=true).
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync, chmodSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { loadClient, publishTurn, requireModules, sleep } from "../mcap/ws_common.mjs";

requireModules("check_studio_ws", ["@foxglove/ws-protocol", "ws"]);
const { FoxgloveClient, WebSocket } = await loadClient();

const [studio, scenario] = process.argv.slice(2);
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };
const now = () => performance.now();

const work = mkdtempSync(join(tmpdir(), "colav-studio-ws-"));
const runtime = join(work, "xdg");
writeFileSync(join(work, "play.txt"), "play\n");
const { mkdirSync } = await import("node:fs");
mkdirSync(runtime);
chmodSync(runtime, 0o700);
const child = spawn(studio, ["--scenario", scenario, "--no-record", "--foxglove", "0", "--script", join(work, "play.txt")], {
  stdio: ["ignore", "pipe", "pipe"],
  env: { ...process.env, QT_QPA_PLATFORM: "offscreen", XDG_RUNTIME_DIR: runtime },
});
let stderr = "";
// The studio ends on SIGTERM, as a desktop program must (SDL, which it uses for game pads, would
// otherwise catch the signal and leave it running).
const finish = async (code) => {
  const ended = new Promise((resolve) => {
    if (child.exitCode !== null || child.signalCode !== null) resolve(true);
    else child.once("exit", () => resolve(true));
  });
  child.kill("SIGTERM");
  if (!(await Promise.race([ended, sleep(5000).then(() => false)]))) {
    console.error("check_studio_ws: colav-studio still running 5 s after SIGTERM");
    child.kill("SIGKILL");
    code = 1;
  }
  rmSync(work, { recursive: true, force: true });
  process.exit(code);
};
const url = await Promise.race([
  new Promise((resolve, reject) => {
    child.stderr.on("data", (d) => {
      stderr += d;
      const m = /live view on (ws:\/\/[^ ]+)/.exec(stderr);
      if (m) resolve(m[1]);
    });
    child.on("exit", (code) => reject(new Error(`colav-studio ended (${code}) before serving: ${stderr}`)));
  }),
  sleep(20000).then(() => { throw new Error(`colav-studio not serving in 20 s: ${stderr}`); }),
]).catch((e) => { console.error(`check_studio_ws: ${e.message}`); return finish(1); });
console.log(`serving: ${url}`);
expect(url.startsWith("ws://127.0.0.1:"), `not on 127.0.0.1 only: ${url}`);

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let info = null;
const subscriptions = new Map();
const got = { "/scan": [], "/colav/cycle": [] };
client.on("serverInfo", (i) => { info = i; });
const advertised = new Promise((resolve) => client.on("advertise", resolve));
client.on("message", ({ subscriptionId, data }) => {
  const topic = subscriptions.get(subscriptionId);
  got[topic].push({ arrival: now(), message: JSON.parse(new TextDecoder().decode(data)) });
});
client.on("error", (e) => problems.push(`client error: ${e.message ?? e}`));
const channels = await Promise.race([advertised, sleep(10000).then(() => null)]);
if (!channels) {
  console.error("check_studio_ws: no advertise in 10 s");
  await finish(1);
}
const topics = channels.map((c) => c.topic).sort();
console.log(`server: ${info?.name}; advertised: ${topics.join(" ")}`);
expect(info?.name?.startsWith("colav-studio"), `serverInfo name ${info?.name}`);
expect(info?.capabilities?.includes("clientPublish"), "serverInfo without clientPublish");
for (const t of ["/scan", "/tf", "/pose", "/grid", "/colav/cycle", "/colav/plot", "/colav/params", "/colav/scenario"]) {
  expect(topics.includes(t), `${t} not advertised`);
}
const scanChannel = channels.find((c) => c.topic === "/scan");
expect(scanChannel?.schemaName === "foxglove.LaserScan", `/scan's schema ${scanChannel?.schemaName}`);
for (const topic of Object.keys(got)) {
  const c = channels.find((x) => x.topic === topic);
  if (c) subscriptions.set(client.subscribe(c.id), topic);
}

// Scans over 2 s from the first.
const start = now();
while (got["/scan"].length === 0 && now() - start < 10000) await sleep(10);
const t0 = got["/scan"][0]?.arrival ?? now();
await sleep(2000 - (now() - t0));
const scans = got["/scan"].filter((s) => s.arrival <= t0 + 2000);
const hz = (scans.length - 1) / 2;
console.log(`in 2 s: ${scans.length} scans (${hz.toFixed(1)} Hz)`);
expect(hz >= 7 && hz <= 12, `scans at ${hz} Hz, not about the laser's 10`);
const scan = scans.at(-1)?.message;
expect(scan?.frame_id === "laser" && scan?.ranges?.length > 0, "a scan without its frame or ranges");

// Teleop: a Twist turning in place for 1.5 s, then none.
const { first, last } = await publishTurn(client, now);
await sleep(1200);
client.close();

const cycles = got["/colav/cycle"];
const during = cycles.filter((c) => c.arrival > first + 1000 && c.arrival <= last);
const after = cycles.filter((c) => c.arrival > last + 500);
console.log(`${cycles.length} cycles; ${during.length} in the last 0.5 s of the Twists, ${after.length} from 0.5 s after them`);
expect(during.length >= 3, "too few cycles while the Twists came");
for (const { message: c } of during) {
  expect(c.teleop_wanted && Math.abs(c.teleop_wanted.omega - 1.0) < 1e-9 && c.teleop_wanted.v === 0,
    `cycle at ${c.stamp} s: the Twist not the person's command (${JSON.stringify(c.teleop_wanted)})`);
  expect(c.command.omega > 0.5 && c.command.omega <= 1.0 + 1e-9 && Math.abs(c.command.v) < 1e-9,
    `cycle at ${c.stamp} s: command ${JSON.stringify(c.command)}, not turning in place`);
}
const turning = during.at(-1)?.message;
console.log(`turning: velocity ${JSON.stringify(turning?.velocity)}`);
expect(turning && turning.velocity.omega > 0.5, "the robot not turning");
expect(after.length >= 3, "too few cycles after the Twists stopped");
for (const { message: c } of after) {
  expect(c.command.v === 0 && c.command.omega === 0, `cycle at ${c.stamp} s after the Twists: command ${JSON.stringify(c.command)}`);
}
const stopAt = cycles.find((c) => c.arrival > last && c.message.command.v === 0 && c.message.command.omega === 0);
console.log(`stop seen ${stopAt ? (stopAt.arrival - last).toFixed(0) : "never"} ms after the last Twist (its cycle's arrival)`);
expect(stopAt && stopAt.arrival - last <= 600, "the stop not seen within 0.6 s of the last Twist");
if (problems.length > 0) {
  console.error(`check_studio_ws: FAILED\n  ${problems.join("\n  ")}`);
  await finish(1);
}
console.log("check_studio_ws: passed");
await finish(0);
