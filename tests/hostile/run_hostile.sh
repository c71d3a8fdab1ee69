#!/usr/bin/env bash
# run_hostile.sh: the hostile corpus against every command that reads campaign files and
# journals (tests/hostile/README.md). Each case must end within 20 s with exit 2, a message
# naming the file, nothing written (no output, no temporary, the input unchanged), never a
# crash; forged rows of an unfinished file resumed without a journal are dropped with a
# warning naming the file and run again (the table equals an undamaged run's), as damaged
# journal records are. Env: DROPRIG_BIN, DROPRIG_BUILD_DIR (make_hostile), DROPRIG_SOURCE_DIR;
# by hand: run_hostile.sh DROPRIG [BUILD_DIR] (e.g. build-asan/src/cli/droprig build-asan/tests).
set -u
bin=$(realpath "${1:-${DROPRIG_BIN:?}}") make=$(realpath "${2:-${DROPRIG_BUILD_DIR:-$(dirname "$0")/../../build/tests}}")/make_hostile
src=$(realpath "${DROPRIG_SOURCE_DIR:-$(dirname "$0")/../..}")/tests/hostile
work=$(mktemp -d "${TMPDIR:-/tmp}/droprig-hostile-XXXXXX") || exit 2
fails=0 cases=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# run NAME EXPECT FILE CMD...: CMD (droprig ARGS) within 20 s, exit EXPECT, FILE named in its output
run() {
  local name=$1 want=$2 file=$3
  shift 3
  cases=$((cases + 1))
  local t0=$SECONDS
  rm -rf "$work/out" && mkdir "$work/out"
  timeout -s KILL 20 "$bin" "$@" >"$work/log" 2>&1
  local rc=$? dt=$((SECONDS - t0))
  if [ "$rc" -ne "$want" ]; then
    fail "$name: droprig $* -> exit $rc (want $want, ${dt} s): $(head -c 400 "$work/log")"
  elif [ "$want" -ne 0 ] && ! grep -qF "$(basename "$file")" "$work/log"; then
    fail "$name: droprig $* -> the message does not name $(basename "$file"): $(head -c 400 "$work/log")"
  fi
  local left
  left=$(ls -A "$work/out")
  [ -z "$left" ] || fail "$name: droprig $* wrote $left"
}
cd "$work" || exit 2
cat >c.yaml <<'YAML'
sim.after_contact: 0.1
release.height: 1.0
campaign:
  trials: 8
  seed: 3
  paired: true
  device_mode: roll_pitch
  flush_every: 1
  store_timeseries: 2
dispersions:
  release.roll: uniform(-10, 10)
