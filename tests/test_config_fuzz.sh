#!/usr/bin/env bash
# test_config_fuzz.sh: hostile config files (tests/fuzz_yaml/*.yaml: alias loop and bomb,
# deep nesting, NUL byte, huge numbers, duplicate keys, a second document, wrong vector
# lengths, contradictory keys, ...) plus /dev/zero, a directory, a FIFO and a 2 MiB file.
# Each must make `droprig trial -c F` and `droprig campaign -c F -o OUT` exit 2 within 5 s
# (no crash, no hang, no output file), with a message naming the file (content errors:
# FILE:LINE: and the key; `trial` given a campaign file says it is one). Run by ctest (DROPRIG_BIN, DROPRIG_SOURCE_DIR); also under the
# sanitizer build.
set -u
bin="${DROPRIG_BIN:?run through ctest}"
src="${DROPRIG_SOURCE_DIR:?run through ctest}"
work=$(mktemp -d "${TMPDIR:-/tmp}/droprig_fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0 n=0
mkfifo "$work/fifo.yaml"
head -c $((2 * 1024 * 1024)) /dev/zero | tr '\0' '#' > "$work/big.yaml"
mkdir "$work/dir.yaml"
check() { # path, 1 when the message must name FILE:LINE: and a key
  local f="$1" located="$2" cmd
  for cmd in trial campaign; do
    n=$((n + 1))
    local out="$work/out.h5" t0 t1 rc msg
    rm -f "$out"
    t0=$(date +%s%N)
    if [ "$cmd" = trial ]; then
      timeout -k 1 5 "$bin" trial -c "$f" > "$work/stdout" 2> "$work/stderr"; rc=$?
    else
      timeout -k 1 5 "$bin" campaign -c "$f" -o "$out" --quiet > "$work/stdout" 2> "$work/stderr"; rc=$?
    fi
    t1=$(date +%s%N)
    msg=$(head -c 400 "$work/stderr")
    local base why=""
    base=$(basename "$f")
    if [ "$rc" -ne 2 ]; then why="exit $rc (want 2)"
    elif [ -e "$out" ] || [ -e "$out.journal" ]; then why="wrote an output file"
    elif [ "$cmd" = trial ] && grep -Fq "is a campaign file" "$work/stderr"; then : # trial says what the file is
    elif [ "$located" = 1 ] && ! grep -Eq "\.yaml:[0-9]+: (.*key '|campaign\.|dispersions\.)" "$work/stderr"; then why="no FILE:LINE: key '...'"
    elif ! grep -Fq "$base" "$work/stderr" && ! grep -Fq ".yaml" "$work/stderr"; then why="does not name the file"
    fi
    if [ -n "$why" ]; then
      echo "FAIL $cmd -c $f: $why: $msg"
      fails=$((fails + 1))
    else
      echo "ok   $cmd -c $base ($(( (t1 - t0) / 1000000 )) ms): $msg"
    fi
  done
}
for f in "$src"/tests/fuzz_yaml/*.yaml; do
  case "$(basename "$f")" in
    nul_byte.yaml | second_document.yaml) check "$f" 0 ;; # file:line, no key to name
    *) check "$f" 1 ;;
  esac
done
check /dev/zero 0
check "$work/dir.yaml" 0
check "$work/fifo.yaml" 0
check "$work/big.yaml" 0
echo "$n runs, $fails failed"
[ "$fails" -eq 0 ]
