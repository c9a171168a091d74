#!/usr/bin/env bash
# The shared library exports exactly the rp_* functions the header declares, and nothing else.
set -eu
library=$1
header=$2
exported=$(nm -D --defined-only "$library" | awk '{print $3}' | grep -v '^$' | sort -u)
declared=$(grep -oE '^RP_API [^(]*\b(rp_[a-z0-9_]+)\(' "$header" | grep -oE 'rp_[a-z0-9_]+\($' | tr -d '(' | sort -u)
if [ "$exported" != "$declared" ]; then
  echo "check_symbols: exported symbols differ from the header's RP_API functions:"
  diff <(echo "$declared") <(echo "$exported") || true
  exit 1
fi
echo "check_symbols: ok, $(echo "$exported" | wc -l) symbols, all declared rp_* functions"
