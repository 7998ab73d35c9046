#!/usr/bin/env bash
# The install and the plugin SDK, proved end to end, as a user goes:
#   1. cmake --install the current build into a temporary prefix P; check the layout;
#   2. the installed executables find their plugins and default config relative to
#      themselves (also after the prefix is moved), and never the source tree;
#   3. build examples/plugins/inside out of tree against P (find_package(sg)), run its
#      own tests, install it into P's plugin directory;
#   3b. build a tiny program out of tree against the installed sg::client, import sg;
#   4. the installed `sg eval` on the example cell: (cube_1, inside, tray_1) appears
#      when the cube is lowered into the tray and goes when it is lifted out;
#   5. the installed systemd unit: ExecStart is P/bin/sgd with options sgd knows, its
#      privileges are the ones real time needs (systemd-analyze verify when present);
#   6. the unit's command line, run as systemd would run it (config, env file, DDS
#      config), serves the example cell live: sg replay -> sgd -> sg echo / sg record;
#   7. docs/PLUGINS.md's walkthrough: its shell commands run as written
#      (walk_plugins_doc.py), their shown output compared.
# Any missing step fails the test.
#
# usage: test_install_and_sdk.sh BUILD_DIR SOURCE_DIR [CMAKE [CTEST]]
set -euo pipefail

build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
cmake=${3:-cmake}
ctest=${4:-ctest}

t=$(mktemp -d /tmp/sg-install-test.XXXXXX)
P=$t/prefix
pids=()
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$t"
}
trap cleanup EXIT

step() { echo "== $*"; }
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# Runs a command with its output in a log; on failure shows the log.
logged() {
  local log=$1
  shift
  if ! "$@" >"$log" 2>&1; then
    cat "$log" >&2
    fail "'$*' failed (log above)"
  fi
}

# --- 1. install and layout ---------------------------------------------------
step "cmake --install $build --prefix $P"
logged "$t/install.log" "$cmake" --install "$build" --prefix "$P"

for exe in sg sgd sg-sim sg-perf sg-latency sg-plugin-check sg-bridge-tcp; do
  [ -x "$P/bin/$exe" ] || fail "bin/$exe not installed"
done
if [ -e "$build/bin/sg-bridge-tcp" ]; then
  [ -x "$P/bin/sg-bridge-tcp" ] || fail "the build has sg-bridge-tcp but bin/sg-bridge-tcp is not installed"
fi

built_plugins=$(cd "$build/lib/sg/plugins" && ls -- *.so | sort)
[ -n "$built_plugins" ] || fail "no plugins in $build/lib/sg/plugins"
for p in orientation gripper_state holding on_top_of close_to derived; do
  grep -qx "$p.so" <<<"$built_plugins" || fail "the build has no $p.so"
done
installed_plugins=$(cd "$P/lib/sg/plugins" && ls -- *.so | sort)
[ "$built_plugins" = "$installed_plugins" ] ||
  fail "lib/sg/plugins holds [$installed_plugins], the build [$built_plugins]"

for f in share/sg/thesis_cell.toml share/sg/thesis_actions.toml \
  share/sg/tables/thesis_admissible_attributes.csv \
  share/sg/tables/thesis_admissible_predicates.csv \
  share/sg/tables/thesis_exclusive_attributes.csv \
  share/sg/scenarios/thesis_test1_stacking.toml \
  share/sg/scenarios/thesis_test2_unstack_tilt.toml \
  share/sg/dds/loopback.xml \
  share/sg/examples/plugins/inside/CMakeLists.txt \
  share/sg/examples/plugins/inside/inside.cpp \
  include/sg/plugin.h \
  include/sg/plugin_sdk.hpp \
  lib/systemd/system/sgd@.service \
  lib/sysusers.d/sg.conf \
  share/doc/sg/DEPLOYMENT.md \
  share/doc/sg/PLUGINS.md; do
  [ -f "$P/$f" ] || fail "$f not installed"
