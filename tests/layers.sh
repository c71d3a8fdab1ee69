#!/usr/bin/env bash
# layers.sh: the include graph follows the README's layer picture (arrows one way). For each
# layer, the project headers its files include must come from that layer or one below it;
# <hdf5.h> only in montecarlo/; Bullet only in src/physics/. Fails naming file and include.
set -u
root="${1:-$(dirname "$0")/..}"
cd "$root" || exit 2
names() { for d in "$@"; do ls "$d"/*.h 2>/dev/null; done | xargs -n1 basename | sort -u; }
core=$( (names src; echo physics/phys.h) | sort -u)  # the physics layer's other headers are its own
render=$(names src/render)
film=$(names src/film)
mc=$(names montecarlo)
an=$(names analysis)
fails=0
# check DIR "allowed header names..."
check() {
  local dir=$1 allowed=$2 f inc
  for f in "$dir"/*.c "$dir"/*.h "$dir"/*.cpp; do
    [ -e "$f" ] || continue
    while IFS= read -r inc; do
      base=${inc#../}
      if ! grep -qxF "$base" <<<"$allowed"; then
        echo "FAIL: $f includes \"$inc\" from a layer above or beside it"
        fails=$((fails + 1))
      fi
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
    if [ "$dir" != montecarlo ] && grep -q '^#include <hdf5' "$f"; then
      echo "FAIL: $f includes <hdf5.h> (only montecarlo/ reads or writes HDF5)"; fails=$((fails + 1))
    fi
    if [ "$dir" != src/physics ] && grep -q '^#include <\(btBullet\|bullet/\|LinearMath\|BulletDynamics\)' "$f"; then
      echo "FAIL: $f includes Bullet (only src/physics/ does)"; fails=$((fails + 1))
    fi
  done
}
check src/physics "$(printf '%s\ndr_assert.h\n' "$(names src/physics)")"
check src/render "$(printf '%s\ndr_assert.h\nmathx.h\n' "$render")"
check src "$core"
check src/film "$(printf '%s\n%s\n%s\n' "$core" "$render" "$film")"
check montecarlo "$(printf '%s\n%s\n' "$core" "$mc")"
check analysis "$(printf '%s\n%s\n%s\n' "$core" "$mc" "$an")"
n=$(cat src/*.c src/*.h src/physics/* src/render/* src/film/* montecarlo/* analysis/*.c analysis/*.h 2>/dev/null | grep -c '^#include "')
echo "layers: $n project includes checked, $fails against the layer picture"
[ "$fails" -eq 0 ]
