// A figure, not a test: the latency from a scan to its arrival at a live-view client, over a
// whole drive. Starts PROGRAM ARGS... (colav-sim run SCENARIO --foxglove 0, or colav-robot
// SCENARIO --port 0 --foxglove 0), connects the official client (FoxgloveClient of
// @foxglove/ws-protocol over ws), subscribes to /scan and, for every scan, compares its log
// time (the drive's time, from the server's stamp_zero_unix_ns on the wall clock) with the wall
// clock when it arrives: both on this machine's clock. The first half second (the drive
// catching up after setting up) is left out. Runs until the server closes the connection (the
// drive ended) or SECONDS (default 30) passed; prints one JSON line.
// Usage: node measure_ws_latency.mjs [--seconds S] PROGRAM ARGS...
import { spawn } from "node:child_process";

const protocol = await import("@foxglove/ws-protocol");
const FoxgloveClient = protocol.FoxgloveClient ?? protocol.default.FoxgloveClient;
const { WebSocket } = await import("ws");

let args = process.argv.slice(2);
let seconds = 30;
if (args[0] === "--seconds") {
  seconds = Number(args[1]);
  args = args.slice(2);
}
const now = () => performance.timeOrigin + performance.now();
const child = spawn(args[0], args.slice(1), { stdio: ["ignore", "ignore", "pipe"] });
let stderr = "";
const url = await new Promise((resolve, reject) => {
  child.stderr.on("data", (d) => {
    stderr += d;
    const m = /live view on (ws:\/\/[^ ]+)/.exec(stderr);
    if (m) resolve(m[1]);
  });
  child.on("exit", () => reject(new Error(`${args[0]} ended before serving: ${stderr}`)));
});
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let info = null;
const samples = [];  // [log time ms since the epoch, arrival ms since the epoch]
let scanSub = -1;
client.on("serverInfo", (i) => { info = i; });
client.on("advertise", (channels) => {
  const scan = channels.find((c) => c.topic === "/scan");
  if (scan) scanSub = client.subscribe(scan.id);
});
client.on("message", ({ subscriptionId, timestamp }) => {
  if (subscriptionId !== scanSub) return;
  samples.push([Number(info.metadata.stamp_zero_unix_ns) / 1e6 + Number(timestamp) / 1e6, now()]);
});
const closed = new Promise((resolve) => client.on("close", resolve));
await Promise.race([closed, new Promise((r) => setTimeout(r, seconds * 1000))]);
child.kill("SIGTERM");
const t0 = samples.length > 0 ? samples[0][0] : 0;
const lat = samples.filter(([t]) => t - t0 >= 500).map(([t, a]) => a - t).sort((a, b) => a - b);
const q = (p) => lat[Math.min(lat.length - 1, Math.floor(p * lat.length))];
console.log(JSON.stringify({ program: args.join(" "), scans: lat.length, median_ms: q(0.5), p95_ms: q(0.95),
  max_ms: lat.at(-1), min_ms: lat[0] }));
process.exit(0);
