#!/usr/bin/env bash
# docs/scene-reference.md is generated from the schemas: fail when it is
# stale.  Usage: scene-reference.sh BREACH_BINARY
set -u
breach=$(readlink -f "$1")
doc=${BREACH_SOURCE_ROOT:?}/docs/scene-reference.md
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
# only the build tree's plugins, not whatever is installed
BREACH_PLUGIN_PATH=${BREACH_PLUGIN_PATH:?} "$breach" doc scene-reference >"$tmp" || exit 1
if ! diff -u "$doc" "$tmp"; then
  echo "docs/scene-reference.md is stale; regenerate it with"
  echo "  build/breach doc scene-reference > docs/scene-reference.md"
  exit 1
fi
echo "docs/scene-reference.md is up to date"
