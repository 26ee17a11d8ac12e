#!/usr/bin/env bash
# usage: production_binary_test.sh PRODUCTION_BINARY SITL_BINARY
# The production inference service links no OMPL and holds no simulator, world or expert code;
# the SITL variant does hold the expert (so a broken check cannot pass by finding nothing).
set -u
production=$1 sitl=$2
status=0
sitl_pattern='aeroact::(sim|world|expert)::'
if ldd "$production" | grep -i ompl; then
  echo "FAIL: $production links OMPL"; status=1
fi
count=$(nm -C "$production" | grep -cE "$sitl_pattern")
if [ "$count" != 0 ]; then
  echo "FAIL: $production has $count SITL symbols, e.g.:"; nm -C "$production" | grep -E "$sitl_pattern" | head -5; status=1
fi
sitl_count=$(nm -C "$sitl" | grep -cE 'aeroact::expert::')
if [ "$sitl_count" = 0 ]; then
  echo "FAIL: $sitl has no aeroact::expert:: symbol: the check finds nothing"; status=1
fi
ldd "$sitl" | grep -qi ompl || { echo "FAIL: $sitl does not link OMPL: the check finds nothing"; status=1; }
[ $status = 0 ] && echo "ok: $production: no OMPL, no SITL symbols; $sitl: $sitl_count expert symbols, OMPL linked"
exit $status
