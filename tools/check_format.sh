#!/bin/sh
# Fails when a C++ source (tracked, or new and not ignored: about to be committed) differs from
# .clang-format, naming each file and line. The
# formatter is Debian 12's clang-format (14): another version formats some constructs differently.
# `tools/check_format.sh --fix` rewrites the files instead.
set -eu
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "tools/check_format.sh: clang-format is missing (tools/setup.sh installs it)" >&2; exit 1; }
if [ "${1:-}" = --fix ]; then
  git ls-files -z --cached --others --exclude-standard '*.cpp' '*.hpp' | xargs -0 clang-format -i
  exit 0
fi
report=$(mktemp)
trap 'rm -f "$report"' EXIT
if ! git ls-files -z --cached --others --exclude-standard '*.cpp' '*.hpp' |
  xargs -0 clang-format --dry-run -Werror 2>"$report"; then
  grep 'error:' "$report" | head -40 >&2
  echo "tools/check_format.sh: $(grep -c 'error:' "$report") places in $(grep 'error:' "$report" | cut -d: -f1 | sort -u | wc -l) files differ from .clang-format; tools/check_format.sh --fix rewrites them" >&2
  exit 1
fi
