#!/usr/bin/env bash
# Installs the Debian bookworm packages selfgad needs, and only those missing.
# Idempotent: a second run installs nothing. Needs root (or sudo) when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
  libeigen3-dev libmujoco-dev libhdf5-dev hdf5-tools libyaml-cpp-dev
  catch2 libcli11-dev libspdlog-dev libfmt-dev
  openjdk-17-jdk-headless libjchart2d-java
  iproute2 util-linux procps
  python3 python3-h5py python3-numpy
  gnuplot-nox nlohmann-json3-dev
  libhwy-dev python3-torch libopenblas0-pthread
  libsodium-dev
  clang libfuzzer-14-dev
  munge slurmctld slurmd slurm-client
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
