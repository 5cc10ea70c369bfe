#!/usr/bin/env bash
# Runs the shipped example graphs and the main experiment with one affordflow binary into one
# directory, so that two builds (before and after a refactoring) can be compared file by file:
#   tools/dev/shipped_outputs.sh OLD/affordflow /tmp/before
#   tools/dev/shipped_outputs.sh NEW/affordflow /tmp/after
#   tools/dev/shipped_outputs.sh --compare /tmp/before /tmp/after
# Every run writes into the same scratch path (the command line and paths are recorded in the
# outputs) and is then moved to OUT. The wall times differ by nature: summary*.json and stderr logs
# are left out, and results.json / report.md are compared without their timing_s / "Timing"
# section; everything else must be byte-identical. Run from the project root.
set -uo pipefail
if [ "${1:-}" = "--compare" ]; then
  a="$2" b="$3" differ=0 same=0
  while IFS= read -r f; do
    case "$f" in */summary*.json | *stderr.log) continue ;; esac
    case "$f" in
      */results.json)
        python3 -c 'import json,sys
a,b=(json.load(open(p)) for p in sys.argv[1:3])
for r in (a,b): r.pop("timing_s",None)
sys.exit(a!=b)' "$a/$f" "$b/$f" && { same=$((same + 1)); continue; } ;;
      */report.md)
        cmp -s <(sed '/^## Timing/,/^## /{/^## [^T]/!d}' "$a/$f") \
          <(sed '/^## Timing/,/^## /{/^## [^T]/!d}' "$b/$f") && { same=$((same + 1)); continue; } ;;
    esac
    if cmp -s "$a/$f" "$b/$f"; then same=$((same + 1)); else echo "differs: $f"; differ=$((differ + 1)); fi
  done < <(cd "$a" && find . -type f | sort)
  while IFS= read -r f; do
    [ -e "$a/$f" ] || { echo "only in $b: $f"; differ=$((differ + 1)); }
  done < <(cd "$b" && find . -type f | sort)
  echo "$same files identical, $differ differ"
  [ "$differ" -eq 0 ]
  exit
fi
AF="$1" OUT="$2"
SCRATCH=/tmp/affordflow-shipped-outputs
rm -rf "$SCRATCH" && mkdir -p "$SCRATCH" "$OUT"
for g in graphs/examples/*.yaml; do
  name=$(basename "$g" .yaml)
  extra=()
  [ "$name" = replay_views ] && extra=(--set "recording=$SCRATCH/record_views/views.mcap")
  "$AF" run "$g" --out "$SCRATCH/$name" --threads 2 --quiet "${extra[@]}" >/dev/null \
    2>"$SCRATCH/$name.stderr.log" || echo "FAILED: $g"
done
"$AF" run graphs/experiments/drag_affordances.yaml --out "$SCRATCH/drag_affordances" --quiet \
  >/dev/null 2>"$SCRATCH/drag_affordances.stderr.log" || echo "FAILED: drag_affordances"
cp -r "$SCRATCH"/. "$OUT"/ && rm -rf "$SCRATCH"
