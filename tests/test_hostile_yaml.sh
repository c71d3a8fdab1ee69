#!/usr/bin/env bash
# test_hostile_yaml.sh: the YAML and --set hostile corpus (tests/hostile/yaml/*.yaml and
# tests/hostile/yaml/set_values.txt, one --set value a line) run against every command that reads
# a scenario: trial, rig, config, render, campaign, sweep (and replay for --set). Each case must
# exit 2 within 10 s (a crash or signal is reported as such), write nothing (no -o file, journal,
# parts folder or render folder), and name the file (YAML) or the key / --set (values); run_*.yaml
# are refused by the commands that run a trial only (rig and config print them). Run by
# ctest (DROPRIG_BIN, DROPRIG_SOURCE_DIR); also under the sanitizer build.
set -u
bin="${DROPRIG_BIN:?run through ctest}"
src="${DROPRIG_SOURCE_DIR:?run through ctest}"
work=$(mktemp -d "${TMPDIR:-/tmp}/droprig_hostile.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fails=0 n=0
smoke="$src/config/smoke.yaml" study="$src/config/study-gains.yaml"
"$bin" campaign -c "$smoke" -o ok.h5 --trials 1 --quiet || { echo "cannot make ok.h5"; exit 1; }

# run NAME WANT_TEXT ARGS...: exit 2, nothing written, stderr contains WANT_TEXT
run() {
  local name="$1" want="$2"
  shift 2
  n=$((n + 1))
  rm -rf out.h5 out.h5.journal out.h5.parts rdir
  timeout -k 1 10 "$bin" "$@" > stdout 2> stderr
  local rc=$? why=""
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then why="hung (killed after 10 s)"
  elif [ "$rc" -ge 128 ]; then why="crashed: signal $((rc - 128))"
  elif [ "$rc" -ne 2 ]; then why="exit $rc (want 2)"
  elif [ -e out.h5 ] || [ -e out.h5.journal ] || [ -e out.h5.parts ] || [ -e rdir ]; then why="wrote output"
  elif ! grep -Fq -- "$want" stderr; then why="message does not name '$want'"
  elif [ "$(wc -l < stderr)" -gt 3 ]; then why="more than 3 lines of message"
  fi
  if [ -n "$why" ]; then
    echo "FAIL $name: $why: $(head -c 300 stderr)"
    fails=$((fails + 1))
  fi
}

for f in "$src"/tests/hostile/yaml/*.yaml; do
  b=$(basename "$f")
  run "trial -c $b" "$b" trial -c "$f"
  case "$b" in # run_*.yaml: a model can be built (rig, config) but no trial run (dr_spec_check_runnable)
    run_*) ;;
    *) run "rig -c $b" "$b" rig -c "$f"
       run "config -c $b" "$b" config -c "$f" ;;
  esac
  run "render -c $b" "$b" render -c "$f" -o rdir
  run "campaign -c $b" "$b" campaign -c "$f" -o out.h5 --quiet
  run "sweep -c $b" "$b" sweep -c "$f" -o out.h5 --quiet
done

while IFS= read -r v; do
  case "$v" in "#"*) continue ;; esac
  key=${v%%=*}
  [ -n "$key" ] && [ "$key" != "$v" ] || key="--set"
  [ "$key" = "." ] && key="--set"
  run "trial --set '$v'" "$key" trial --set "$v"
  run "rig --set '$v'" "$key" rig --set "$v"
  run "config --set '$v'" "$key" config --set "$v"
  run "render --set '$v'" "$key" render --set "$v" -o rdir
  run "campaign --set '$v'" "$key" campaign -c "$smoke" --set "$v" -o out.h5 --quiet
  run "sweep --set '$v'" "$key" sweep -c "$study" --set "$v" -o out.h5 --quiet
  run "replay --set '$v'" "$key" replay ok.h5 --trial 0 --set "$v"
done < "$src/tests/hostile/yaml/set_values.txt"
echo "$n runs, $fails failed"
[ "$fails" -eq 0 ]
