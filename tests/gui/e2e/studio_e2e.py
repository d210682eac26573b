#!/usr/bin/python3
"""colav-studio end to end, as a person would: through the accessibility tree (AT-SPI) with real
X key and mouse events (xdotool).

Run it inside tests/gui/e2e/xvfb_session.sh (an X display, a window manager, the AT-SPI bus):

  tests/gui/e2e/xvfb_session.sh /usr/bin/python3 tests/gui/e2e/studio_e2e.py \
      --studio build/bin/colav-studio --robot build/bin/colav-robot [--artifacts DIR] [--only a,b]

Steps (each check is reported; a failed check saves a screenshot and the run goes on where it
can):
  names  every widget the steps use is found by role and accessible name
  a      parameter typing: k_v = 0.3 and l_sec = 0.15 by select-all, typing and Return; and by Tab
  b      drive: Play; the Drive status says "driving" and t advances
  c      emergency stop: latched 10 s (status EMERGENCY STOP, the robot still), then released: the
         drive goes on
  d      UDP robot: colav-robot on a free port, selected, addressed and connected in the Robot
         panel; Play; driving, t advances, "in control", no "link quiet" warning
Exit status: 0 when every check passed, 1 otherwise (2: the studio could not be started or found).
The last line says "N passed, M failed".

Qt 6.4 over AT-SPI, as this script relies on it (found out with this Qt):
  - QLabel: role "label"; its name is its text, or its accessibleName when one is set, and then
    the text is nowhere (no Text interface) unless accessibleDescription carries it. So a named
    label is read from its description (the Text interface is used first, should Qt add it).
  - QDoubleSpinBox/QSpinBox: role "spin button", interfaces Value (currentValue: the number) and
    Text (the shown text with its suffix, "0.5000 s/m"); its name is accessibleName, else a
    QLabel buddy's text (QFormLayout::addRow(QString, QWidget*) sets one), else empty.
  - A checkable QAction's QToolButton on a QToolBar: role "check box", name = the action's text
    (it follows setText, "Play" -> "Pause"), state "checked" while checked, action "Toggle".
  - QComboBox (not editable): role "combo box"; on Linux its name is always the current item's
    text (accessibleName is ignored); its own name comes through the labelled-by relation of its
    buddy label. Choosing an item with real events: click it (the popup opens and its list items
    get real extents), click the item. The description is the accessibleDescription (else the
    tooltip).
"""

import argparse
import ctypes
import ctypes.util
import os
import re
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib

try:
    import pyatspi
except ImportError:  # pragma: no cover
    sys.exit("studio_e2e: no pyatspi (Debian package python3-pyatspi); run with /usr/bin/python3")

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
SCENARIO = os.path.join(SOURCE, "resources", "scenarios", "office.yaml")

# The accessible names the steps look for, and what the studio showed before they were set (the
# fallbacks keep the other checks going; the "names" check fails while one is used).
PUSHABLE = ("push button", "toggle button", "check box")


def log(msg):
    print(msg, flush=True)


# ---- screenshots, without ImageMagick: Xlib's XGetImage through ctypes, PNG through zlib --------
class _XImage(ctypes.Structure):
    _fields_ = [("width", ctypes.c_int), ("height", ctypes.c_int), ("xoffset", ctypes.c_int),
                ("format", ctypes.c_int), ("data", ctypes.POINTER(ctypes.c_ubyte)),
                ("byte_order", ctypes.c_int), ("bitmap_unit", ctypes.c_int),
                ("bitmap_bit_order", ctypes.c_int), ("bitmap_pad", ctypes.c_int),
                ("depth", ctypes.c_int), ("bytes_per_line", ctypes.c_int),
                ("bits_per_pixel", ctypes.c_int), ("red_mask", ctypes.c_ulong),
                ("green_mask", ctypes.c_ulong), ("blue_mask", ctypes.c_ulong)]


class _XWindowAttributes(ctypes.Structure):
    _fields_ = [("x", ctypes.c_int), ("y", ctypes.c_int), ("width", ctypes.c_int),
                ("height", ctypes.c_int), ("rest", ctypes.c_byte * 512)]


