#!/usr/bin/env bash
# Runs a pre-commit hook's tool: the one tools/dev.sh pinned in .venv when there is one
# (pre-commit may run from an environment whose PATH lacks .venv/bin), else from PATH.
tool="$1"
shift
venv="$(dirname "${BASH_SOURCE[0]}")/../.venv/bin/$tool"
if [ -x "$venv" ]; then
  exec "$venv" "$@"
fi
if ! command -v "$tool" >/dev/null 2>&1; then
  echo "$tool not found: run 'bash tools/dev.sh lint' once (it installs the pinned tools into .venv)" >&2
  exit 1
fi
exec "$tool" "$@"
