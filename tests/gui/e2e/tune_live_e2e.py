#!/usr/bin/python3
"""colav-studio's Open tune… and live view, end to end as a person would: through the
accessibility tree (AT-SPI) with real X key and mouse events (xdotool), on the helpers of
studio_e2e.py.

Run it inside tests/gui/e2e/xvfb_session.sh:

  tests/gui/e2e/xvfb_session.sh /usr/bin/python3 tests/gui/e2e/tune_live_e2e.py \
      --studio build/bin/colav-studio [--artifacts DIR] [--only t,l]

Steps (each check is reported; a screenshot is saved after each step, and on every failure):
  t  File > Open tune…: the folder tests/gui/data/tune_barn typed into the file dialog, Return;
     the k_v box shows the tuned value (best.yaml's), the Tune panel's header says how it was
     found and its plot is on the screen; then a folder that is no tune's output: a message box
     naming it, k_v unchanged
  l  the Live view panel: a free port typed, "Serve live view" toggled on: the status says
     serving on ws://127.0.0.1:PORT and a WebSocket client (the handshake of
     foxglove.websocket.v1, by hand here) gets the serverInfo; toggled off: not serving, the
     port refuses connections
Exit status: 0 when every check passed, 1 otherwise (2: the studio could not be started).
"""

import base64
import json
import os
import socket
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import studio_e2e as e2e  # noqa: E402
from studio_e2e import (StepError, click, description, extents, find_all, key, log, name,  # noqa: E402
                        role, states, text_of, type_text, value_of, wait_for, PUSHABLE)

TUNE = os.path.join(e2e.SOURCE, "tests", "gui", "data", "tune_barn")


