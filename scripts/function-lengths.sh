#!/usr/bin/env bash
# Lists the functions in a source tree that are longer than a limit (lines from the signature to
# the closing brace, as Universal Ctags sees them), longest first; exits 1 when there is one.
# Usage: scripts/function-lengths.sh [DIR [MAX_LINES [KNOWN_FILE]]]   (defaults: src 80, none)
# Paths in KNOWN_FILE are as ctags prints them for DIR (run from the repository root: src/...).
# The ctest test `function_length` runs it on src/: a function past 80 lines is a design smell
# (it should read as a list of named steps). KNOWN_FILE lists functions still waiting to be
# split, one "path name" a line (# comments): they are reported but do not fail, and a listed
# function that is no longer too long fails, so the list only ever shrinks.
set -euo pipefail
dir=${1:-src}
max=${2:-80}
known=${3:-}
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
known_list=""
if [[ -n "$known" ]]; then
  [[ -f "$known" ]] || { echo "function-lengths: $known does not exist" >&2; exit 2; }
  known_list=$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$known")
fi
failed=0
new=""
while IFS= read -r row; do
  [[ -z "$row" ]] && continue
  read -r _ _ place name <<< "$row"
  file=${place%%:*}
  if grep -qxF "$file $name" <<< "$known_list"; then
    echo "known (to be split): $row"
  else
    new+="$row"$'\n'
  fi
done <<< "$long"
if [[ -n "$new" ]]; then
  echo "functions in $dir longer than $max lines:"
  printf '%s' "$new"
  failed=1
fi
while IFS= read -r entry; do
  [[ -z "$entry" ]] && continue
  if ! grep -q " ${entry%% *}:[0-9]*  ${entry#* }\$" <<< "$long"; then
    echo "$known lists \"$entry\", which is no longer longer than $max lines: remove it"
    failed=1
  fi
done <<< "$known_list"
[[ $failed -eq 0 ]] || exit 1
echo "function-lengths: no function in $dir is longer than $max lines${known_list:+ (besides the known ones above)}"
