#!/usr/bin/env bash
# Fails when a tracked C++ file is not formatted with the committed .clang-format.
# Usage: tools/check-format.sh [clang-format executable]. Exit 77 (skipped) outside a git checkout.
set -euo pipefail
cf=${1:-clang-format}
cd "$(dirname "$0")/.."
files=$(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null) || exit 77
[ -n "$files" ] || exit 0
# shellcheck disable=SC2086
"$cf" --dry-run --Werror $files
