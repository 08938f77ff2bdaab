#!/bin/sh
# Fails (exit 1) when a tracked C++ file differs from what clang-format makes of it with
# the repository's .clang-format, naming the files; `--fix` rewrites them instead.
# clang-format 14 is Debian 12's (package clang-format-14); another version may format
# differently, so the check asks for this one.
set -eu
cd "$(dirname "$0")/.."

CLANG_FORMAT=clang-format-14
files=$(git ls-files '*.cpp' '*.h')
if [ "${1:-}" = "--fix" ]; then
    # shellcheck disable=SC2086
    $CLANG_FORMAT -i $files
    exit 0
fi
# shellcheck disable=SC2086
if ! $CLANG_FORMAT --dry-run --Werror $files 2>/tmp/depthsim_format.$$; then
    grep -o '^[^:]*:[0-9]*:[0-9]*: error' /tmp/depthsim_format.$$ | cut -d: -f1 | sort -u |
        sed 's/^/check_format: not formatted: /' >&2
    rm -f /tmp/depthsim_format.$$
    echo "check_format: run ./tools/check_format.sh --fix" >&2
    exit 1
fi
rm -f /tmp/depthsim_format.$$
echo "check_format: $(echo "$files" | wc -l) files formatted"
