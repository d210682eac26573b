// The live view (colav-sim run --foxglove) through the official client of the Foxglove WebSocket
// protocol, FoxgloveClient of @foxglove/ws-protocol, over ws: it connects, lists the channels
// (the recording's, with their JSON schemas, the foxglove.* ones the official ones of the pinned
// @foxglove/schemas), subscribes to /scan, /tf and the latched /colav/scenario, decodes the
// messages (JSON, each valid by its channel's schema), counts scans over 2 s (the laser's
// 10 Hz), measures the latency from a scan's stamp to its arrival, unsubscribes and sees the
// scans stop, and the program ends the drive with exit status 0.
// Usage: node check_ws.mjs COLAV_SIM SCENARIO. Exit 0: passed; 1: failed (why on stderr);
// 77: node_modules missing (skipped, unless CI=true).
import { spawn } from "node:child_process";
import { loadClient, requireModules } from "./ws_common.mjs";

requireModules("check_ws", ["@foxglove/ws-protocol", "ws", "ajv", "@foxglove/schemas"]);
const { FoxgloveClient, WebSocket } = await loadClient();
const Ajv = (await import("ajv")).default;
const official = (await import("@foxglove/schemas/jsonschema.js")).default;

const [colavSim, scenario] = process.argv.slice(2);
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };
const now = () => performance.timeOrigin + performance.now();  // ms since the epoch
const sortKeys = (v) => Array.isArray(v) ? v.map(sortKeys)
  : v && typeof v === "object" ? Object.fromEntries(Object.keys(v).sort().map((k) => [k, sortKeys(v[k])])) : v;
const sameJson = (a, b) => JSON.stringify(sortKeys(a)) === JSON.stringify(sortKeys(b));

const sim = spawn(colavSim, ["run", scenario, "--foxglove", "0"], { stdio: ["ignore", "pipe", "pipe"] });
let stderr = "";
const exited = new Promise((resolve) => sim.on("exit", (code) => resolve(code)));
const url = await new Promise((resolve, reject) => {
  sim.stderr.on("data", (d) => {
    stderr += d;
    const m = /live view on (ws:\/\/[^ ]+)/.exec(stderr);
    if (m) resolve(m[1]);
  });
  sim.on("exit", () => reject(new Error(`colav-sim ended before serving: ${stderr}`)));
});

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const ajv = new Ajv({ strict: false });
const text = new TextDecoder();
let info = null;
const channels = new Map();  // id -> channel
const subscriptions = new Map();  // subscription id -> channel
const validators = new Map();
const got = { "/scan": [], "/tf": [], "/colav/scenario": [] };
const times = [];
let invalid = 0;

client.on("serverInfo", (i) => { info = i; });
client.on("time", (t) => times.push(Number(t.timestamp)));
const advertised = new Promise((resolve) => client.on("advertise", (list) => {
  for (const c of list) channels.set(c.id, c);
  resolve();
}));
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const c = subscriptions.get(subscriptionId);
  const arrival = now();
  const message = JSON.parse(text.decode(data));
  if (!validators.has(c.id)) validators.set(c.id, ajv.compile(JSON.parse(c.schema)));
  if (!validators.get(c.id)(message)) invalid += 1;
  got[c.topic].push({ arrival, log_time_ns: Number(timestamp), message });
});
client.on("error", (e) => problems.push(`client error: ${e.message ?? e}`));

await Promise.race([advertised, new Promise((_, reject) => setTimeout(() => reject(new Error("no advertise in 10 s")), 10000))]);
expect(info !== null, "no serverInfo");
expect(info?.capabilities?.includes("time"), "serverInfo without the time capability");
const stampZero = Number(info?.metadata?.stamp_zero_unix_ns) / 1e6;  // ms since the epoch
const byTopic = new Map([...channels.values()].map((c) => [c.topic, c]));
const topics = [...byTopic.keys()].sort();
console.log(`advertised: ${topics.join(" ")}`);
for (const [topic, name] of [["/scan", "foxglove.LaserScan"], ["/tf", "foxglove.FrameTransforms"],
  ["/pose", "foxglove.PoseInFrame"], ["/grid", "foxglove.Grid"], ["/colav/scene", "foxglove.SceneUpdate"],
  ["/colav/plot", "colav.Plot"], ["/colav/cycle", "colav.Cycle"], ["/colav/params", "colav.Params"],
  ["/colav/scenario", "colav.Scenario"], ["/colav/laser_geometry", "colav.LaserGeometry"],
  ["/colav/report", "colav.RunReport"]]) {
  const c = byTopic.get(topic);
  expect(c !== undefined, `${topic} not advertised`);
  if (!c) continue;
  expect(c.schemaName === name, `${topic}: schemaName ${c.schemaName}, not ${name}`);
  expect(c.encoding === "json" && c.schemaEncoding === "jsonschema", `${topic}: encoding ${c.encoding}/${c.schemaEncoding}`);
  if (name.startsWith("foxglove.")) {
    expect(sameJson(JSON.parse(c.schema), official[name.slice("foxglove.".length)]),
      `${topic}: the schema is not the official ${name}`);
  }
}

