#!/usr/bin/env bash
# Installs Locus's build and test dependencies from Debian 12 packages.
# Idempotent: packages already present are left alone. Needs root (apt).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libopencv-dev libabsl-dev librocksdb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libgdal-dev
  libssl-dev openssl
  # Logging (program/logging.h) and the /metrics HTTP port (server/observability/).
  libspdlog-dev libcpp-httplib-dev
  # promtool, which checks the /metrics text in the tests.
  prometheus
  # The PostgreSQL + PostGIS frame store (libpq) and the real cluster its
  # tests start (tests/support/postgres_cluster.sh: initdb, pg_ctl, psql).
  libpq-dev postgresql-15 postgresql-client-15 postgresql-15-postgis-3
  python3-numpy python3-grpcio python3-protobuf python3-setuptools
  # The sanitizer and fuzzing builds (deploy/sanitize.sh, deploy/fuzz.sh):
  # clang++ and its runtimes (ASan, UBSan, TSan, libFuzzer).
  clang-14 libclang-rt-14-dev
  # Packaging and the tree checks (tests/deploy, tests/tree, .ci/run): CPack's
  # dpkg-shlibdeps, systemd-analyze for the units, YAML for compose and
  # Kubernetes files, clang-format and clang-tidy; Clang's and LLVM's headers
  # for deploy/clang_tidy_main_file.cc, the plugin deploy/clang_tidy.sh builds.
  dpkg-dev systemd python3-yaml clang-format-14 clang-tidy-14 libclang-14-dev llvm-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deploy/install_deps.sh: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "deploy/install_deps.sh: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
