#!/usr/bin/env bash
# public_headers.sh CC CXX INCLUDE_DIR: each public header include/droprig/NAME.h compiles
# alone, from a generated one-line .c (twice included: its guard), as C11 with -Wall -Wextra
# -Wpedantic -Werror and only INCLUDE_DIR on the path, so it needs no internal header, no
# Bullet and no HDF5; and as C++17 (its extern "C" block). No Bullet (bt*) or HDF5 (hid_t,
# herr_t, H5*) name appears in a public header. Fails naming the header and the message.
set -u
cc=$1 cxx=$2 inc=$3
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0
for h in "$inc"/droprig/*.h; do
  name=$(basename "$h")
  n=$((n + 1))
  printf '#include <droprig/%s>\n#include <droprig/%s>\n' "$name" "$name" > "$tmp/one.c"
  if ! out=$("$cc" -std=c11 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -I"$inc" "$tmp/one.c" 2>&1); then
    echo "FAIL: droprig/$name does not compile alone as C11:"; echo "$out"; fails=$((fails + 1))
  fi
  cp "$tmp/one.c" "$tmp/one.cpp"
  if ! out=$("$cxx" -std=c++17 -Wall -Wextra -Werror -fsyntax-only -I"$inc" "$tmp/one.cpp" 2>&1); then
    echo "FAIL: droprig/$name does not compile alone as C++17:"; echo "$out"; fails=$((fails + 1))
  fi
  # names outside comments and strings
  if sed 's://.*$::; s:/\*.*\*/::g' "$h" | grep -v '^ *\*' | grep -nE '\b(bt[A-Z][A-Za-z0-9_]*|hid_t|herr_t|hsize_t|H5[A-Za-z0-9_]*)\b'; then
    echo "FAIL: droprig/$name names a Bullet or HDF5 type"; fails=$((fails + 1))
  fi
done
[ "$n" -gt 0 ] || { echo "FAIL: no headers in $inc/droprig"; exit 1; }
echo "public headers: $n compiled alone as C11 and C++17, $fails failures"
[ "$fails" -eq 0 ]
