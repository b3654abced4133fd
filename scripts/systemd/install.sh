#!/usr/bin/env bash
# Installs lsp-plannerd as a systemd service: copies the daemon, lsp-plan, the domains and the store
# to fixed places and writes the unit files with those paths. Run as root from the repository after a
# build. Usage: scripts/systemd/install.sh [--prefix /usr/local] [--store DIR] [--unit-dir DIR]
#   --prefix    binaries to PREFIX/bin, domains to PREFIX/share/lsp/domains (default /usr/local)
#   --store     the trained store to copy to /var/lib/lsp-plannerd/store (default models/store)
#   --unit-dir  where the units go (default /etc/systemd/system)
#   --render-only DIR  only write the two units into DIR with the build tree's paths (for checks)
set -euo pipefail
cd "$(dirname "$0")/../.."
prefix=/usr/local
store_src=models/store
unit_dir=/etc/systemd/system
render_only=""
build=${LSP_BUILD_DIR:-build}
while (($#)); do
  case "$1" in
    --prefix) prefix=$2; shift 2 ;;
    --store) store_src=$2; shift 2 ;;
    --unit-dir) unit_dir=$2; shift 2 ;;
    --render-only) render_only=$2; shift 2 ;;
    *) echo "install.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done

render() {  # render DIR PLANNERD STORE DOMAINS SOCKET DOC
  mkdir -p "$1"
  for u in lsp-plannerd.socket lsp-plannerd.service; do
    sed -e "s|@LSP_PLANNERD@|$2|g" -e "s|@LSP_STORE@|$3|g" -e "s|@LSP_DOMAINS@|$4|g" -e "s|@LSP_SOCKET@|$5|g" -e "s|@LSP_DOC@|$6|g" \
      "scripts/systemd/$u.in" > "$1/$u"
  done
}

if [[ -n "$render_only" ]]; then
  render "$render_only" "$(cd "$build" && pwd)/planner/daemon/lsp-plannerd" "$(cd "$store_src" 2> /dev/null && pwd || echo "$store_src")" \
    "$(pwd)/models/domains" \
    /run/lsp-plannerd/lsp-plannerd.sock "$(pwd)/README.md"
  exit 0
fi

[[ $(id -u) -eq 0 ]] || { echo "install.sh: run as root (it writes $prefix, /var/lib and $unit_dir)" >&2; exit 1; }
for b in planner/daemon/lsp-plannerd planner/client/lsp-plan; do
  [[ -x "$build/$b" ]] || { echo "install.sh: $build/$b is not built (bash scripts/build.sh)" >&2; exit 1; }
done
ls "$store_src"/*.h5 > /dev/null 2>&1 || { echo "install.sh: no trained models in $store_src (lsp-train train all --store $store_src)" >&2; exit 1; }
install -d "$prefix/bin" "$prefix/share/lsp" /var/lib/lsp-plannerd/store
install -m 0755 "$build/planner/daemon/lsp-plannerd" "$build/planner/client/lsp-plan" "$prefix/bin/"
rm -rf "$prefix/share/lsp/domains"
cp -r models/domains "$prefix/share/lsp/domains"
cp README.md "$prefix/share/lsp/README.md"
install -m 0644 "$store_src"/*.h5 /var/lib/lsp-plannerd/store/
render "$unit_dir" "$prefix/bin/lsp-plannerd" /var/lib/lsp-plannerd/store "$prefix/share/lsp/domains" \
  /run/lsp-plannerd/lsp-plannerd.sock "$prefix/share/lsp/README.md"
systemctl daemon-reload 2> /dev/null || echo "install.sh: systemctl daemon-reload failed (no systemd running?)"
echo "installed; enable with: systemctl enable --now lsp-plannerd.socket"
