#!/usr/bin/env bash
# xvfb_session.sh CMD [ARGS...]: runs CMD inside a private X session and returns CMD's exit status.
#
# The session: a free display picked by Xvfb itself (-displayfd), 1400x900x24, the openbox window
# manager (so windows get focus), a private D-Bus session bus (dbus-run-session) with the AT-SPI
# accessibility bus on it, and for CMD: DISPLAY, QT_QPA_PLATFORM=xcb,
# QT_LINUX_ACCESSIBILITY_ALWAYS_ON=1, SDL_NO_SIGNAL_HANDLERS=1 and a private 0700
# XDG_RUNTIME_DIR. However CMD ends (its exit, a signal to this script, or this script being
# killed outright: a watchdog sees that), every process the session started is ended: each one
# carries a token in its environment, and the cleanup ends every process that has it.
#
# Every wait is bounded. Environment knobs:
#   XVFB_SESSION_TIMEOUT  seconds CMD may run before it is ended (exit 124); default: no limit
#   XVFB_SESSION_SCREEN   the screen, default 1400x900x24
#   XVFB_SESSION_VERBOSE  1: say what is started and ended (on stderr)
# Exit status: CMD's; 124 when XVFB_SESSION_TIMEOUT ended it; 125 when the session could not be
# set up (Xvfb, openbox, the D-Bus or AT-SPI bus missing or not starting in time).
set -uo pipefail

say() { if [ "${XVFB_SESSION_VERBOSE:-0}" = 1 ]; then echo "xvfb_session: $*" >&2; fi; }
die() { echo "xvfb_session: $*" >&2; exit 125; }