class Screen:
    """The X root as RGB rows, for screenshots."""

    def __init__(self):
        self.x11 = None
        name = ctypes.util.find_library("X11")
        if not name:
            return
        try:
            x11 = ctypes.cdll.LoadLibrary(name)
        except OSError:
            return
        x11.XOpenDisplay.restype = ctypes.c_void_p
        x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        x11.XDefaultRootWindow.restype = ctypes.c_ulong
        x11.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
        x11.XGetWindowAttributes.argtypes = [ctypes.c_void_p, ctypes.c_ulong,
                                             ctypes.POINTER(_XWindowAttributes)]
        x11.XGetImage.restype = ctypes.POINTER(_XImage)
        x11.XGetImage.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_int,
                                  ctypes.c_uint, ctypes.c_uint, ctypes.c_ulong, ctypes.c_int]
        x11.XDestroyImage = None  # a macro; XFree on the data and the struct instead
        x11.XFree.argtypes = [ctypes.c_void_p]
        self.dpy = x11.XOpenDisplay(None)
        if not self.dpy:
            return
        self.root = x11.XDefaultRootWindow(self.dpy)
        attrs = _XWindowAttributes()
        x11.XGetWindowAttributes(self.dpy, self.root, ctypes.byref(attrs))
        self.width, self.height = attrs.width, attrs.height
        self.x11 = x11

    def grab(self, x=0, y=0, w=None, h=None):
        """(width, height, bytes RGB) of a region of the root, clipped to it; None if unavailable."""
        if not self.x11:
            return None
        w = self.width - x if w is None else w
        h = self.height - y if h is None else h
        x0, y0 = max(0, x), max(0, y)
        x1, y1 = min(self.width, x + w), min(self.height, y + h)
        if x1 <= x0 or y1 <= y0:
            return None
        img = self.x11.XGetImage(self.dpy, self.root, x0, y0, x1 - x0, y1 - y0, 0xFFFFFFFF, 2)
        if not img:
            return None
        im = img.contents
        if im.bits_per_pixel != 32:
            self.x11.XFree(im.data)
            self.x11.XFree(img)
            return None
        raw = ctypes.string_at(im.data, im.bytes_per_line * im.height)
        rows = []
        for r in range(im.height):
            line = raw[r * im.bytes_per_line: r * im.bytes_per_line + 4 * im.width]
            # BGRX in memory (little-endian, 24-bit TrueColor) -> RGB
            b, g, rr = line[0::4], line[1::4], line[2::4]
            rgb = bytearray(3 * im.width)
            rgb[0::3], rgb[1::3], rgb[2::3] = rr, g, b
            rows.append(bytes(rgb))
        width, height = im.width, im.height
        self.x11.XFree(im.data)
        self.x11.XFree(img)
        return width, height, rows

    def save_png(self, path):
        shot = self.grab()
        if shot is None:
            if shutil.which("import"):
                return subprocess.run(["import", "-window", "root", path], timeout=20,
                                      capture_output=True).returncode == 0
            return False
        w, h, rows = shot
        raw = b"".join(b"\x00" + r for r in rows)

        def chunk(kind, data):
            c = struct.pack(">I", len(data)) + kind + data
            return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
               + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
        with open(path, "wb") as f:
            f.write(png)
        return True


# ---- the accessibility tree --------------------------------------------------------------------
def states(acc):
    try:
        return {pyatspi.stateToString(s) for s in acc.getState().getStates()}
    except Exception:  # noqa: BLE001 - a widget gone
        return set()


def role(acc):
    try:
        return acc.getRoleName()
    except Exception:  # noqa: BLE001
        return ""


def name(acc):
    try:
        return acc.name or ""
    except Exception:  # noqa: BLE001
        return ""


def description(acc):
    try:
        return acc.description or ""
    except Exception:  # noqa: BLE001
        return ""


def extents(acc):
    try:
        e = acc.queryComponent().getExtents(pyatspi.DESKTOP_COORDS)
        return e.x, e.y, e.width, e.height
    except Exception:  # noqa: BLE001
        return None


def interfaces(acc):
    try:
        return set(pyatspi.listInterfaces(acc))
    except Exception:  # noqa: BLE001
        return set()


def labelled_by(acc):
    """The names of the labels that label `acc` (its buddy QLabel)."""
    out = []
    try:
        for rel in acc.getRelationSet():
            if rel.getRelationType() == pyatspi.RELATION_LABELLED_BY:
                for i in range(rel.getNTargets()):
                    out.append(name(rel.getTarget(i)))
    except Exception:  # noqa: BLE001
        pass
    return out


def text_of(acc):
    """What a widget shows: the Text interface if it has one, else (a named QLabel, Qt 6.4) its
    description, else its name (an unnamed QLabel's name is its text)."""
    if acc is None:
        return ""
    if "Text" in interfaces(acc):
        try:
            return acc.queryText().getText(0, -1)
        except Exception:  # noqa: BLE001
            pass
    if role(acc) == "label" and getattr(acc, "_e2e_named", False):
        return description(acc)
    return name(acc)


def value_of(acc):
    """A spin box's number: the Value interface, else the number at the start of its text."""
    if "Value" in interfaces(acc):
        try:
            return acc.queryValue().currentValue
        except Exception:  # noqa: BLE001
            pass
    m = re.match(r"\s*(-?[0-9]+(?:\.[0-9]*)?)", text_of(acc))
    return float(m.group(1)) if m else None


