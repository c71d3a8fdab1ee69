#!/usr/bin/env bash
# manpage.sh BIN OUT: writes the droprig(1) man page (troff). `droprig --manpage` makes it from the
# command tables that also make the usage lines and `droprig COMMAND --help` (src/cli/cli_man.c),
# so the page says what the help says. Run at build time.
set -euo pipefail
bin=$1
out=$2
"$bin" --manpage > "$out.tmp"
grep -q '^\.SH EXAMPLES' "$out.tmp"
mv "$out.tmp" "$out"
