#!/usr/bin/env bash
# layers.sh: the include graph follows the README's layer picture (arrows one way). For each
# layer, the project headers its files include must come from that layer or one below it;
# <hdf5.h> only in montecarlo/ (and the two tests that craft foreign files); Bullet only in
# src/physics/. Below every layer sit the public headers include/droprig/*.h: any file may
# include them (<droprig/NAME.h>), and they include only each other and C standard headers.
# A layer's private header (*_internal.h, *_impl.h, h5util.h) is included only from its own
# directory. src/cli/ may use every library layer; tests/ may include any project header
# (tests of internals are fine) but each must exist, and never Bullet; test_public_api.c only
# public ones. Fails naming file and
# include. (That each public header compiles alone as C11: tests/public_headers.sh.)
set -u
root="${1:-$(dirname "$0")/..}"
cd "$root" || exit 2
names() { for d in "$@"; do ls "$d"/*.h 2>/dev/null; done | xargs -n1 basename | sort -u; }
core=$( (names src; echo physics/phys.h) | sort -u)  # the physics layer's other headers are its own
render=$(names src/render)
film=$(names src/film)
mc=$(names montecarlo)
an=$(names analysis)
cli=$(names src/cli)
public=$(names include/droprig)
# C11's standard headers (7.1.2), the only system headers a public header may include
std="assert.h complex.h ctype.h errno.h fenv.h float.h inttypes.h iso646.h limits.h locale.h math.h
setjmp.h signal.h stdalign.h stdarg.h stdatomic.h stdbool.h stddef.h stdint.h stdio.h stdlib.h
stdnoreturn.h string.h tgmath.h threads.h time.h uchar.h wchar.h wctype.h"
raw_hdf5_tests="test_h5log.c test_report.c"  # craft foreign HDF5 files with the raw API
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
private() { [[ $1 == *_internal.h || $1 == *_impl.h || $1 == h5util.h ]]; }
# the <droprig/...> includes of f: each must be a public header
check_public_includes() {
  local f=$1 inc
  while IFS= read -r inc; do
    grep -qxF "$inc" <<<"$public" || fail "$f includes <droprig/$inc>, which is not a public header (include/droprig/)"
  done < <(sed -n 's/^#include <droprig\/\([^>]*\)>.*/\1/p' "$f")
}
# check DIR "allowed header names..."
check() {
  local dir=$1 allowed=$2 f inc base
  for f in "$dir"/*.c "$dir"/*.h "$dir"/*.cpp; do
    [ -e "$f" ] || continue
    while IFS= read -r inc; do
      base=${inc#../}
      if ! grep -qxF "$base" <<<"$allowed"; then
        fail "$f includes \"$inc\" from a layer above or beside it"
      elif private "$(basename "$base")" && [ ! -e "$dir/$base" ]; then
        fail "$f includes \"$inc\", private to another layer's directory"
      fi
    done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
    check_public_includes "$f"
    if grep -q '^#include <hdf5' "$f" && [ "$dir" != montecarlo ] &&
       ! { [ "$dir" = tests ] && grep -qw "$(basename "$f")" <<<"$raw_hdf5_tests"; }; then
      fail "$f includes <hdf5.h> (only montecarlo/ reads or writes HDF5)"
    fi
    if [ "$dir" != src/physics ] && grep -q '^#include <\(btBullet\|bullet/\|LinearMath\|BulletDynamics\|BulletCollision\)' "$f"; then
      fail "$f includes Bullet (only src/physics/ does)"
    fi
  done
}
# the public headers: only each other ("NAME.h" or <droprig/NAME.h>) and C standard headers
for f in include/droprig/*.h; do
  [ -e "$f" ] || { fail "no public headers in include/droprig/"; break; }
  while IFS= read -r inc; do
    grep -qxF "$inc" <<<"$public" || fail "$f includes \"$inc\", not a public header"
  done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
  check_public_includes "$f"
  while IFS= read -r inc; do
    case "$inc" in droprig/*) continue ;; esac
    grep -qw -- "$inc" <<<"$std" || fail "$f includes <$inc>: a public header includes only public and C standard headers"
  done < <(sed -n 's/^#include <\([^>]*\)>.*/\1/p' "$f")
done
check src/physics "$(printf '%s\ndr_assert.h\n' "$(names src/physics)")"
check src/render "$(printf '%s\ndr_assert.h\nmathx.h\n' "$render")"
check src "$core"
check src/film "$(printf '%s\n%s\n%s\n' "$core" "$render" "$film")"
check montecarlo "$(printf '%s\n%s\n' "$core" "$mc")"
check analysis "$(printf '%s\n%s\n%s\n' "$core" "$mc" "$an")"
check src/cli "$(printf '%s\n%s\n%s\n%s\n%s\n%s\n' "$core" "$render" "$film" "$mc" "$an" "$cli")"
# tests: any project header that exists (physics/ and render/ ones by their directory), and
# their own; a private header of a layer counts as the test reaching into it, which is allowed
all=$(printf '%s\n' "$core" "$render" "$film" "$mc" "$an" "$cli" "$(names tests)" \
  "$(cd src && ls physics/*.h render/*.h film/*.h 2>/dev/null)" | sort -u)
for f in tests/*.c tests/*.h; do
  [ -e "$f" ] || continue
  while IFS= read -r inc; do
    grep -qxF "$inc" <<<"$all" || fail "$f includes \"$inc\", which no layer has"
  done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f")
  check_public_includes "$f"
  if grep -q '^#include <hdf5' "$f" && ! grep -qw "$(basename "$f")" <<<"$raw_hdf5_tests"; then
    fail "$f includes <hdf5.h> (only montecarlo/ and the raw-file tests $raw_hdf5_tests)"
  fi
  if grep -q '^#include <\(btBullet\|bullet/\|LinearMath\|BulletDynamics\|BulletCollision\)' "$f"; then
    fail "$f includes Bullet (tests reach it through src/physics/phys.h)"
  fi
done
# the public-API program: <droprig/...>, the test harness and system headers, nothing internal
while IFS= read -r inc; do
  [ "$inc" = dr_test.h ] || fail "tests/test_public_api.c includes \"$inc\": it uses the public headers only"
done < <(sed -n 's/^#include "\([^"]*\)".*/\1/p' tests/test_public_api.c 2>/dev/null)
n=$(cat include/droprig/*.h src/*.c src/*.h src/physics/* src/render/* src/film/* montecarlo/* analysis/*.c analysis/*.h \
  src/cli/*.c src/cli/*.h tests/*.c tests/*.h 2>/dev/null | grep -c '^#include ["<]droprig/\|^#include "')
echo "layers: $n project includes checked (include/droprig, src, montecarlo, analysis, src/cli, tests), $fails against the layer picture"
[ "$fails" -eq 0 ]