def walk(acc, depth=0, limit=40):
    if acc is None or depth > limit:
        return
    yield acc
    try:
        n = acc.childCount
    except Exception:  # noqa: BLE001
        return
    for i in range(n):
        try:
            c = acc.getChildAtIndex(i)
        except Exception:  # noqa: BLE001
            continue
        if c is not None:
            yield from walk(c, depth + 1, limit)


def find_all(root, pred):
    return [a for a in walk(root) if pred(a)]


# ---- input: real X events ----------------------------------------------------------------------
def xdo(*args):
    subprocess.run(["xdotool", *args], timeout=20, check=False)


def click(acc, what):
    ext = extents(acc)
    if not ext or ext[2] <= 0 or ext[3] <= 0:
        raise StepError(f"{what}: no extents on screen to click ({ext})")
    x, y = ext[0] + ext[2] // 2, ext[1] + ext[3] // 2
    if not (0 <= x < 1400 * 4 and 0 <= y < 900 * 4):
        raise StepError(f"{what}: its centre ({x}, {y}) is off the screen")
    log(f"    click {what} at ({x}, {y})")
    xdo("mousemove", "--sync", str(x), str(y))
    time.sleep(0.05)
    xdo("click", "1")
    time.sleep(0.25)


def key(*keys):
    log(f"    key {' '.join(keys)}")
    xdo("key", "--clearmodifiers", "--delay", "60", *keys)
    time.sleep(0.2)


def type_text(text):
    log(f"    type {text!r}")
    xdo("type", "--clearmodifiers", "--delay", "90", text)
    time.sleep(0.2)


class StepError(Exception):
    pass


def wait_for(pred, timeout, interval=0.2):
    """pred()'s first true value within `timeout` seconds, else the last value."""
    end = time.monotonic() + timeout
    v = None
    while True:
        try:
            v = pred()
        except Exception:  # noqa: BLE001 - a widget replaced under us: try again
            v = None
        if v or time.monotonic() >= end:
            return v
        time.sleep(interval)


T_RE = re.compile(r"\bt = (-?[0-9]+(?:\.[0-9]+)?) s\b")
V_RE = re.compile(r"\bv = (-?[0-9]+(?:\.[0-9]+)?) m/s")
POSE_RE = re.compile(r"\bx = (-?[0-9]+(?:\.[0-9]+)?) m,? +y = (-?[0-9]+(?:\.[0-9]+)?) m")


def t_of(text):
    m = T_RE.search(text or "")
    return float(m.group(1)) if m else None


