#!/usr/bin/env bash
# The Debian package, end to end: build it with CPack from a built tree, check what it holds and
# what it depends on, install it with dpkg, validate the installed desktop entry and AppStream
# metainfo, run the installed colav-sim on an installed scenario and the installed studio
# offscreen to a screenshot, build and run a robot project that uses find_package(colav), and
# remove the package again.
#
#   package_test.sh BUILD_DIR SOURCE_DIR
#
# It installs into /usr, so it runs only when asked: under CI=true (CI runs as root on a machine
# of its own) or with COLAV_TEST_INSTALL=1; otherwise it skips (exit 77), so a user's ctest never
# installs packages into their system. Asked, it needs root, and a colav package installed
# already (it would be replaced) skips it, except under CI=true, where both are failures.
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)

fail() { echo "package test: FAILED: $*" >&2; exit 1; }
skip() {
  if [ "${CI:-}" = "true" ]; then fail "$* (CI=true: the package must be tested)"; fi
  echo "package test: skipped: $*"
  exit 77
}
step() { echo "== $*"; }

if [ "${CI:-}" != "true" ] && [ "${COLAV_TEST_INSTALL:-}" != "1" ]; then
  echo "package test: skipped: it installs the package into /usr; set COLAV_TEST_INSTALL=1 (as root) to run it"
  exit 77
fi
[ "$(id -u)" -eq 0 ] || skip "needs root to install the package with dpkg"
if dpkg-query -W colav >/dev/null 2>&1; then
  skip "a colav package is installed on this machine already (dpkg-query -W colav); this test would replace it"
fi
for tool in cpack dpkg-deb dpkg-shlibdeps desktop-file-validate appstreamcli cmake; do
  command -v "$tool" >/dev/null || fail "$tool is missing (bash .ci/setup installs it)"
done