# Ends every process (but this one and the caller's own chain) that carries the session's token.
kill_token() {
  local token="$1" sig="$2" pid file found=()
  while IFS= read -r file; do
    pid="${file#/proc/}"; pid="${pid%/environ}"
    [ "$pid" = "$$" ] && continue
    [ -n "${XVFB_SESSION_KEEP:-}" ] && [[ " $XVFB_SESSION_KEEP " == *" $pid "* ]] && continue
    found+=("$pid")
  done < <(grep -lzxF "XVFB_SESSION_TOKEN=$token" /proc/[0-9]*/environ 2>/dev/null)
  [ ${#found[@]} -eq 0 ] && return 1
  say "kill -$sig ${found[*]}"
  kill "-$sig" "${found[@]}" 2>/dev/null
  return 0
}

# Ends the token's processes: TERM, up to 3 s to go, then KILL.
end_session_processes() {
  local token="$1" i
  kill_token "$token" TERM || return 0
  for ((i = 0; i < 30; i++)); do
    sleep 0.1
    kill_token "$token" 0 >/dev/null 2>&1 || return 0
  done
  kill_token "$token" KILL || true
}

# ---- the watchdog's cleanup ----------------------------------------------------------------------
if [ "${1:-}" = "--xvfb-session-cleanup" ]; then
  end_session_processes "$2"
  exit 0
fi

# ---- inner part: inside dbus-run-session ------------------------------------------------------
if [ "${1:-}" = "--xvfb-session-inner" ]; then
  shift
  launcher=/usr/libexec/at-spi-bus-launcher
  [ -x "$launcher" ] || die "no $launcher (Debian package at-spi2-core)"
  "$launcher" --launch-immediately &
  launcher_pid=$!
  say "at-spi-bus-launcher $launcher_pid on $DBUS_SESSION_BUS_ADDRESS"
  ok=0
  for ((i = 0; i < 100; i++)); do
    if dbus-send --session --print-reply --dest=org.freedesktop.DBus /org/freedesktop/DBus \
        org.freedesktop.DBus.NameHasOwner string:org.a11y.Bus 2>/dev/null | grep -q 'boolean true'
    then ok=1; break; fi
    kill -0 "$launcher_pid" 2>/dev/null || break
    sleep 0.1
  done
  [ "$ok" = 1 ] || die "the AT-SPI bus did not come up within 10 s"
  child=""
  on_signal() { [ -n "$child" ] && kill -TERM "$child" 2>/dev/null; }
  trap on_signal TERM INT HUP
  if [ -n "${XVFB_SESSION_TIMEOUT:-}" ] && [ "${XVFB_SESSION_TIMEOUT}" != 0 ]; then
    timeout --kill-after=10 "$XVFB_SESSION_TIMEOUT" "$@" &
  else
    "$@" &
  fi
  child=$!
  status=0
  # `wait` returns early on a trapped signal: wait again until the child is really gone.
  while :; do
    wait "$child"; status=$?
    kill -0 "$child" 2>/dev/null || break
  done
  say "CMD exited with $status"
  kill -TERM "$launcher_pid" 2>/dev/null
  exit "$status"
fi

# ---- outer part ---------------------------------------------------------------------------------
[ $# -ge 1 ] || { echo "usage: xvfb_session.sh CMD [ARGS...]" >&2; exit 125; }
for tool in Xvfb openbox dbus-run-session dbus-send xprop; do
  command -v "$tool" >/dev/null || die "no $tool (Debian packages xvfb openbox dbus-x11 x11-utils)"
done

work="$(mktemp -d "${TMPDIR:-/tmp}/xvfb-session.XXXXXX")" || die "cannot make a scratch folder"
token="$$-$(date +%s%N)-$RANDOM"
export XVFB_SESSION_TOKEN="$token"
watchdog_pid=""

cleanup() {
  local status=$?
  trap - EXIT TERM INT HUP
  [ -n "${status_override:-}" ] && status=$status_override
  say "cleaning up (status $status)"
  [ -n "$watchdog_pid" ] && kill "$watchdog_pid" 2>/dev/null
  end_session_processes "$token"
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
on_signal_outer() {
  status_override=$((128 + $1))
  exit "$status_override"
}
trap 'on_signal_outer 15' TERM
trap 'on_signal_outer 2' INT
trap 'on_signal_outer 1' HUP

# Xvfb picks a free display and writes its number to the file opened on fd 5.
: >"$work/display"
Xvfb -displayfd 5 -screen 0 "${XVFB_SESSION_SCREEN:-1400x900x24}" -nolisten tcp -noreset \
  5>"$work/display" >"$work/xvfb.log" 2>&1 &
xvfb_pid=$!
display=""
for ((i = 0; i < 200; i++)); do
  if grep -q . "$work/display" 2>/dev/null && [ "$(tail -c1 "$work/display" | od -An -c | tr -d ' ')" = '\n' ]; then
    display="$(tr -dc '0-9' <"$work/display")"
    break
  fi
  kill -0 "$xvfb_pid" 2>/dev/null || break
  sleep 0.05
done
[ -n "$display" ] || { cat "$work/xvfb.log" >&2; die "Xvfb did not start within 10 s"; }
export DISPLAY=":$display"
say "Xvfb $xvfb_pid on $DISPLAY"

# A watchdog, in a process group of its own: should this script be killed outright (SIGKILL,
# where no trap runs), it ends the session's processes.
XVFB_SESSION_KEEP="" setsid bash -c '
  parent=$1; token=$2; script=$3
  while kill -0 "$parent" 2>/dev/null; do sleep 1; done
  XVFB_SESSION_KEEP="$$" bash "$script" --xvfb-session-cleanup "$token"
' xvfb-session-watchdog "$$" "$token" "$0" </dev/null >/dev/null 2>&1 &
watchdog_pid=$!

export XDG_RUNTIME_DIR="$work/xdg-runtime"
mkdir -m 0700 "$XDG_RUNTIME_DIR"
export XDG_CONFIG_HOME="$work/config"
mkdir -p "$XDG_CONFIG_HOME"

openbox --sm-disable >"$work/openbox.log" 2>&1 &
openbox_pid=$!
ok=0
for ((i = 0; i < 100; i++)); do
  if xprop -root _NET_SUPPORTING_WM_CHECK 2>/dev/null | grep -q 'window id'; then ok=1; break; fi
  kill -0 "$openbox_pid" 2>/dev/null || break
  sleep 0.1
done
[ "$ok" = 1 ] || { cat "$work/openbox.log" >&2; die "openbox did not start within 10 s"; }
say "openbox $openbox_pid"

export QT_QPA_PLATFORM=xcb
export QT_LINUX_ACCESSIBILITY_ALWAYS_ON=1
export SDL_NO_SIGNAL_HANDLERS=1
unset DBUS_SESSION_BUS_ADDRESS AT_SPI_BUS_ADDRESS

dbus-run-session -- bash "$0" --xvfb-session-inner "$@" &
inner_pid=$!
while :; do
  wait "$inner_pid"; status=$?
  kill -0 "$inner_pid" 2>/dev/null || break
done
exit "$status"
