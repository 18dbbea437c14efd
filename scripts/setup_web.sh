#!/usr/bin/env bash
# Web gallery setup (docs/gallery.md): Debian's chromium (headless tests) and Node.js + npm,
# `npm ci` of web/gallery (esbuild, playwright-core from package-lock.json), then the esbuild
# bundle web/gallery/dist/gallery.js, copied to addon/skelform/batch/gallery_bundle.js where the
# batch command's gallery step finds it (like the native module, a build artefact, git-ignored).
# Idempotent and fast when nothing changed: apt-get only for a missing package, npm ci only when
# package-lock.json changed, the bundle only when a source is newer. Called by scripts/setup.sh.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WEB="$ROOT/web/gallery"

# shellcheck source=lib/apt_packages.sh
source "$ROOT/scripts/lib/apt_packages.sh"
web_packages=(chromium nodejs)
# Debian's npm package; a nodejs that brings its own npm (e.g. NodeSource's) conflicts with it.
if ! command -v npm >/dev/null 2>&1; then web_packages+=(npm); fi
apt_install_missing setup_web "${web_packages[@]}"

cd "$WEB"
stamp="node_modules/.package-lock.json"
if [[ ! -f "$stamp" || package-lock.json -nt "$stamp" ]]; then
  echo "setup_web: npm ci (web/gallery)"
  npm ci --no-audit --no-fund
  touch "$stamp"
fi

bundle="dist/gallery.js"
if [[ ! -f "$bundle" ]] || [[ -n "$(find src package.json -newer "$bundle" -print -quit)" ]]; then
  echo "setup_web: bundling $bundle (esbuild)"
  npm run --silent build
fi
dest="$ROOT/addon/skelform/batch/gallery_bundle.js"
if ! cmp -s "$bundle" "$dest"; then
  cp "$bundle" "$dest.tmp"
  mv -f "$dest.tmp" "$dest"
fi
echo "setup_web: done; bundle $(wc -c < "$bundle") bytes at ${dest#$ROOT/}"
