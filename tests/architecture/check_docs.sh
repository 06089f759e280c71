#!/usr/bin/env bash
# The README and docs/ stand alone in a clone: the README opens with exactly the two set-up
# commands (scripts/demo, scripts/test), then the path of a real test; no document points
# outside the project (../shared is not in a clone; a line saying "when present" may name it as
# optional); every docs/*.md the README names exists.
# Usage: check_docs.sh SOURCE_DIR
set -uo pipefail
src=$1
fail=0
say() { printf '%s\n' "$*" >&2; fail=1; }

commands=$(sed -n '1,/^## /p' "$src/README.md" | grep -E '^    scripts/' | awk '{print $1}')
[[ "$commands" == $'scripts/demo\nscripts/test' ]] ||
  say "README.md: the first lines should give exactly scripts/demo and scripts/test, found: $commands"
grep -q '^## A real test, step by step' "$src/README.md" ||
  say "README.md: no '## A real test, step by step' section"
first_section=$(grep -m1 -E '^## ' "$src/README.md")
[[ "$first_section" == '## A real test, step by step' ]] ||
  say "README.md: the path of a real test should come first, found '$first_section'"
for f in "$src/README.md" "$src"/docs/*.md; do
  if grep -n '\.\./shared' "$f" | grep -v 'when present' >/dev/null; then
    say "$(realpath --relative-to="$src" "$f"): points to ../shared, which a clone does not have: $(grep -n '\.\./shared' "$f" | grep -v 'when present' | head -1)"
  fi
done
for d in $(grep -oE 'docs/[a-z-]+\.md' "$src/README.md" | sort -u); do
  [[ -f "$src/$d" ]] || say "README.md names $d, which does not exist"
done
((fail == 0)) && echo "docs stand alone"
exit $fail