def best_k_v():
    with open(os.path.join(TUNE, "best.yaml")) as f:
        for line in f:
            if line.startswith("k_v:"):
                return float(line.split(":", 1)[1])
    raise SystemExit("tune_live_e2e: no k_v in best.yaml")


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def foxglove_server_info(port, timeout=5.0):
    """The first message a Foxglove WebSocket server sends (serverInfo), as JSON; raises on error."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        k = base64.b64encode(os.urandom(16)).decode()
        s.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                   f"Connection: Upgrade\r\nSec-WebSocket-Key: {k}\r\nSec-WebSocket-Version: 13\r\n"
                   "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n").encode())
        buf = b""
        while b"\r\n\r\n" not in buf:
            chunk = s.recv(4096)
            if not chunk:
                raise OSError("closed during the handshake")
            buf += chunk
        head, buf = buf.split(b"\r\n\r\n", 1)
        status = head.split(b"\r\n")[0]
        if b" 101 " not in status:
            raise OSError(f"no upgrade: {status!r}")
        if b"foxglove.websocket.v1" not in head:
            raise OSError("the subprotocol not agreed")

        def need(n):
            nonlocal buf
            while len(buf) < n:
                chunk = s.recv(65536)
                if not chunk:
                    raise OSError("closed before a whole frame")
                buf += chunk
        need(2)
        opcode, n = buf[0] & 0x0F, buf[1] & 0x7F
        at = 2
        if n == 126:
            need(4)
            n, at = int.from_bytes(buf[2:4], "big"), 4
        elif n == 127:
            need(10)
            n, at = int.from_bytes(buf[2:10], "big"), 10
        need(at + n)
        if opcode != 1:
            raise OSError(f"the first frame is not text (opcode {opcode})")
        return json.loads(buf[at:at + n].decode())
    finally:
        s.close()


class TuneLiveE2E(e2e.E2E):
    def _search(self, key_name):
        root = self.frame

        def one(pred, within=None):
            hits = find_all(within or root, pred)
            return hits[0] if hits else None
        named = {
            "tune_header": lambda a: role(a) == "label" and name(a) == "Tune header",
            "tune_summary": lambda a: role(a) == "label" and name(a) == "Tune summary",
            "tune_plot": lambda a: name(a) == "Tune plot",
            "live_toggle": lambda a: role(a) in PUSHABLE and name(a) == "Serve live view",
            "live_port": lambda a: role(a) == "spin button" and name(a) == "Live view port",
            "live_status": lambda a: role(a) == "label" and name(a) == "Live view status",
            "live_note": lambda a: role(a) == "label" and name(a) == "Live view note",
        }
        if key_name in named:
            a = one(named[key_name])
            return a, a is not None
        return super()._search(key_name)

    NAMES = {"k_v": "spin button 'k_v'", "status": "label 'Drive status'",
             "play": "tool-bar button 'Play'",
             "tune_header": "label 'Tune header'", "tune_plot": "chart 'Tune plot'",
             "live_toggle": "button 'Serve live view'", "live_port": "spin button 'Live view port'",
             "live_status": "label 'Live view status'", "live_note": "label 'Live view note'"}

    def step_names(self):
        log("names: the menu's and the panels' widgets, by role and accessible name")
        # The Tune panel is hidden until a tune is opened: its widgets are looked for in step t.
        missing = [what for k, what in self.NAMES.items()
                   if not k.startswith("tune_") and self.find(k, quiet=True, fresh=True) is None]
        self.check("names", "the live view's toggle, port, status and note, and k_v, found by name",
                   not missing, "missing: " + ", ".join(missing) if missing else "")
        note = text_of(self.find("live_note", quiet=True))
        self.check("names", "the live view's note says there is no authentication",
                   "NO authentication" in note and "127.0.0.1" in note, repr(note))

    def menu_item(self, menu_name, item_name):
        def top():
            for a in find_all(self.frame, lambda a: role(a) in ("menu", "menu item") and
                              name(a).replace("&", "") == menu_name):
                e = extents(a)
                if e and e[2] > 0 and e[3] > 0 and e[1] < 60:  # in the menu bar, at the top
                    return a
            return None
        menu = wait_for(top, 3)
        if menu is None:
            bars = find_all(self.frame, lambda a: role(a) == "menu bar")
            seen = [(role(c), name(c)) for b in bars for c in find_all(b, lambda c: True)][:12]
            raise StepError(f"no {menu_name} menu in the menu bar (saw {seen})")
        click(menu, f"the {menu_name} menu")

        def item():
            for a in find_all(menu, lambda a: role(a) == "menu item" and name(a) == item_name):
                e = extents(a)
                if "showing" in states(a) and e and e[2] > 0 and e[3] > 0:
                    return a
            return None
        it = wait_for(item, 3)
        if it is None:
            raise StepError(f"no {item_name!r} on the screen in the {menu_name} menu")
        click(it, f"{menu_name} > {item_name}")

    def dialog(self, title_start):
        def look():
            for a in find_all(self.app, lambda a: role(a) in ("dialog", "frame", "alert")):
                if name(a).startswith(title_start) and "showing" in states(a):
                    return a
            return None
        return wait_for(look, 5)

    def open_tune(self, folder):
        self.menu_item("File", "Open tune…")
        dlg = self.dialog("Open a tune")
        if dlg is None:
            raise StepError("the Open tune dialog did not show")
        log(f"    dialog {name(dlg)!r} at {extents(dlg)}")
        time.sleep(0.5)
        # The file name field has the focus: the whole path typed, Return.
        key("ctrl+a")
        type_text(folder)
        time.sleep(0.3)
        self.screenshot(f"t-dialog-{os.path.basename(folder)}")
        key("Return")
        gone = wait_for(lambda: "showing" not in states(dlg) or not role(dlg), 5)
        return bool(gone)

    def step_t(self):
        log("t: File > Open tune… with the BARN tune's folder typed into the dialog")
        want = best_k_v()
        box = self.find("k_v")
        before = value_of(box)
        log(f"    k_v before: {before!r}; best.yaml's: {want!r}")
        try:
            closed = self.open_tune(TUNE)
            self.check("t", "the dialog took the typed folder and closed", closed)
            got = wait_for(lambda: (lambda v: v if v is not None and abs(v - want) < 5e-4 else None)(
                value_of(self.find("k_v"))), 5)
            shown = text_of(self.find("k_v"))
            self.check("t", f"the k_v box shows the tuned value {want:.4f}", got is not None,
                       f"value {value_of(self.find('k_v'))!r}, text {shown!r}")
            header = self.find("tune_header", quiet=True, fresh=True)
            text = text_of(header)
            log(f"    Tune header: {text!r}")
            self.check("t", "the Tune panel shows best.yaml's header (how the set was found)",
                       text.startswith("Found by colav-sim tune") and "Reached: mean score 0.4999" in text,
                       repr(text[:120]))
            summary = text_of(self.find("tune_summary", quiet=True, fresh=True))
            log(f"    Tune summary: {summary!r}")
            plot = self.find("tune_plot", quiet=True, fresh=True)
            e = extents(plot) if plot else None
            self.check("t", "the Tune plot is on the screen", plot is not None and e and e[2] > 200 and e[3] > 100
                       and "showing" in states(plot), f"extents {e}")
            time.sleep(0.5)
            self.screenshot("t-tune-opened")
        except StepError as ex:
            self.check("t", "open the tune", False, str(ex))
        # A folder that is no tune's output: said, nothing changes.
        try:
            empty = tempfile.mkdtemp(prefix="not_a_tune.")
            self.open_tune(empty)
            box = self.dialog("Cannot open the tune")
            msg = ""
            if box is not None:
                msg = " ".join(text_of(a) for a in find_all(box, lambda a: role(a) == "label"))
            log(f"    message box: {msg!r}")
            self.screenshot("t-not-a-tune")
            self.check("t", "a folder without best.yaml: a message naming it",
                       box is not None and empty in msg and "no best.yaml" in msg, repr(msg))
            key("Return")
            wait_for(lambda: box is None or "showing" not in states(box), 3)
            v = value_of(self.find("k_v"))
            self.check("t", "and k_v keeps the tuned value", v is not None and abs(v - want) < 5e-4, repr(v))
            os.rmdir(empty)
        except StepError as ex:
            self.check("t", "a folder that is no tune's output", False, str(ex))

    def step_l(self):
        log("l: the Live view panel: a port typed, Serve live view on, a client, off")
        try:
            tab = next(iter(find_all(self.frame, lambda a: role(a) == "page tab" and name(a) == "Live view")), None)
            if tab is not None:
                click(tab, "the Live view tab")
            port = free_port()
            box = self.find("live_port", fresh=True)
            click(box, "the Live view port box")
            key("ctrl+a")
            type_text(str(port))
            key("Tab")
            self.check("l", f"port {port} typed", value_of(box) == port, repr(value_of(box)))
            toggle = self.find("live_toggle", fresh=True)
            click(toggle, "Serve live view")
            on = wait_for(lambda: "checked" in states(toggle), 3)
            status = wait_for(lambda: (lambda t: t if "Serving" in t else None)(text_of(self.find("live_status"))), 3) \
                or text_of(self.find("live_status"))
            log(f"    Live view status: {status!r}")
            self.check("l", "toggled on: checked, the status says serving on ws://127.0.0.1:PORT",
                       on and f"Serving ws://127.0.0.1:{port}" in status, repr(status))
            try:
                info = foxglove_server_info(port)
                log(f"    serverInfo: {json.dumps(info)[:200]}")
                self.check("l", "a client gets the serverInfo of foxglove.websocket.v1",
                           info.get("op") == "serverInfo" and str(info.get("name", "")).startswith("colav-studio")
                           and "clientPublish" in info.get("capabilities", []), repr(info)[:200])
            except OSError as ex:
                self.check("l", "a client gets the serverInfo of foxglove.websocket.v1", False, str(ex))
            self.press_play("l")
            time.sleep(1.0)
            self.screenshot("l-serving")
            click(toggle, "Serve live view (off)")
            off = wait_for(lambda: "checked" not in states(toggle), 3)
            status = text_of(self.find("live_status"))
            refused = False
            try:
                socket.create_connection(("127.0.0.1", port), timeout=2).close()
            except OSError:
                refused = True
            self.check("l", "toggled off: unchecked, not serving, the port refuses connections",
                       off and status == "Not serving" and refused, f"{status!r}, refused: {refused}")
            self.screenshot("l-stopped")
        except StepError as ex:
            self.check("l", "the live view", False, str(ex))

    def run(self):
        if not self.args.only:
            self.args.only = "names,t,l"
        return super().run()


def main():
    ap = e2e.argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--studio", default=os.path.join(e2e.SOURCE, "build", "bin", "colav-studio"))
    ap.add_argument("--robot", default="/bin/true", help=e2e.argparse.SUPPRESS)
    ap.add_argument("--artifacts")
    ap.add_argument("--only", help="comma-separated steps out of names,t,l")
    ap.add_argument("--time-limit", type=float, default=200)
    args = ap.parse_args()
    if not e2e.shutil.which("xdotool"):
        sys.exit("tune_live_e2e: no xdotool (Debian package xdotool)")
    if not os.environ.get("DISPLAY"):
        sys.exit("tune_live_e2e: no DISPLAY: run it inside tests/gui/e2e/xvfb_session.sh")
    try:
        e2e.pyatspi.setTimeout(5000, 15000)
    except Exception:  # noqa: BLE001
        pass
    t = TuneLiveE2E(args)
    e2e.signal.signal(e2e.signal.SIGALRM, lambda s, f: (_ for _ in ()).throw(SystemExit("out of time")))
    e2e.signal.alarm(int(args.time_limit))
    try:
        code = t.run()
    except SystemExit as ex:
        t.screenshot("zz-abort")
        t.stop(t.studio, "colav-studio")
        log(str(ex.code))
        passed = sum(1 for r in t.results if r[2])
        print(f"{passed} passed, {len(t.results) - passed + 1} failed", flush=True)
        code = 1
    sys.exit(code)


if __name__ == "__main__":
    main()
