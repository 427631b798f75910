#!/usr/bin/env bash
# Installs every Debian package urbantoll needs to build, test and run.
# Idempotent and non-interactive; this is the only place that lists them.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format git
  # numerics and geodesy
  libeigen3-dev libsundials-dev libgeographiclib-dev
  # DDS: Fast DDS 2.9 + code generator; Cyclone DDS for interoperability tests
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools cyclonedds-dev cyclonedds-tools
  # maps and geometry
  libgeos-dev libosmium2-dev libprotozero-dev libexpat1-dev libbz2-dev zlib1g-dev libboost-dev
  # storage
  libsqlite3-dev sqlite3 libpq-dev postgresql
  # the charge records' hash chain (SHA-256, OpenSSL EVP)
  libssl-dev
  # application plumbing
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libcpp-httplib-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # peer receiver-data processor used as the reference in tests and benchmarks
  rtklib
  # test and demo scripts: arithmetic and checks (python3, standard library only), HTTP (/metrics)
  python3 curl
  # the HTML trip report's browser test (tests/cli/audit_report.sh): headless Chromium
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
