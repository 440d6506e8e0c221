#!/usr/bin/env bash
# Installs buf (the Protocol Buffers linter: `cd proto && buf lint`, CTest
# deploy_buf_lint) from the npm registry into $LOCUS_TOOLS_DIR
# (/opt/locus-tools): Debian 12 has no buf package; npm's @bufbuild/buf
# carries the released binary. Idempotent; needs root for apt and /opt.
set -euo pipefail
TOOLS_DIR=${LOCUS_TOOLS_DIR:-/opt/locus-tools}
BUF_VERSION=1.75.0
BUF=$TOOLS_DIR/node_modules/.bin/buf

if [ -x "$BUF" ] && [ "$("$BUF" --version 2>/dev/null)" = "$BUF_VERSION" ]; then
  echo "deploy/install_buf.sh: buf $BUF_VERSION present ($BUF)"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if ! command -v npm > /dev/null; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends npm
fi
$SUDO mkdir -p "$TOOLS_DIR"
$SUDO npm install --prefix "$TOOLS_DIR" --no-audit --no-fund --loglevel=error \
  "@bufbuild/buf@$BUF_VERSION"
echo "deploy/install_buf.sh: $("$BUF" --version) at $BUF"