for (const topic of Object.keys(got)) {
  const c = byTopic.get(topic);
  if (c) subscriptions.set(client.subscribe(c.id), c);
}
// 2 s from the first scan.
const t0 = await new Promise((resolve) => {
  const poll = setInterval(() => { if (got["/scan"].length > 0) { clearInterval(poll); resolve(got["/scan"][0].arrival); } }, 5);
});
await new Promise((r) => setTimeout(r, 2000 - (now() - t0)));
const scans = got["/scan"].filter((s) => s.arrival <= t0 + 2000);
const tfs = got["/tf"].filter((s) => s.arrival <= t0 + 2000);
const scanHz = (scans.length - 1) / 2;  // intervals in the 2 s
const tfHz = (tfs.length - 1) / 2;
console.log(`in 2 s: ${scans.length} scans (${scanHz.toFixed(1)} Hz), ${tfs.length} transforms (${tfHz.toFixed(1)} Hz)`);
expect(scanHz >= 8 && scanHz <= 12, `scans at ${scanHz} Hz, not about the laser's 10`);
expect(tfHz >= 8 && tfHz <= 12, `transforms at ${tfHz} Hz, not about 10`);
expect(got["/colav/scenario"].length === 1 && got["/colav/scenario"][0].message.name === "empty_room",
  "the latched /colav/scenario not received once on subscribing");
const scan = scans.at(-1)?.message;
expect(scan?.frame_id === "laser" && scan?.ranges?.length === 720, "a scan not in laser with its 720 ranges");
const tf = tfs.at(-1)?.message;
expect(tf?.transforms?.map((t) => `${t.parent_frame_id}>${t.child_frame_id}`).join() === "odom>base_link,base_link>laser",
  "a /tf without odom>base_link, base_link>laser");
expect(invalid === 0, `${invalid} messages invalid by their channel's schema`);
for (const s of scans) {
  const stamp = s.message.timestamp.sec * 1e9 + s.message.timestamp.nsec;
  expect(Math.abs(stamp - s.log_time_ns) < 1e3, "a scan whose log time is not its stamp");
}
expect(times.length > 0 && times.every((t, i) => i === 0 || t >= times[i - 1]), "no time messages, or time going back");

// Latency: from the scan's stamp (the drive's time, paced to the wall clock from
// stamp_zero_unix_ns on) to its arrival here. The first half second is the drive catching up
// with the wall clock after setting up, and left out.
const latencies = scans.map((s) => s.arrival - (stampZero + s.log_time_ns / 1e6)).slice(5).sort((a, b) => a - b);
const q = (p) => latencies[Math.min(latencies.length - 1, Math.floor(p * latencies.length))];
const latency = { median_ms: q(0.5), p95_ms: q(0.95), max_ms: latencies.at(-1), n: latencies.length };
console.log(`latency scan stamp -> client: median ${latency.median_ms.toFixed(2)} ms, p95 ${latency.p95_ms.toFixed(2)} ms, max ${latency.max_ms.toFixed(2)} ms (${latency.n} scans)`);
expect(Number.isFinite(latency.median_ms) && latency.median_ms > -5 && latency.median_ms < 500,
  `scans arrive ${latency.median_ms} ms after their stamp: not live`);

// Unsubscribed, the scans stop (after those already on their way).
for (const [id, c] of subscriptions) if (c.topic === "/scan") client.unsubscribe(id);
await new Promise((r) => setTimeout(r, 300));
const before = got["/scan"].length;
await new Promise((r) => setTimeout(r, 500));
expect(got["/scan"].length === before, `${got["/scan"].length - before} scans after unsubscribing`);
let ended = false;
exited.then(() => { ended = true; });
await new Promise((r) => setImmediate(r));
expect(ended || got["/tf"].length > tfs.length, "transforms stopped too");
client.close();

const code = await Promise.race([exited, new Promise((r) => setTimeout(() => r("timeout"), 20000).unref())]);
if (code === "timeout") sim.kill();
expect(code === 0, `colav-sim ended with ${code}: ${stderr}`);
console.log(stderr.trim());
if (problems.length > 0) {
  console.error(`check_ws: FAILED\n  ${problems.join("\n  ")}`);
  process.exit(1);
}
console.log("check_ws: passed");
process.exit(0);
