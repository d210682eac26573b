#!/bin/sh
# The studio driving colav-robot over UDP, with a key: the Robot panel's round trip, loss, scan
# age and state. It starts colav-robot on a free port, writes the studio script for that port
# (robot_panel.txt with PORT and KEY filled in), runs the studio offscreen on it, and stops the
# robot it started. The guide target runs it from the source folder:
#   sh resources/guide/scripts/robot_panel.sh BIN_DIR
# with QT_QPA_PLATFORM=offscreen and XDG_RUNTIME_DIR set.
set -eu
bin=$1
work=$(mktemp -d)
robot=""
trap '[ -z "$robot" ] || { kill "$robot" 2>/dev/null; wait "$robot" 2>/dev/null; } || true; rm -rf "$work"' EXIT
head -c 32 /dev/urandom > "$work/guide.key"
mkfifo "$work/out"
"$bin/colav-robot" resources/scenarios/doorway.yaml --port 0 --key "$work/guide.key" > "$work/out" &
robot=$!
exec 3< "$work/out"
read -r word port <&3
[ "$word" = port ] || { echo "robot_panel.sh: colav-robot said '$word $port'" >&2; exit 1; }
sed -e "s|PORT|$port|g" -e "s|KEY|$work/guide.key|g" resources/guide/scripts/robot_panel.txt \
  > "$work/robot_panel.txt"
"$bin/colav-studio" --no-record --quit --scenario resources/scenarios/doorway.yaml \
  --script "$work/robot_panel.txt"
