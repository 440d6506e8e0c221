#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what clang-format 14 makes of it
# (.clang-format: Google style, 100 columns); prints the files. `--fix`
# formats them in place instead. .ci/run runs the check.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
CLANG_FORMAT=${CLANG_FORMAT:-clang-format-14}
mapfile -t files < <(git ls-files '*.h' '*.cc')
if [ "${1:-}" = "--fix" ]; then
  "$CLANG_FORMAT" -i "${files[@]}"
  exit 0
fi
# One clang-format for all: it names each file it would change ("file:line:col: error: ...").
mapfile -t unformatted < <(
  "$CLANG_FORMAT" --dry-run --Werror "${files[@]}" 2>&1 |
    sed -n 's/^\([^ :]*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u || true)
if [ ${#unformatted[@]} -gt 0 ]; then
  printf 'not clang-formatted: %s\n' "${unformatted[@]}"
  echo "deploy/check_format.sh: ${#unformatted[@]} of ${#files[@]} files; deploy/check_format.sh --fix formats them"
  exit 1
fi
echo "deploy/check_format.sh: ${#files[@]} files formatted"
