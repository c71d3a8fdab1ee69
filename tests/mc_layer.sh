#!/usr/bin/env bash
# mc_layer.sh: inside montecarlo/ only the HDF5 layer (h5util.h/.c helpers, h5log.c writer,
# h5read.c reader) includes <hdf5.h> or h5util.h; schema.c and the rest reach HDF5 through
# h5log.h / h5read.h only. Fails naming the file.
cd "${1:-$(dirname "$0")/..}/montecarlo" || exit 2
fails=0
for f in *.c *.h; do
  case "$f" in h5util.h | h5util.c | h5log.c | h5read.c) continue ;; esac
  if grep -q '^#include [<"]\(hdf5\|H5[A-Za-z]*\|h5util\)\.h' "$f" || grep -q '\bH5[A-Z][a-z]*[a-z0-9_]*(' "$f"; then
    echo "FAIL: montecarlo/$f uses HDF5 directly (only h5util.c, h5log.c and h5read.c do)"
    fails=$((fails + 1))
  fi
done
for f in schema.c schema.h; do
  grep -q 'hid_t\|hdf5' "$f" && { echo "FAIL: montecarlo/$f mentions HDF5 (the schema has none)"; fails=$((fails + 1)); }
done
echo "mc_layer: $fails files outside the HDF5 layer use HDF5"
[ "$fails" -eq 0 ]