work=$(mktemp -d /tmp/colav-package-test.XXXXXX)
robot_pid=""
cleanup() {
  [ -z "$robot_pid" ] || kill "$robot_pid" 2>/dev/null || true
  # Whatever state dpkg left it in (installed, or half of it after a failed dpkg -i), purge it.
  if dpkg-query -W colav >/dev/null 2>&1; then dpkg --purge colav >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 1' INT TERM  # ctest's timeout: clean up on the way out

step "cpack -G DEB"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/packages" >"$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
deb=$(find "$work/packages" -maxdepth 1 -name 'colav_*.deb' | head -1)
[ -n "$deb" ] || fail "cpack made no colav_*.deb in $work/packages"
echo "   $(basename "$deb"), $(du -h "$deb" | cut -f1)"

step "what the package holds"
dpkg-deb --contents "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$work/contents"
for f in /usr/bin/colav-studio /usr/bin/colav-sim /usr/bin/colav-robot /usr/bin/colav-bench \
         /usr/share/colav/scenarios/office.yaml /usr/share/colav/scenarios/doorway.yaml \
         /usr/share/colav/params/default.yaml /usr/include/colav/link/robot_link.hpp \
         /usr/include/colav/link/robot_guard.hpp /usr/include/colav/link/protocol.hpp \
         /usr/share/applications/io.github.colav.Studio.desktop \
         /usr/share/icons/hicolor/scalable/apps/io.github.colav.Studio.svg \
         /usr/share/metainfo/io.github.colav.Studio.metainfo.xml \
         /usr/share/doc/colav/copyright /usr/share/doc/colav/CHANGELOG.md \
         /usr/share/doc/colav/changelog.gz /usr/share/man/man1/colav-sim.1.gz \
         /usr/share/man/man1/colav-studio.1.gz /usr/share/man/man1/colav-robot.1.gz \
         /usr/share/man/man1/colav-bench.1.gz \
         /usr/share/doc/colav/guide/guide.md /usr/share/doc/colav/guide/parameters.md \
         /usr/share/doc/colav/guide/images/l_sec_0.05.png \
         /usr/share/doc/colav/resources/screenshots/studio_office.png \
         /usr/share/doc/colav/example_robot/robot_base.cpp /usr/share/doc/colav/docs/algorithm.md; do
  grep -qx "$f" "$work/contents" || fail "the package lacks $f"
done
grep -Eq '^/usr/lib/([a-z0-9_-]+/)?libcolav_link\.a$' "$work/contents" || fail "the package lacks libcolav_link.a"
grep -Eq '^/usr/lib/([a-z0-9_-]+/)?cmake/colav/colavConfig\.cmake$' "$work/contents" ||
  fail "the package lacks the CMake package config"
scenarios=$(grep -c '^/usr/share/colav/scenarios/.*\.yaml$' "$work/contents" || true)
source_scenarios=$(find "$source/resources/scenarios" -name '*.yaml' | wc -l)
[ "$scenarios" -eq "$source_scenarios" ] || fail "the package has $scenarios scenarios, the source $source_scenarios"
if grep -Eq '_tests?$|/gtest|/gmock' "$work/contents"; then fail "the package holds test programs"; fi
[ "$(dpkg-deb --field "$deb" Description | grep -c ';')" -ge 2 ] ||
  fail "the package's description lost its semicolons: $(dpkg-deb --field "$deb" Description)"

step "its dependencies (filled in from the shared libraries)"
depends=$(dpkg-deb --field "$deb" Depends)
echo "   Depends: $depends"
for d in libc6 libstdc++6 libqt6widgets6 libqt6charts6 libbullet libssl3 libyaml-cpp qt6-qpa-plugins; do
  grep -q "$d" <<<"$depends" || fail "Depends lacks $d: $depends"
done

step "dpkg -i"
dpkg -i "$deb" >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log"; fail "dpkg -i failed"; }

step "the manual pages (read from the package: a slim image leaves /usr/share/man out)"
dpkg-deb -x "$deb" "$work/unpacked"
man1="$work/unpacked/usr/share/man/man1"
zcat "$man1/colav-sim.1.gz" | grep -q '^\.TH COLAV-SIM "1"' || fail "colav-sim.1 has no title line"
for sub in run batch replan export; do
  zcat "$man1/colav-sim.1.gz" | grep -q "^\.SS \"colav-sim $sub\"" ||
    fail "colav-sim.1 lacks the $sub subcommand"
done
zcat "$man1/colav-sim.1.gz" | grep -q '/usr/share/colav/scenarios/' ||
  fail "colav-sim.1's examples do not name the installed scenarios"
if zcat "$man1"/*.1.gz | grep -q "$source"; then fail "a manual page names the source tree"; fi
zcat "$man1/colav-robot.1.gz" | grep -q 'Exit status' || fail "colav-robot.1 has no exit status"

step "desktop-file-validate and appstreamcli validate --no-net on what is installed"
desktop-file-validate /usr/share/applications/io.github.colav.Studio.desktop ||
  fail "desktop-file-validate rejects the installed entry"
appstreamcli validate --no-net /usr/share/metainfo/io.github.colav.Studio.metainfo.xml ||
  fail "appstreamcli rejects the installed metainfo"

# The installed programs run from elsewhere, with a fresh home, so nothing of the source or
# build tree can stand in for what is installed.
export HOME="$work/home"
mkdir -p "$HOME"
export XDG_RUNTIME_DIR="$work/xdg"
mkdir -m 700 "$XDG_RUNTIME_DIR"
unset COLAV_RECORD_DIR XDG_DATA_HOME
cd "$work"

step "colav-sim run on an installed scenario"
/usr/bin/colav-sim --version | grep -q "colav-sim" || fail "colav-sim --version"
status=0
/usr/bin/colav-sim run /usr/share/colav/scenarios/empty_room.yaml --report "$work/run.json" -q || status=$?
[ "$status" -eq 0 ] || fail "the installed colav-sim run on empty_room.yaml exited $status"
grep -q '"outcome": *"reached"' "$work/run.json" || fail "empty_room not reached: $(head -c 400 "$work/run.json")"
/usr/bin/colav-sim params --params /usr/share/colav/params/barn.yaml >/dev/null ||
  fail "colav-sim params cannot read the installed barn.yaml"

step "colav-robot serves, colav-bench runs"
/usr/bin/colav-robot --help | grep -q -- "--port" || fail "colav-robot --help"
/usr/bin/colav-bench --benchmark_filter='BM_Link/decode' --benchmark_min_time=0.01 >"$work/bench.log" 2>&1 ||
  { cat "$work/bench.log"; fail "colav-bench"; }
grep -q "BM_Link/decode" "$work/bench.log" || fail "colav-bench ran no benchmark"

step "the installed studio, offscreen, on its default scenario"
status=0
QT_QPA_PLATFORM=offscreen /usr/bin/colav-studio --run-for 2 --screenshot "$work/studio.png" \
  --report "$work/studio.json" --quit >"$work/studio.log" 2>&1 || status=$?
[ "$status" -eq 0 ] || { cat "$work/studio.log"; fail "the installed colav-studio exited $status"; }
[ "$(head -c 8 "$work/studio.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] ||
  fail "the studio's screenshot is not a PNG"
[ "$(stat -c %s "$work/studio.png")" -gt 20000 ] || fail "the studio's screenshot is nearly empty"
cp "$work/studio.png" "$build/package_test_studio.png"  # to look at
grep -q '"scenario": *"office"' "$work/studio.json" || fail "the studio did not open the installed office.yaml"
ls "$HOME"/.local/share/colav/recordings/*.mcap >/dev/null 2>&1 ||
  fail "the installed studio did not record into ~/.local/share/colav/recordings"

step "a robot's own CMake project: find_package(colav), link colav::link"
# The example as the package ships it (from the .deb: a slim image leaves /usr/share/doc out).
cp -r "$work/unpacked/usr/share/doc/colav/example_robot" "$work/example_robot"
cmake -S "$work/example_robot" -B "$work/example_build" -G Ninja >"$work/example.log" 2>&1 ||
  { cat "$work/example.log"; fail "the example robot does not configure against the package"; }
cmake --build "$work/example_build" >>"$work/example.log" 2>&1 ||
  { cat "$work/example.log"; fail "the example robot does not build against the package"; }
"$work/example_build/example_robot" --self-test || fail "the example robot's self-test"
# On a real socket: the installed colav-sim finds it and is served its link; the example has no
# laser, so the drive ends with the error that no scan came (exit 2), not that no robot answered.
"$work/example_build/example_robot" --port 0 >"$work/robot.out" 2>"$work/robot.err" &
robot_pid=$!
for _ in $(seq 50); do grep -q "UDP port" "$work/robot.out" && break; sleep 0.1; done
port=$(sed -n 's/.*UDP port \([0-9]*\).*/\1/p' "$work/robot.out")
[ -n "$port" ] || fail "the example robot printed no port: $(cat "$work/robot.out" "$work/robot.err")"
status=0
/usr/bin/colav-sim run /usr/share/colav/scenarios/empty_room.yaml --robot "udp://127.0.0.1:$port" -q \
  >"$work/drive.log" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "no fresh scan" "$work/drive.log" ||
  fail "colav-sim against the example robot: exit $status, $(cat "$work/drive.log")"
grep -q "connected" "$work/robot.err" || fail "the example robot never saw the operator: $(cat "$work/robot.err")"
kill "$robot_pid"
wait "$robot_pid" 2>/dev/null || true
robot_pid=""

step "dpkg -r"
dpkg -r colav >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log"; fail "dpkg -r failed"; }
left=0
while read -r f; do
  [ -n "$f" ] && [ "${f%/}" = "$f" ] || continue  # files, not folders (shared with others)
  if [ -e "$f" ]; then echo "   still there: $f"; left=$((left + 1)); fi
done <"$work/contents"
[ "$left" -eq 0 ] || fail "$left of the package's files are still there after dpkg -r"
echo "package test: passed"
