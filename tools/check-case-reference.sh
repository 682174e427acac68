#!/usr/bin/env bash
# Fails when the key table in docs/case-file.md differs from what the declarations generate.
# Usage: tools/check-case-reference.sh CAPSIM_COUPLER DOCS_FILE
set -euo pipefail
coupler=$1 doc=$2
diff <("$coupler" --case-reference) \
     <(sed -n '/^<!-- BEGIN generated/,/^<!-- END generated/p' "$doc" | sed '1d;$d') ||
    { echo "docs/case-file.md is out of date: regenerate its table with capsim-coupler --case-reference" >&2; exit 1; }
