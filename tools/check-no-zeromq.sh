#!/usr/bin/env bash
# Fails when one of the given programs needs the ZeroMQ library at run time (ldd lists libzmq): the physics
# libraries and the programs built on them alone link no ZeroMQ (docs/architecture.md, modules).
set -euo pipefail
status=0
for program in "$@"; do
    [ -x "$program" ] || { echo "no program $program"; status=1; continue; }
    # ldd's whole output first: `ldd | grep -q` under pipefail fails when grep stops reading early.
    deps=$(ldd "$program")
    if grep -q 'libzmq' <<<"$deps"; then
        echo "$program links ZeroMQ:"; grep 'libzmq' <<<"$deps"; status=1
    else
        echo "$program: no ZeroMQ"
    fi
done
exit $status
