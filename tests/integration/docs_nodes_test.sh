#!/usr/bin/env bash
# docs/nodes.md is the output of `affordflow nodes --markdown`: fails when a node's declaration
# (ports, contracts, parameters, docs) changed and the reference was not regenerated.
# Usage: docs_nodes_test.sh PATH/TO/affordflow   (run from the project root)
set -u
AF="$1"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
if ! "$AF" nodes --markdown >"$TMP/nodes.md"; then
  echo "FAIL: '$AF nodes --markdown' failed"
  exit 1
fi
if ! cmp -s docs/nodes.md "$TMP/nodes.md"; then
  diff -u docs/nodes.md "$TMP/nodes.md" | head -n 60
  echo "FAIL: docs/nodes.md does not match the node registry. Regenerate it from the project root:"
  echo "  build/bin/affordflow nodes --markdown > docs/nodes.md"
  echo "then review the diff and commit it."
  exit 1
fi
echo "docs/nodes.md matches the node registry"
