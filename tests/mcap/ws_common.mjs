// What the live-view node tests share: the check that the npm modules are installed, the
// official client (FoxgloveClient of @foxglove/ws-protocol over ws), and the Teleop panel's
// gesture (a Twist turning in place at 1 rad/s, 20 Hz for 1.5 s, then none).
import { existsSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const modules = join(dirname(fileURLToPath(import.meta.url)), "node_modules");

/// Exits 77 (skipped; 1 under CI=true) when one of `names` is not in tests/mcap/node_modules.
export function requireModules(script, names) {
  for (const p of names) {
    if (!existsSync(join(modules, p))) {
      console.error(`${script}: tests/mcap/node_modules/${p} missing (bash .ci/setup installs it)`);
      process.exit(process.env.CI === "true" ? 1 : 77);
    }
  }
}

/// The official client and the WebSocket it runs over.
export async function loadClient() {
  const protocol = await import("@foxglove/ws-protocol");  // CommonJS: its exports on default
  const { WebSocket } = await import("ws");
  return { FoxgloveClient: protocol.FoxgloveClient ?? protocol.default.FoxgloveClient, WebSocket };
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/// Publishes the turn on /cmd_vel for 1.5 s by `now`'s clock; returns when the first and the
/// last Twist went out, on that clock.
export async function publishTurn(client, now) {
  const teleop = client.advertise({ topic: "/cmd_vel", encoding: "json", schemaName: "geometry_msgs/Twist" });
  const twist = new TextEncoder().encode(
    JSON.stringify({ linear: { x: 0, y: 0, z: 0 }, angular: { x: 0, y: 0, z: 1.0 } }));
  const first = now();
  let last = first;
  while (now() - first < 1500) {
    client.sendMessage(teleop, twist);
    last = now();
    await sleep(50);
  }
  return { first, last };
}