YAML
"$bin" campaign -c c.yaml -o good.h5 --threads 2 --quiet || { echo "no good file"; exit 1; }
mkdir hos
"$make" good.h5 hos || { echo "make_hostile failed"; exit 1; }
printf 'not an HDF5 file\n' >hos/text.h5
: >hos/empty.h5
head -c 3000 good.h5 >hos/truncated.h5
mkdir hos/folder.h5
# every case against every command that reads a campaign file: exit 2, nothing written
for f in hos/*.h5; do
  n=$(basename "$f" .h5)
  case $n in resume_*) continue ;; esac # what only --resume reads
  sum=$( [ -f "$f" ] && md5sum <"$f")
  run "$n replay" 2 "$f" replay "$f" --trial 0
  run "$n compare" 2 "$f" compare "$f" good.h5 -o out/cmp
  run "$n compare (second)" 2 "$f" compare good.h5 "$f" -o out/cmp
  run "$n report" 2 "$f" report "$f" -o out/rep --no-render --format md
  run "$n export" 2 "$f" export "$f" -o out/x.csv
  run "$n sensitivity" 2 "$f" sensitivity "$f" -o out/s.txt
  run "$n merge" 2 "$f" merge "$f" -o out/m.h5
  [ -f "$f" ] && [ "$(md5sum <"$f")" != "$sum" ] && fail "$n: the input was changed"
done
# --resume of an unfinished file without a journal: a file that cannot be the campaign's
# is refused (2) and left as it was
for n in rows_open resume_ts_cols index_f64 status_f64 not_compound no_trials text empty truncated; do
  [ -e "hos/$n.h5" ] || continue
  rm -rf r && mkdir r && cp -r "hos/$n.h5" r/out.h5 && cp c.yaml r/
  sum=$(md5sum <r/out.h5 2>/dev/null)
  (cd r && run "$n resume" 2 "out.h5" campaign -c c.yaml -o out.h5 --resume --quiet)
  [ "$(ls -A r | sort | tr '\n' ' ')" = "c.yaml out.h5 " ] || fail "$n resume: left behind: $(ls -A r)"
  [ "$(md5sum <r/out.h5 2>/dev/null)" = "$sum" ] || fail "$n resume: out.h5 was changed"
done
# forged rows (NaN result, status 99, two indices swapped): dropped with a warning, rerun
for n in resume_nan resume_status resume_perm; do
  rm -rf r && mkdir r && cp "hos/$n.h5" r/out.h5 && cp c.yaml r/
  (cd r && run "$n resume" 0 out.h5 campaign -c c.yaml -o out.h5 --resume --quiet)
  grep -q "warning: out.h5" "$work/log" || fail "$n resume: no warning naming out.h5: $(head -c 300 "$work/log")"
  h5dump -d /trials r/out.h5 | tail -n +3 >a.txt 2>/dev/null
  h5dump -d /trials good.h5 | tail -n +3 >b.txt 2>/dev/null
  cmp -s a.txt b.txt || fail "$n resume: /trials differs from an undamaged run's"
done
# damaged journals: a bad header or first record refused (2) with a hint and nothing changed;
# a damaged row in the middle or at the end costs only that row (a warning, the table whole)
rm -rf j && mkdir j && cp c.yaml j/
(cd j && strace -f -qq -o /dev/null -e trace=rename,renameat,renameat2 \
  -e inject=rename,renameat,renameat2:signal=KILL:when=1 "$bin" campaign -c c.yaml -o out.h5 --threads 2 \
  --quiet --checkpoint 0 >/dev/null 2>&1)
if [ -s j/out.h5.journal ]; then
  for w in header meta row:5 last; do
    rm -rf r && mkdir r && cp c.yaml r/ && python3 "$src/journal_flip.py" j/out.h5.journal r/out.h5.journal "$w" >/dev/null
    sum=$(md5sum <r/out.h5.journal)
    case $w in
    header | meta)
      (cd r && run "journal $w" 2 out.h5.journal campaign -c c.yaml -o out.h5 --resume --quiet)
      grep -qi "move" "$work/log" || fail "journal $w: no hint: $(head -c 300 "$work/log")"
      [ "$(md5sum <r/out.h5.journal)" = "$sum" ] || fail "journal $w: the journal was changed"
      [ ! -e r/out.h5 ] || fail "journal $w: out.h5 written"
      ;;
    *)
      (cd r && run "journal $w" 0 out.h5.journal campaign -c c.yaml -o out.h5 --resume --quiet)
      grep -q "kept [0-9]* whole records" "$work/log" || fail "journal $w: no counts: $(head -c 300 "$work/log")"
      h5dump -d /trials r/out.h5 | tail -n +3 >a.txt 2>/dev/null
      h5dump -d /trials good.h5 | tail -n +3 >b.txt 2>/dev/null
      cmp -s a.txt b.txt || fail "journal $w: /trials differs from an undamaged run's"
      ;;
    esac
  done
else
  echo "note: strace missing or the kill missed: journal cases skipped"
fi
echo "hostile: $cases command runs, $fails failures"
[ "$fails" -eq 0 ] && rm -rf "$work"
[ "$fails" -eq 0 ]
