#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs the main job:
# dynamic PushT, random vs Self-GAD at action horizon 1, with the committed strong model,
# policy, simulators and logger as separate processes over udpm in a private network
# namespace (scripts/main_job.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build" -j"$(nproc)"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" "$root/scripts/main_job.sh" "$root/build"
