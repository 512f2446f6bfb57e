#!/usr/bin/env bash
# Installs a Node package's dependencies with `npm ci`, unless its
# node_modules was already installed from the same package.json and
# package-lock.json (a stamp inside node_modules records their hash), so
# that re-running is cheap. Concurrent runs on one folder take turns.
#
#   npm_ci.sh DIR        (env NPM: the npm to use, default npm)
set -euo pipefail
dir=$(cd "$1" && pwd)
npm=${NPM:-npm}
stamp="$dir/node_modules/.kplan-installed-from"
want=$(cat "$dir/package.json" "$dir/package-lock.json" | sha256sum | cut -d' ' -f1)

exec 9>"${TMPDIR:-/tmp}/kplan-npm-ci-$(printf %s "$dir" | sha256sum | cut -c1-16).lock"
flock 9
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "npm_ci: $dir/node_modules is current"
  exit 0
fi
echo "npm_ci: installing $dir/node_modules with npm ci"
(cd "$dir" && "$npm" ci --ignore-scripts --no-audit --no-fund)
echo "$want" > "$stamp"
