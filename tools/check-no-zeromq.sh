#!/usr/bin/env bash
# Fails when one of the given programs needs the ZeroMQ library at run time (ldd lists libzmq): the physics
# libraries and the programs built on them alone link no ZeroMQ (docs/architecture.md, modules).
set -euo pipefail
status=0
for program in "$@"; do
    [ -x "$program" ] || { echo "no program $program"; status=1; continue; }
    if ldd "$program" | grep -q 'libzmq'; then
        echo "$program links ZeroMQ:"; ldd "$program" | grep 'libzmq'; status=1
    else
        echo "$program: no ZeroMQ"
    fi
done
exit $status
