#!/usr/bin/env bash
# The layering of the source areas: fails, naming the file and the include, when
#   - a file under engine/, nodes/, dds/ or mcap/ includes the simulator (affordflow/sim/... or
#     any header of sim/, e.g. sim/nodes/sim_port_types.h): the core node library builds without
#     the simulator;
#   - a file under engine/ includes anything of nodes/, sim/, dds/ or mcap/;
#   - a file under nodes/ includes anything of dds/ or mcap/;
#   - a file of the simulator (sim/, but for sim/service/, the simulator over DDS, which is the
#     one part that knows both) includes anything of dds/ or mcap/: sim, dds and mcap are peers.
# An include belongs to the area holding the file it names: the includer's own directory first,
# else every file of the five areas whose path ends with the included path ("perception/icp.h" is
# nodes/, "affordflow/sim/camera.h" is sim/); an include found in the includer's own area is
# fine. affordflow/sim/, affordflow/dds/ and affordflow/mcap/ includes count even when no such
# file exists. Includes of files outside the areas (system, third-party) are not checked.
# Usage: layering_test.sh [PROJECT_ROOT]   (default: the current directory)
set -u
ROOT="${1:-.}"
cd "$ROOT" || exit 2

SIM_EXCEPTIONS=""  # files outside sim/ allowed to include the simulator: none

AREAS=(engine nodes sim dds mcap)
for a in "${AREAS[@]}"; do
  if [ ! -d "$a" ]; then
    echo "FAIL: $(pwd)/$a is not a directory (run from the project root)"
    exit 2
  fi
done

FILES=$(mktemp)
trap 'rm -f "$FILES"' EXIT
find "${AREAS[@]}" -type f | LC_ALL=C sort >"$FILES"

# Include lines of the checked areas' sources: FILE:LINE:#include ...
grep -n -H -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]' \
  $(grep -E '^(engine|nodes|dds|mcap|sim)/.*\.(h|hpp|cpp|cc|cxx|inl)$' "$FILES") |
  awk -v files="$FILES" -v exceptions="$SIM_EXCEPTIONS" '
    function area(path) { return substr(path, 1, index(path, "/") - 1) }
    function dirname(path) { sub(/\/[^\/]*$/, "", path); return path }
    function fail(msg) { print "FAIL: " msg; ++failures }
    BEGIN {
      while ((getline f < files) > 0) all[++n] = f
      split(exceptions, ex, " ")
      for (i in ex) sim_exception[ex[i]] = 1
    }
    {
      # FILE:LINE:TEXT (paths in this project have no colons)
      file = $0; sub(/:.*/, "", file)
      rest = substr($0, length(file) + 2)
      line = rest; sub(/:.*/, "", line)
      inc = substr(rest, length(line) + 2)
      sub(/^[^<"]*[<"]/, "", inc); sub(/[>"].*$/, "", inc)
      ++checked
      from = area(file)
      delete to
      own = dirname(file) "/" inc
      found_own = 0
      for (i = 1; i <= n; ++i) if (all[i] == own) found_own = 1
      if (found_own) next
      if (inc ~ /^affordflow\/sim\//) to["sim"] = 1
      if (inc ~ /^affordflow\/dds\//) to["dds"] = 1
      if (inc ~ /^affordflow\/mcap\//) to["mcap"] = 1
      s = "/" inc
      for (i = 1; i <= n; ++i) {
        f = all[i]
        if (f == inc || (length(f) > length(s) && substr(f, length(f) - length(s) + 1) == s))
          to[area(f)] = 1
      }
      if (from in to) next
      where = file ":" line " includes \"" inc "\""
      if (from == "sim") {
        if (file !~ /^sim\/service\//)
          for (t in to)
            if (t == "dds" || t == "mcap") fail(where " (" t "/): sim/ and " t "/ are peers")
        next
      }
      if ("sim" in to && !(file in sim_exception))
        fail(where " (sim/): the simulator is above " from "/")
      if (from == "engine")
        for (t in to)
          if (t != "sim") fail(where " (" t "/): engine/ includes nothing of nodes/, dds/, mcap/")
      if (from == "nodes")
        for (t in to) if (t == "dds" || t == "mcap") fail(where " (" t "/): nodes/ is below " t "/")
    }
    END {
      if (checked == 0) { print "FAIL: no includes found (wrong directory?)"; exit 1 }
      if (failures > 0) { print "FAIL: " failures " layering violation(s)"; exit 1 }
      print "layering ok: " checked " includes of engine/ nodes/ sim/ dds/ mcap/ checked"
    }'
