#!/usr/bin/env bash
# The engine and the plugins build with only Eigen, FCL and toml++: a fresh
# configure with the DDS edge, MuJoCo and the tools off (CMakeLists.txt's
# SG_WITH_* options), then the core library and every plugin. Fails if a
# target of that set needs Cyclone DDS, MuJoCo, nlohmann_json or CLI11.
# usage: test_core_alone.sh SOURCE_DIR WORK_DIR [CMAKE]
set -euo pipefail
source_dir=$1
work=$2
cmake=${3:-cmake}
rm -rf "$work"
mkdir -p "$work"
"$cmake" -S "$source_dir" -B "$work" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSG_WERROR=ON \
  -DSG_WITH_DDS=OFF -DSG_WITH_MUJOCO=OFF -DSG_WITH_TOOLS=OFF -DSG_BUILD_TESTS=OFF >"$work.configure.log" 2>&1 ||
  { cat "$work.configure.log"; exit 1; }
for found in CycloneDDS mujoco nlohmann_json CLI11; do
  if grep -q "^${found}_DIR:PATH=/" "$work/CMakeCache.txt"; then
    echo "core alone: the configure looked for $found"
    exit 1
  fi
done
"$cmake" --build "$work" -j2 --target sg_core sg_plugins
echo "core alone: sg_core and the plugins built without DDS, MuJoCo, nlohmann_json or CLI11"
rm -rf "$work" "$work.configure.log"
