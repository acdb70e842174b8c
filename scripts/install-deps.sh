#!/usr/bin/env bash
# Installs every Debian 12 package carbench needs to build, test and run.
# Idempotent: when everything is present it only runs dpkg-query and exits.
# Usage: scripts/install-deps.sh [--slurm] [--check]
#   --slurm  also Slurm and munge (slurm-wlm, munge), for the Slurm test and scripts/slurm-local.sh;
#            `make test` passes it, `make demo` does not. On a machine with systemd, installing
#            them enables the packaged munge/slurmctld/slurmd services; the test does not use those
#            (it runs its own cluster in a temporary folder, on its own ports).
#   --check  list what is missing, exit 1 if anything is
set -euo pipefail

check=0
slurm=0
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    --slurm) slurm=1 ;;
    *) echo "install-deps: unknown option '$arg' (allowed: --slurm, --check)" >&2; exit 2 ;;
  esac
done

PACKAGES=(
  build-essential cmake pkg-config
  libmujoco-dev
  libeigen3-dev
  libpcl-dev
  libceres-dev
  liburdfdom-dev
  # src/sim reads URDF <gazebo> tags and BARN's Gazebo worlds with tinyxml2 (find_package(tinyxml2))
  libtinyxml2-dev
  libassimp-dev
  libosmesa6-dev
  nlohmann-json3-dev
  libcli11-dev
  libspdlog-dev libfmt-dev
  libgtest-dev
  libbenchmark-dev
  libnanoflann-dev
  libnlopt-dev
  libssl-dev
  libyaml-cpp-dev libpng-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev
  parallel
  # CARMEN logs: carbench slam / eval-relations decompress .xz (and .gz, gzip is essential) through xz
  xz-utils
  # scripts/function-lengths.sh (the function_length test)
  universal-ctags
  # ROS 1 bags (src/io, required): rosbag_storage, the message headers, and what its headers include
  librosbag-storage-dev libroscpp-core-dev libconsole-bridge-dev pluginlib-dev
  libgeometry-msgs-dev libsensor-msgs-dev libnav-msgs-dev libtf2-msgs-dev libros-rosgraph-msgs-dev libstd-msgs-dev
  libament-index-cpp-dev librcutils-dev libboost-system-dev
  # Debian's rosbag Python tool: the io test reads our bags back with it
  python3-rosbag
  # headless browser: the report test renders the HTML pages (tests/report/test_browser.cc)
  chromium
)
# Optional (--slurm): a real single-node Slurm for tests/batch/slurm/test_slurm.cc
SLURM_PACKAGES=(slurm-wlm munge)
[[ $slurm -eq 1 ]] && PACKAGES+=("${SLURM_PACKAGES[@]}")

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)
  [[ "$status" == ii* ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

if [[ $check -eq 1 ]]; then
  echo "install-deps: missing: ${missing[*]}"
  exit 1
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install packages" >&2; exit 2; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
