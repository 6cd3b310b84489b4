#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs the main job
# (at this stage: the end-to-end pipeline demo, then the LAN demo; both over udpm in
# private network namespaces).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build" -j"$(nproc)"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" "$root/scripts/pipeline_demo.sh" "$root/build"
"${sudo_cmd[@]}" "$root/scripts/lan_demo.sh" "$root/build"