# ---- the run -----------------------------------------------------------------------------------
class E2E:
    def __init__(self, args):
        self.args = args
        self.artifacts = args.artifacts or tempfile.mkdtemp(prefix="studio_e2e.")
        os.makedirs(self.artifacts, exist_ok=True)
        self.results = []
        self.screen = Screen()
        self.studio = None
        self.robot = None
        self.app = None
        self.frame = None
        self.fallbacks = []  # names found only the old way
        self.cache = {}

    # -- bookkeeping
    def check(self, step, what, ok, detail=""):
        self.results.append((step, what, bool(ok)))
        log(f"  [{'PASS' if ok else 'FAIL'}] {step}: {what}{' — ' + detail if detail else ''}")
        if not ok:
            self.screenshot(f"{len(self.results):02d}-{step}")
        return bool(ok)

    def screenshot(self, tag):
        path = os.path.join(self.artifacts, re.sub(r"[^A-Za-z0-9_.-]+", "_", tag) + ".png")
        try:
            ok = self.screen.save_png(path)
        except Exception as e:  # noqa: BLE001
            ok = False
            log(f"    (screenshot failed: {e})")
        if ok:
            log(f"    screenshot: {path}")

    # -- processes
    def start_studio(self):
        env = dict(os.environ)
        env.setdefault("SDL_NO_SIGNAL_HANDLERS", "1")
        env["QT_LINUX_ACCESSIBILITY_ALWAYS_ON"] = "1"
        env.setdefault("QT_QPA_PLATFORM", "xcb")
        env["COLAV_RECORD_DIR"] = os.path.join(self.artifacts, "recordings")
        cmd = [self.args.studio, "--scenario", SCENARIO, "--no-record"]
        log(f"start: {' '.join(cmd)} (cwd {SOURCE})")
        self.studio_log = open(os.path.join(self.artifacts, "studio.log"), "w")
        self.studio = subprocess.Popen(cmd, cwd=SOURCE, env=env, stdout=self.studio_log,
                                       stderr=subprocess.STDOUT, start_new_session=True)

    def find_app(self, timeout=40):
        pid = self.studio.pid

        def look():
            if self.studio.poll() is not None:
                raise SystemExit(f"studio_e2e: the studio exited with {self.studio.returncode} "
                                 f"(see {self.studio_log.name})")
            desktop = pyatspi.Registry.getDesktop(0)
            for i in range(desktop.childCount):
                a = desktop.getChildAtIndex(i)
                if a is None:
                    continue
                try:
                    if a.get_process_id() != pid:
                        continue
                except Exception:  # noqa: BLE001
                    if name(a) != "colav-studio":
                        continue
                for j in range(a.childCount):
                    f = a.getChildAtIndex(j)
                    if role(f) == "frame" and "showing" in states(f) and name(f).startswith("colav"):
                        return a, f
            return None
        found = wait_for(lambda: look(), timeout, 0.5)
        if not found:
            return False
        self.app, self.frame = found
        log(f"found the studio's window in the AT-SPI desktop: {name(self.frame)!r} at "
            f"{extents(self.frame)}")
        # Let it lay itself out and draw the first cycle.
        wait_for(lambda: self.find("status", quiet=True), 10, 0.5)
        return True

    def start_robot(self):
        cmd = [self.args.robot, SCENARIO, "--port", "0"]
        log(f"start: {' '.join(cmd)}")
        self.robot = subprocess.Popen(cmd, cwd=SOURCE, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, start_new_session=True)
        end = time.monotonic() + 15
        buf = b""
        while time.monotonic() < end and b"\n" not in buf:
            r, _, _ = select.select([self.robot.stdout], [], [], 0.5)
            if r:
                chunk = os.read(self.robot.stdout.fileno(), 4096)
                if not chunk:
                    break
                buf += chunk
        line = buf.decode(errors="replace").splitlines()[0] if buf else ""
        m = re.match(r"port (\d+)", line)
        if not m:
            raise StepError(f"colav-robot did not print 'port N' within 15 s (got {line!r})")
        log(f"    colav-robot: {line}")
        return int(m.group(1))

    def stop(self, proc, what):
        if proc is None or proc.poll() is not None:
            return
        for sig, grace in ((signal.SIGTERM, 5), (signal.SIGKILL, 5)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                return
            try:
                proc.wait(grace)
                log(f"stopped {what} ({'SIGTERM' if sig == signal.SIGTERM else 'SIGKILL'})")
                return
            except subprocess.TimeoutExpired:
                continue

    # -- widgets
    def _search(self, key):
        """(accessible, found the new way?) for one of the widgets the steps use."""
        root = self.frame
        tool_bar = lambda: next(iter(find_all(root, lambda a: role(a) == "tool bar")), None)
        robot_dock = lambda: next(iter(find_all(
            root, lambda a: role(a) == "frame" and name(a) == "Robot")), None)

        def one(pred, within=None):
            hits = find_all(within or root, pred)
            return hits[0] if hits else None

        if key in ("k_v", "l_sec"):
            a = one(lambda a: role(a) == "spin button" and name(a) == key)
            if a:
                return a, True
            # Before: the unnamed box whose tooltip (the description) starts with <b>NAME</b>.
            return one(lambda a: role(a) == "spin button" and
                       description(a).startswith(f"<b>{key}</b>")), False
        if key == "play":
            a = one(lambda a: role(a) in PUSHABLE and name(a) == "Play")
            if a:
                return a, True
            return one(lambda a: role(a) in PUSHABLE and name(a) == "Pause", tool_bar()), False
        if key == "estop":
            a = one(lambda a: role(a) in PUSHABLE and name(a) == "Emergency stop", tool_bar())
            if a:
                return a, True
            a = one(lambda a: role(a) in PUSHABLE and name(a) == "Emergency stop")
            if a:
                return a, True
            return one(lambda a: role(a) in PUSHABLE and name(a).startswith("EMERGENCY STOP"),
                       tool_bar()), False
        if key == "release":
            a = one(lambda a: role(a) in PUSHABLE and name(a) == "Release emergency stop")
            if a:
                return a, True
            return one(lambda a: role(a) in PUSHABLE and name(a).startswith("Release")), False
        if key == "status":
            a = one(lambda a: role(a) == "label" and name(a) == "Drive status")
            if a:
                return a, True
            bar = one(lambda a: role(a) == "status bar")
            return (one(lambda a: role(a) == "label" and T_RE.search(name(a)), bar)
                    if bar else None), False
        if key == "map":
            a = one(lambda a: name(a) == "Map" and role(a) != "menu item")
            if a:
                return a, True
            # Before: the big unnamed focusable filler in the middle of the window.
            fillers = [a for a in find_all(root, lambda a: role(a) == "filler" and not name(a)
                                           and "focusable" in states(a))]
            fillers.sort(key=lambda a: -(extents(a) or (0, 0, 0, 0))[2] *
                         (extents(a) or (0, 0, 0, 0))[3])
            return (fillers[0] if fillers else None), False
        if key == "backend":
            combos = find_all(root, lambda a: role(a) == "combo box")
            for a in combos:
                if "Robot backend" in (name(a), description(a)) or "Robot backend" in labelled_by(a):
                    return a, True
            dock = robot_dock()
            for a in combos:
                if "Robot" in labelled_by(a) or (dock and name(a) in ("simulator", "UDP robot")
                                                 and a in find_all(dock, lambda b: True)):
                    return a, False
            return None, False
        if key == "address":
            a = one(lambda a: role(a) in ("text", "entry") and name(a) == "Robot address")
            if a:
                return a, True
            return one(lambda a: role(a) in ("text", "entry") and name(a) == "Address"), False
        if key == "port":
            a = one(lambda a: role(a) == "spin button" and name(a) == "Robot port")
            if a:
                return a, True
            return one(lambda a: role(a) == "spin button" and name(a) == "Port"), False
        if key == "connect":
            a = one(lambda a: role(a) in PUSHABLE and name(a) == "Connect")
            return a, a is not None
        if key in ("robot_status", "robot_warning"):
            wanted = "Robot status" if key == "robot_status" else "Robot warning"
            a = one(lambda a: role(a) == "label" and name(a) == wanted)
            if a:
                return a, True
            # Before: the Robot panel's two labels under the form (not a field's buddy).
            dock = robot_dock()
            if not dock:
                return None, False
            connect = one(lambda a: role(a) in PUSHABLE and name(a) in ("Connect", "Disconnect"),
                          dock)
            below = (extents(connect) or (0, 0, 0, 0))[1] + 1 if connect else 0
            labels = [a for a in find_all(dock, lambda a: role(a) == "label")
                      if (extents(a) or (0, -1, 0, 0))[1] > below]
            i = 0 if key == "robot_status" else 1
            return (labels[i] if len(labels) > i else None), False
        raise KeyError(key)

    NAMES = {"k_v": "spin button 'k_v'", "l_sec": "spin button 'l_sec'",
             "play": "tool-bar button 'Play'", "estop": "tool-bar button 'Emergency stop'",
             "release": "button 'Release emergency stop'", "status": "label 'Drive status'",
             "backend": "combo box 'Robot backend'", "address": "text 'Robot address'",
             "port": "spin button 'Robot port'", "connect": "button 'Connect'",
             "robot_status": "label 'Robot status'", "robot_warning": "label 'Robot warning'"}

    def find(self, key, quiet=False, fresh=False):
        a = None if fresh else self.cache.get(key)
        if a is not None and role(a):
            return a
        a, named = self._search(key)
        if a is not None:
            a._e2e_named = named
            self.cache[key] = a
            if not named and key not in self.fallbacks and key in self.NAMES:
                self.fallbacks.append(key)
        elif not quiet:
            raise StepError(f"no {self.NAMES.get(key, key)} in the accessibility tree")
        return a

    def read_status(self):
        return text_of(self.find("status"))

    def show_value(self, acc):
        return f"value {value_of(acc)!r}, text {text_of(acc)!r}"

    # -- steps
    def step_names(self):
        log("names: the widgets the steps use, by role and accessible name")
        missing, old = [], []
        for key, what in self.NAMES.items():
            a = self.find(key, quiet=True)
            if a is None:
                missing.append(what)
                log(f"    {what}: not found at all")
            elif not a._e2e_named:
                old.append(what)
                log(f"    {what}: not by that name; found as {role(a)} {name(a)!r}")
            else:
                log(f"    {what}: found, shows {text_of(a)!r}")
        for key in ("status", "robot_status", "robot_warning"):
            a = self.cache.get(key)
            if a is not None and a._e2e_named and "Text" not in interfaces(a) and not description(a) \
                    and key != "robot_warning":
                old.append(f"{self.NAMES[key]} has no text to read (set its accessibleDescription "
                           "to its text)")
        detail = "; ".join(filter(None, [
            "missing: " + ", ".join(missing) if missing else "",
            "not named yet: " + ", ".join(old) if old else ""]))
        self.check("names", "every widget found by role and accessible name", not missing and not old,
                   detail)

    def type_into(self, which, text, finish):
        box = self.find(which)
        log(f"    {which} before: {self.show_value(box)}")
        click(box, f"the {which} box")
        if "focused" not in states(box):
            wait_for(lambda: "focused" in states(box), 2)
        key("ctrl+a")
        type_text(text)
        log(f"    {which} while typing (before {finish}): {self.show_value(box)}")
        key(finish)
        time.sleep(0.6)
        return box

    def reset_row(self, which):
        """Clicks the parameter's reset button (the row's "↺"), so that each typing check starts
        from the scenario's value whatever the one before it left."""
        box = self.find(which)
        row = box.parent
        buttons = find_all(row, lambda a: role(a) in PUSHABLE and (
            name(a) == "\u21ba" or "scenario's value" in description(a)))
        if not buttons:
            log(f"    (no reset button beside {which}: starting from {value_of(box)!r})")
            return
        before = value_of(box)
        click(buttons[0], f"the reset button of {which}")
        wait_for(lambda: value_of(box) != before, 1)
        log(f"    {which} reset: {before!r} -> {self.show_value(box)}")

    def step_a(self):
        log("a: parameter typing into the spin boxes")
        for key_name, text, want in (("k_v", "0.3", 0.3), ("l_sec", "0.15", 0.15)):
            try:
                self.reset_row(key_name)
                box = self.type_into(key_name, text, "Return")
                v1 = value_of(box)
                time.sleep(1.0)
                v2 = value_of(box)
                log(f"    {key_name} after Return: {v1!r}, a second later {self.show_value(box)}")
                ok = v1 is not None and abs(v1 - want) < 1e-9 and v2 is not None and abs(v2 - want) < 1e-9
                self.check("a", f"{key_name}: select all, type {text}, Return -> {want}", ok,
                           f"read {v1!r} then {v2!r}")
            except StepError as e:
                self.check("a", f"{key_name}: select all, type {text}, Return -> {want}", False, str(e))
        try:
            self.reset_row("k_v")
            box = self.type_into("k_v", "0.7", "Tab")
            v1 = value_of(box)
            time.sleep(1.0)
            v2 = value_of(box)
            left = "focused" not in states(box)
            log(f"    k_v after Tab: {v1!r}, a second later {self.show_value(box)}; focus left: {left}")
            ok = v1 is not None and abs(v1 - 0.7) < 1e-9 and v2 is not None and abs(v2 - 0.7) < 1e-9
            self.check("a", "k_v: select all, type 0.7, Tab -> 0.7 (tabbing out applies it)", ok,
                       f"read {v1!r} then {v2!r}, focus left the box: {left}")
        except StepError as e:
            self.check("a", "k_v: select all, type 0.7, Tab -> 0.7 (tabbing out applies it)", False,
                       str(e))

    def press_play(self, step):
        play = self.find("play")
        if "checked" in states(play):
            log(f"    Play is checked already ({name(play)!r}): the drive plays; not pressed")
        else:
            click(play, "Play")
        ok = wait_for(lambda: "checked" in states(play), 3)
        self.check(step, "Play pressed: the Play button is checked", ok,
                   f"{role(play)} {name(play)!r} states {sorted(states(play) & {'checked', 'enabled'})}")

    def step_b(self):
        log("b: drive: Play, then the Drive status")
        try:
            s0 = self.read_status()
            t0 = t_of(s0)
            log(f"    Drive status before: {s0!r}")
            self.press_play("b")
            time.sleep(3.0)
            s1 = self.read_status()
            t1 = t_of(s1)
            log(f"    Drive status 3 s later: {s1!r}")
            self.check("b", "the Drive status says driving", s1.startswith("driving"), repr(s1))
            time.sleep(1.0)
            s2 = self.read_status()
            t2 = t_of(s2)
            log(f"    Drive status 1 s later: {s2!r}")
            ok = None not in (t0, t1, t2) and t1 > t0 + 1.0 and t2 > t1
            self.check("b", "t advances while driving", ok, f"t {t0} -> {t1} -> {t2}")
        except StepError as e:
            self.check("b", "drive", False, str(e))

    def robot_motion_probe(self):
        """A reading of where the robot is or how fast it goes, and how it was read."""
        status = self.read_status()
        m = POSE_RE.search(status)
        if m:
            return "pose", (float(m.group(1)), float(m.group(2)))
        m = V_RE.search(status)
        if m:
            return "speed", float(m.group(1))
        mp = self.find("map", quiet=True)
        if mp is not None:
            text = text_of(mp) if mp._e2e_named else description(mp)
            m = POSE_RE.search(text)
            if m:
                return "pose", (float(m.group(1)), float(m.group(2)))
            m = V_RE.search(text)
            if m:
                return "speed", float(m.group(1))
        return None, None

    def step_c(self):
        log("c: emergency stop latched for 10 s, then released")
        try:
            stop = self.find("estop")
            click(stop, "Emergency stop")
            said = wait_for(lambda: self.read_status().startswith("EMERGENCY STOP"), 2)
            s = self.read_status()
            log(f"    Drive status after the press: {s!r}")
            t_start = t_of(s)
            # Let it brake to a stop (full deceleration), then the robot must stay where it is.
            time.sleep(1.5)
            kind0, first = self.robot_motion_probe()
            samples, not_stopped, readings = 0, [], []
            end = time.monotonic() + 8.5
            while time.monotonic() < end:
                time.sleep(0.5)
                s = self.read_status()
                samples += 1
                if not s.startswith("EMERGENCY STOP"):
                    not_stopped.append(s)
                kind, r = self.robot_motion_probe()
                if kind == "speed":
                    readings.append(r)
            kind1, last = self.robot_motion_probe()
            t_end = t_of(self.read_status())
            log(f"    {samples} readings over 10 s; the last: {s!r}; t {t_start} -> {t_end}")
            self.check("c", "the Drive status says EMERGENCY STOP through 10 s latched",
                       said and not not_stopped,
                       f"{len(not_stopped)} of {samples} readings did not, e.g. "
                       f"{not_stopped[0]!r}" if not_stopped else f"{samples} readings")
            if kind0 == "pose" and kind1 == "pose":
                moved = ((last[0] - first[0]) ** 2 + (last[1] - first[1]) ** 2) ** 0.5
                self.check("c", "the robot does not move while latched (pose)", moved < 0.02,
                           f"pose {first} -> {last}: {moved:.3f} m")
            elif kind0 == "speed":
                fastest = max([abs(first)] + [abs(v) for v in readings])
                self.check("c", "the robot does not move while latched (speed)", fastest < 0.01,
                           f"|v| up to {fastest} m/s")
            else:
                self.check("c", "the robot does not move while latched", False,
                           "nothing in the accessibility tree tells where the robot is or how fast "
                           "it goes: the Drive status (or the Map's description) needs "
                           "'x = X m, y = Y m' or 'v = V m/s'")
            release = self.find("release")
            enabled = wait_for(lambda: "enabled" in states(release) or "sensitive" in states(release), 2)
            log(f"    {name(release)!r} enabled: {bool(enabled)}")
            click(release, "Release emergency stop")
            time.sleep(3.0)
            s1 = self.read_status()
            t1 = t_of(s1)
            time.sleep(1.0)
            s2 = self.read_status()
            t2 = t_of(s2)
            log(f"    Drive status 3 s after release: {s1!r}; 1 s later {s2!r}")
            ok = s2.startswith("driving") and "stuck" not in s2 and None not in (t1, t2) and t2 > t1
            self.check("c", "released: the drive goes on (driving, t advances, not ended: stuck)", ok,
                       f"{s2!r}, t {t1} -> {t2}")
        except StepError as e:
            self.check("c", "emergency stop", False, str(e))

    def choose_backend(self, item_name):
        combo = self.find("backend")
        log(f"    Robot backend before: {name(combo)!r}")
        if name(combo) == item_name:
            return combo
        click(combo, "the Robot backend combo box")

        def item():
            for a in find_all(combo, lambda a: role(a) in ("list item", "menu item") and
                              name(a) == item_name):
                e = extents(a)
                if "showing" in states(a) and e and e[2] > 0 and e[3] > 0 and (e[0], e[1]) != (0, 0):
                    return a
            return None
        it = wait_for(item, 3)
        if it is not None:
            click(it, f"the item {item_name!r}")
        else:
            log("    the popup's items have no place on the screen: choose by keyboard")
            key("Escape")
            type_text(item_name.split()[0])
            key("Return")
        wait_for(lambda: name(combo) == item_name, 2)
        return combo

    def step_d(self):
        log("d: a UDP robot (colav-robot) through the Robot panel")
        port = None
        try:
            port = self.start_robot()
        except StepError as e:
            self.check("d", "colav-robot serves on a free port", False, str(e))
            return
        try:
            combo = self.choose_backend("UDP robot")
            address = self.find("address")
            fields_on = wait_for(lambda: "enabled" in states(address) or "sensitive" in states(address), 2)
            self.check("d", "UDP robot selected in Robot backend (the address field is enabled)",
                       name(combo) == "UDP robot" and fields_on,
                       f"combo shows {name(combo)!r}, address field enabled: {bool(fields_on)}")
        except StepError as e:
            self.check("d", "UDP robot selected in Robot backend", False, str(e))
        try:
            self.type_into("address", "127.0.0.1", "Return")
            addr = text_of(self.find("address"))
            box = self.type_into("port", str(port), "Return")
            got = value_of(box)
            self.check("d", f"address 127.0.0.1 and port {port} typed",
                       addr.strip() == "127.0.0.1" and got is not None and int(got) == port,
                       f"address {addr!r}, port {got!r}")
        except StepError as e:
            self.check("d", f"address and port {port} typed", False, str(e))
        try:
            s_before = self.read_status()
            connect = self.find("connect")
            click(connect, "Connect")
            time.sleep(5.0)
            rs = text_of(self.find("robot_status", fresh=True))
            rw = text_of(self.find("robot_warning", fresh=True))
            s0 = self.read_status()
            t0 = t_of(s0)
            play = self.find("play")
            log(f"    5 s after Connect: Robot status {rs!r}; Robot warning {rw!r}; Drive status "
                f"{s0!r} (before: {s_before!r}); Play checked: {'checked' in states(play)}")
            self.check("d", "connected: the Robot status says so and the warning is not 'link quiet'",
                       "link quiet" not in rw and "connecting" not in rs and rs not in ("", "simulator")
                       and "cannot" not in rs.lower() and "error" not in rs.lower(),
                       f"status {rs!r}, warning {rw!r}")
            self.press_play("d")
            time.sleep(5.0)
            s1 = self.read_status()
            t1 = t_of(s1)
            rs = text_of(self.find("robot_status", fresh=True))
            rw = text_of(self.find("robot_warning", fresh=True))
            log(f"    5 s after Play: Drive status {s1!r}; Robot status {rs!r}; Robot warning {rw!r}")
            self.check("d", "driving the UDP robot: the Drive status says driving and t advances",
                       s1.startswith("driving") and None not in (t0, t1) and t1 > t0 + 1.0,
                       f"{s1!r}, t {t0} -> {t1}")
            self.check("d", "the Robot status says in control", "in control" in rs, repr(rs))
            self.check("d", "the Robot warning does not say link quiet", "link quiet" not in rw, repr(rw))
        except StepError as e:
            self.check("d", "connect and drive the UDP robot", False, str(e))

    def run(self):
        steps = [s.strip() for s in self.args.only.split(",")] if self.args.only else \
            ["names", "a", "b", "c", "d"]
        self.start_studio()
        try:
            if not self.find_app():
                self.screenshot("00-startup")
                log(f"FAIL startup: the studio's window did not show in the AT-SPI desktop within "
                    f"40 s (see {self.studio_log.name})")
                print("0 passed, 1 failed", flush=True)
                return 2
            self.screenshot("00-started")
            for step in steps:
                try:
                    getattr(self, "step_" + step)()
                except StepError as e:
                    self.check(step, "the step", False, str(e))
                except Exception as e:  # noqa: BLE001 - report it and go on to the next step
                    self.check(step, "the step ran", False, f"{type(e).__name__}: {e}")
                if self.studio.poll() is not None:
                    self.check(step, "the studio is still running", False,
                               f"it exited with {self.studio.returncode}")
                    break
            self.screenshot("99-end")
        finally:
            self.stop(self.robot, "colav-robot")
            self.stop(self.studio, "colav-studio")
        passed = sum(1 for r in self.results if r[2])
        failed = len(self.results) - passed
        if failed:
            log("failed:")
            for step, what, ok in self.results:
                if not ok:
                    log(f"  {step}: {what}")
        log(f"artifacts: {self.artifacts}")
        print(f"{passed} passed, {failed} failed", flush=True)
        return 0 if failed == 0 else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--studio", default=os.path.join(SOURCE, "build", "bin", "colav-studio"))
    ap.add_argument("--robot", default=os.path.join(SOURCE, "build", "bin", "colav-robot"))
    ap.add_argument("--artifacts", help="where screenshots and the studio's log go (default: a "
                    "new temporary folder)")
    ap.add_argument("--only", help="comma-separated steps out of names,a,b,c,d")
    ap.add_argument("--time-limit", type=float, default=280,
                    help="seconds for the whole run before it stops itself (default 280)")
    args = ap.parse_args()
    for tool in ("xdotool",):
        if not shutil.which(tool):
            sys.exit(f"studio_e2e: no {tool} (Debian package xdotool)")
    if not os.environ.get("DISPLAY"):
        sys.exit("studio_e2e: no DISPLAY: run it inside tests/gui/e2e/xvfb_session.sh")
    for exe in (args.studio, args.robot):
        if not os.access(exe, os.X_OK):
            sys.exit(f"studio_e2e: {exe} is not an executable")
    # AT-SPI calls on a frozen studio time out instead of hanging.
    try:
        pyatspi.setTimeout(5000, 15000)
    except Exception:  # noqa: BLE001
        pass
    e2e = E2E(args)

    def out_of_time(signum, frame):
        raise SystemExit(f"studio_e2e: out of time ({args.time_limit:.0f} s)")
    signal.signal(signal.SIGALRM, out_of_time)
    signal.signal(signal.SIGTERM, lambda s, f: (_ for _ in ()).throw(SystemExit("studio_e2e: SIGTERM")))
    signal.alarm(int(args.time_limit))
    try:
        code = e2e.run()
    except SystemExit as e:
        e2e.screenshot("zz-abort")
        e2e.stop(e2e.robot, "colav-robot")
        e2e.stop(e2e.studio, "colav-studio")
        passed = sum(1 for r in e2e.results if r[2])
        log(str(e.code))
        print(f"{passed} passed, {len(e2e.results) - passed + 1} failed", flush=True)
        code = 1 if not isinstance(e.code, int) else (e.code or 1)
    sys.exit(code)


if __name__ == "__main__":
    main()
