#!/usr/bin/env bash
# The shared library exports exactly the symbols listed in tests/exported_symbols.txt, and the
# header declares exactly those: a symbol removed, renamed or added on either side fails with a
# diff. Changing the list is a deliberate edit (and the ABI rules in raypick.h say what it implies).
set -eu
library=$1
header=$2
expected_file=$3
expected=$(grep -v '^#' "$expected_file" | grep -v '^$' | sort -u)
exported=$(nm -D --defined-only "$library" | awk '{print $3}' | grep -v '^$' | sort -u)
declared=$(grep -oE '^RP_API [^(]*\b(rp_[a-z0-9_]+)\(' "$header" | grep -oE 'rp_[a-z0-9_]+\($' | tr -d '(' | sort -u)
status=0
if [ "$exported" != "$expected" ]; then
  echo "check_symbols: the library's exports differ from $expected_file (- listed, + exported):"
  diff <(echo "$expected") <(echo "$exported") || true
  status=1
fi
if [ "$declared" != "$expected" ]; then
  echo "check_symbols: the header's RP_API functions differ from $expected_file (- listed, + declared):"
  diff <(echo "$expected") <(echo "$declared") || true
  status=1
fi
[ $status -eq 0 ] && echo "check_symbols: ok, $(echo "$expected" | wc -l) symbols, as listed and declared"
exit $status