done
for f in "$src"/config/scenarios/*.toml "$src"/config/dds/*.xml; do
  rel=${f#"$src/config/"}
  cmp -s "$f" "$P/share/sg/$rel" || fail "share/sg/$rel differs from config/$rel or is missing"
done
config_file=$(find "$P" -name sgConfig.cmake)
[ "$config_file" = "$P/lib/cmake/sg/sgConfig.cmake" ] || fail "sgConfig.cmake at '$config_file', not lib/cmake/sg"
for f in sgConfigVersion.cmake sgTargets.cmake sg_add_plugin.cmake; do
  [ -f "$P/lib/cmake/sg/$f" ] || fail "lib/cmake/sg/$f not installed"
done
# Relocatable text: nothing installed names the build or the source tree.
if grep -rlF -e "$build" -e "$src" "$P/lib/cmake" "$P/lib/systemd" "$P/share/sg"; then
  fail "the files above name the build or source tree"
fi

# --- 2. run-time lookups relative to the executable --------------------------
step "installed tools on the installed configs"
logged "$t/sim.log" "$P/bin/sg-sim" --scenario "$P/share/sg/scenarios/thesis_test1_stacking.toml" --out "$t/t1.jsonl"
(cd / && "$P/bin/sg" eval --poses "$t/t1.jsonl" --at 1000) >"$t/t1.txt" 2>"$t/t1.err" ||
  fail "installed sg eval with its default config failed: $(cat "$t/t1.err")"
grep -qF "(cone_1, on_top_of, cube_1)" "$t/t1.txt" || fail "thesis test 1 did not end stacked: $(cat "$t/t1.txt")"

step "a moved prefix reads its own default config"
cp -a "$P" "$t/moved"
echo "this = is not [valid toml" >"$t/moved/share/sg/thesis_cell.toml"
set +e
"$t/moved/bin/sg" eval --poses "$t/t1.jsonl" >/dev/null 2>"$t/moved.err"
status=$?
set -e
[ "$status" -eq 2 ] || fail "sg eval on a broken default config exited $status, not 2"
grep -qF "$t/moved/share/sg/thesis_cell.toml" "$t/moved.err" ||
  fail "the moved sg did not read its own share/sg/thesis_cell.toml: $(cat "$t/moved.err")"
rm -rf "$t/moved"

step "executables without their install tree say what is missing"
mkdir -p "$t/bare/bin"
cp "$P/bin/sg" "$P/bin/sgd" "$t/bare/bin/"
set +e
"$t/bare/bin/sg" eval --poses "$t/t1.jsonl" >/dev/null 2>"$t/bare-sg.err"
status=$?
set -e
[ "$status" -eq 2 ] || fail "sg eval with no share/sg exited $status, not 2"
grep -qF "$t/bare/share/sg/thesis_cell.toml" "$t/bare-sg.err" ||
  fail "sg with no share/sg did not name the expected config: $(cat "$t/bare-sg.err")"
set +e
"$t/bare/bin/sgd" --config "$P/share/sg/thesis_cell.toml" --dds-config "$P/share/sg/dds/loopback.xml" \
  >/dev/null 2>"$t/bare-sgd.err"
status=$?
set -e
[ "$status" -eq 2 ] || fail "sgd with no plugin directory exited $status, not 2"
grep -qF "file not found" "$t/bare-sgd.err" && grep -qF "$t/bare/lib/sg/plugins" "$t/bare-sgd.err" ||
  fail "sgd with no plugin directory did not say which plugin dir it searched: $(cat "$t/bare-sgd.err")"
rm -rf "$t/bare"

# --- 3. the example plugin, out of tree, against the install -----------------
step "examples/plugins/inside against $P"
example=$src/examples/plugins/inside
logged "$t/inside-configure.log" "$cmake" -S "$example" -B "$t/inside-build" \
  -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINSIDE_WERROR=ON \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
grep -qF "from $P/lib/cmake/sg" "$t/inside-configure.log" ||
  fail "the example did not find sg in $P: $(cat "$t/inside-configure.log")"
logged "$t/inside-build.log" "$cmake" --build "$t/inside-build" -j2
# Without a build type, sg_add_plugin still builds the plugin optimised (and says so).
logged "$t/inside-default.log" "$cmake" -S "$example" -B "$t/inside-default" -DCMAKE_PREFIX_PATH="$P" \
  -DINSIDE_BUILD_TESTS=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
grep -qF "sg_add_plugin(inside): no CMAKE_BUILD_TYPE set, so built optimised as RelWithDebInfo" "$t/inside-default.log" ||
  fail "sg_add_plugin said nothing of the default build type: $(cat "$t/inside-default.log")"
grep -F "inside.cpp" "$t/inside-default/compile_commands.json" | grep -q -- "-O2" ||
  fail "inside.cpp is not compiled with -O2 when no build type is set: $(cat "$t/inside-default/compile_commands.json")"
[ -f "$t/inside-build/cell/plugins/inside.so" ] || fail "the example did not build cell/plugins/inside.so"
nm -D --defined-only "$t/inside-build/cell/plugins/inside.so" | grep -q " T sg_plugin_entry$" ||
  fail "inside.so does not export sg_plugin_entry"
exported=$(nm -D --defined-only "$t/inside-build/cell/plugins/inside.so" | awk '$2 ~ /^[TDBR]$/' | wc -l)
[ "$exported" -eq 1 ] || fail "inside.so exports $exported symbols, not only sg_plugin_entry"
logged "$t/inside-ctest.log" "$ctest" --test-dir "$t/inside-build" --output-on-failure
grep -qE "100% tests passed, 0 tests failed out of 2" "$t/inside-ctest.log" ||
  fail "the example's tests did not all run and pass: $(cat "$t/inside-ctest.log")"
logged "$t/inside-install.log" "$cmake" --install "$t/inside-build"
[ -f "$P/lib/sg/plugins/inside.so" ] || fail "cmake --install of the example did not put inside.so in $P/lib/sg/plugins"

# --- 3b. a cobot program against the installed sg::client, out of tree -------
# Compile and link only (tests/acceptance/test_client.cpp runs the client).
step "a program against the installed sg::client"
mkdir -p "$t/app"
cat >"$t/app/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(app LANGUAGES CXX)
find_package(sg 0.1 REQUIRED)
add_executable(app main.cpp)
target_link_libraries(app PRIVATE sg::client)
CMAKE
cat >"$t/app/main.cpp" <<'CPP'
#include <iostream>
#include <sg/client.hpp>
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  sg::Client client(argv[1]);
  const sg::Answer a = client.check("open(gripper_1)");
  std::cout << (a.holds ? "holds" : "does not hold") << '\n';
  return 0;
}
CPP
logged "$t/app-configure.log" "$cmake" -S "$t/app" -B "$t/app-build" -DCMAKE_PREFIX_PATH="$P" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
logged "$t/app-build.log" "$cmake" --build "$t/app-build"
[ -x "$t/app-build/app" ] || fail "the program against sg::client did not build"
grep -rqF "cyclonedds" "$t/app-build/CMakeFiles/app.dir/flags.make" &&
  fail "the program against sg::client got Cyclone's include directories: <sg/client.hpp> should not need them"
[ -n "$(find "$P/lib" -name 'libsg_client.so.*' 2>/dev/null)" ] || fail "no libsg_client.so installed"
py_module=$(ls "$P"/lib/python3/dist-packages/sg.*.so 2>/dev/null || true)
if [ -e "$build/python" ]; then
  [ -n "$py_module" ] || fail "the build has import sg but lib/python3/dist-packages/sg.*.so is not installed"
  python=$(sed -n 's/^SG_PYTHON_EXECUTABLE:INTERNAL=//p' "$build/CMakeCache.txt")
  PYTHONPATH="$P/lib/python3/dist-packages" "${python:-python3}" -c "import sg; sg.Client" ||
    fail "the installed import sg does not import"
fi

# --- 4. the installed sg eval on the example cell ----------------------------
# The config in a directory of its own (no plugins/ beside it): inside.so must
# come from the install's plugin directory.
step "installed sg eval on the tray cell"
mkdir -p "$t/etc/sg"
cp "$example/cell.toml" "$t/etc/sg/tray_cell.toml"
poses=$example/tray_poses.jsonl
"$P/bin/sg" eval --config "$t/etc/sg/tray_cell.toml" --poses "$poses" >"$t/tray.txt" 2>"$t/tray.err" ||
  fail "sg eval on the tray cell failed: $(cat "$t/tray.err")"
inside_changes=$(grep -F "(cube_1, inside, tray_1)" "$t/tray.txt" || true)
expected_changes=$'t=2.100 + (cube_1, inside, tray_1)\nt=4.100 - (cube_1, inside, tray_1)'  # the jump taken, then the dwell (docs/PLUGINS.md)
[ "$inside_changes" = "$expected_changes" ] ||
  fail "inside changes were [$inside_changes], expected [$expected_changes]; sg eval said: $(cat "$t/tray.txt")"
"$P/bin/sg" eval --config "$t/etc/sg/tray_cell.toml" --poses "$poses" --at 1.9,2.1,3.9,4.1 --format json \
  >"$t/tray-at.json" 2>"$t/tray-at.err" || fail "sg eval --at on the tray cell failed: $(cat "$t/tray-at.err")"
inside_at=$(while read -r line; do
  grep -qF '["cube_1","inside","tray_1"]' <<<"$line" && echo -n 1 || echo -n 0
done <"$t/tray-at.json")
[ "$inside_at" = "0110" ] || fail "inside at 1.9, 2.1, 3.9, 4.1 was $inside_at, expected 0110: $(cat "$t/tray-at.json")"
grep -qF '["cube_1","held","cube_1"]' <(sed -n 2p "$t/tray-at.json") || fail "the cube is not held at t=2.1"

# --- 5. the systemd unit ------------------------------------------------------
step "the installed sgd@.service"
unit=$P/lib/systemd/system/sgd@.service
value() { sed -n "s/^$1=//p" "$unit"; }
exec_start=$(value ExecStart)
read -ra exec_argv <<<"$exec_start"
[ "${exec_argv[0]}" = "$P/bin/sgd" ] || fail "ExecStart runs '${exec_argv[0]}', not $P/bin/sgd"
"$P/bin/sgd" --help >"$t/sgd-help.txt"
for word in "${exec_argv[@]:1}"; do
  case $word in
    --*) grep -qE "^  $word " "$t/sgd-help.txt" || fail "ExecStart passes $word, which sgd --help does not list" ;;
  esac
done
[[ $exec_start == *"--config /etc/sg/%i.toml"* ]] || fail "ExecStart does not take the config from /etc/sg/%i.toml"
[ "$(value User)" = sg ] || fail "the unit does not run as the user sg"
grep -qE '^u +sg ' "$P/lib/sysusers.d/sg.conf" || fail "sysusers.d/sg.conf does not create the user sg"
[ "$(value AmbientCapabilities)" = "CAP_SYS_NICE CAP_IPC_LOCK" ] || fail "AmbientCapabilities: $(value AmbientCapabilities)"
[ "$(value CapabilityBoundingSet)" = "CAP_SYS_NICE CAP_IPC_LOCK" ] || fail "CapabilityBoundingSet: $(value CapabilityBoundingSet)"
for setting in NoNewPrivileges=yes ProtectSystem=strict ProtectHome=yes PrivateTmp=yes Restart=on-failure \
  KillSignal=SIGTERM LimitMEMLOCK=infinity LimitRTPRIO=99 RestartPreventExitStatus=2 \
  "Environment=CYCLONEDDS_URI=file:///etc/sg/dds.xml" "EnvironmentFile=-/etc/sg/%i.env"; do
  grep -qxF "$setting" "$unit" || fail "the unit lacks $setting"
done
if grep -q "^RestrictRealtime=yes" "$unit"; then fail "RestrictRealtime=yes forbids SCHED_FIFO"; fi
if command -v systemd-analyze >/dev/null; then
  mkdir -p "$t/units"
  cp "$unit" "$t/units/sgd@.service"
  # verify loads an instance of the template; the user sg need not exist here.
  if ! SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no "$t/units/sgd@tray_cell.service" \
    >"$t/verify.log" 2>&1; then
    cat "$t/verify.log" >&2
    fail "systemd-analyze verify refused the unit"
  fi
  if grep -v -e "Failed to resolve user sg" -e "^$" "$t/verify.log" | grep -q .; then
    cat "$t/verify.log" >&2
    fail "systemd-analyze verify warned about the unit"
  fi
else
  echo "(systemd-analyze not installed: the unit's syntax was not verified by systemd)"
fi

# --- 6. the unit's command line, live over DDS --------------------------------
# What systemd would run for sgd@tray_cell, with /etc/sg at $t/etc/sg: the
# config, the shared DDS config, and the instance's env file (a cell key of
# this test alone, so that parallel tests never share one).
step "sgd as sgd@tray_cell runs it, with sg echo, sg record and sg replay"
cell=tray_cell_$$
cp "$P/share/sg/dds/loopback.xml" "$t/etc/sg/dds.xml"
echo "SG_ARGS=--cell $cell" >"$t/etc/sg/tray_cell.env"
env_uri=$(sed -n 's/^Environment=CYCLONEDDS_URI=//p' "$unit")
env_args=$(sed -n 's/^SG_ARGS=//p' "$t/etc/sg/tray_cell.env")
command_line=${exec_start//%i/tray_cell}
command_line=${command_line//\/etc\/sg/$t/etc/sg}
command_line=${command_line//\$SG_ARGS/$env_args}
read -ra sgd_argv <<<"$command_line"
dds_xml=$t/etc/sg/dds.xml
export CYCLONEDDS_URI=${env_uri//\/etc\/sg/$t/etc/sg}

"${sgd_argv[@]}" >"$t/sgd.out" 2>"$t/sgd.err" &
sgd_pid=$!
pids+=("$sgd_pid")
"$P/bin/sg" echo --cell "$cell" --timeout 3 --dds-config "$dds_xml" >"$t/echo.txt" 2>"$t/echo.err" &
echo_pid=$!
pids+=("$echo_pid")
"$P/bin/sg" record --out "$t/recorded.jsonl" --cell "$cell" --timeout 3 --dds-config "$dds_xml" \
  >/dev/null 2>"$t/record.err" &
record_pid=$!
pids+=("$record_pid")
for _ in $(seq 150); do
  [ -s "$t/echo.txt" ] && break
  kill -0 "$sgd_pid" 2>/dev/null || fail "sgd ended at start: $(cat "$t/sgd.err")"
  sleep 0.1
done
[ -s "$t/echo.txt" ] || fail "no snapshot from sgd in 15 s; sgd: $(cat "$t/sgd.err"); echo: $(cat "$t/echo.err")"
grep -qF "cell '$cell'" "$t/sgd.err" || fail "sgd did not take the cell key from the env file: $(cat "$t/sgd.err")"
grep -qF "6 plugins" "$t/sgd.err" || fail "sgd did not load the tray cell's 6 plugins: $(cat "$t/sgd.err")"
logged "$t/replay.log" "$P/bin/sg" replay "$poses" --speed 4 --cell "$cell" --dds-config "$dds_xml"
wait "$echo_pid" || fail "sg echo failed: $(cat "$t/echo.err")"
wait "$record_pid" || fail "sg record failed: $(cat "$t/record.err")"
kill -TERM "$sgd_pid"
for _ in $(seq 30); do
  kill -0 "$sgd_pid" 2>/dev/null || break
  sleep 0.1
done
if kill -0 "$sgd_pid" 2>/dev/null; then fail "sgd still runs 3 s after SIGTERM"; fi
wait "$sgd_pid" || fail "sgd exited $? after SIGTERM, not 0: $(cat "$t/sgd.err")"
pids=()

live_changes=$(grep -oE "[+-] \(cube_1, inside, tray_1\)" "$t/echo.txt" | tr '\n' ' ' || true)
[ "$live_changes" = "+ (cube_1, inside, tray_1) - (cube_1, inside, tray_1) " ] ||
  fail "live inside changes were [$live_changes]; sg echo said: $(cat "$t/echo.txt")"
# The recording is the replayed log again: sg eval says the same of both.
"$P/bin/sg" eval --config "$t/etc/sg/tray_cell.toml" --poses "$t/recorded.jsonl" >"$t/recorded.txt" \
  2>"$t/recorded.err" || fail "sg eval of the recording failed: $(cat "$t/recorded.err")"
diff "$t/tray.txt" "$t/recorded.txt" >&2 || fail "sg eval of the recording differs from that of the log (above)"

# --- 7. docs/PLUGINS.md's walkthrough, its commands as written ---------------
step "docs/PLUGINS.md walkthrough, as written"
logged "$t/walk.log" python3 "$src/tests/install/walk_plugins_doc.py" "$src/docs/PLUGINS.md" "$src" "$P" "$t/walk"
tail -n 1 "$t/walk.log"

echo "install and plugin SDK: all steps passed"
