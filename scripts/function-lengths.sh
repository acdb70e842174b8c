#!/usr/bin/env bash
# Lists the functions in a source tree that are longer than a limit (lines from the signature to
# the closing brace, as Universal Ctags sees them), longest first; exits 1 when there is one.
# Usage: scripts/function-lengths.sh [DIR [MAX_LINES]]   (defaults: src 80)
# The ctest test `function_length` runs it on src/: a function past 80 lines is a design smell
# (it should read as a list of named steps).
set -euo pipefail
dir=${1:-src}
max=${2:-80}
command -v ctags >/dev/null || { echo "function-lengths: needs Universal Ctags (package universal-ctags)" >&2; exit 2; }
ctags --version 2>/dev/null | grep -q "Universal Ctags" || { echo "function-lengths: ctags is not Universal Ctags" >&2; exit 2; }
[[ -d "$dir" ]] || { echo "function-lengths: $dir is not a folder" >&2; exit 2; }
long=$(ctags -R --languages=C++ --kinds-C++=f --fields=+ne --extras=-F -o - "$dir" |
  awk -F'\t' -v max="$max" '{
    line = 0; end = 0
    for (i = 4; i <= NF; i++) {
      if ($i ~ /^line:/) line = substr($i, 6)
      if ($i ~ /^end:/) end = substr($i, 5)
    }
    if (end > 0 && end - line + 1 > max) printf "%d lines  %s:%d  %s\n", end - line + 1, $2, line, $1
  }' | sort -rn)
if [[ -n "$long" ]]; then
  echo "functions in $dir longer than $max lines:"
  echo "$long"
  exit 1
fi
echo "function-lengths: no function in $dir is longer than $max lines"
