#!/usr/bin/env bash
# Regenerate the pictures of the contact examples (issue 10 item 7), headless:
#   1. install ParaView's pvbatch, xvfb and PIL if missing (scripts/setup_pictures.sh; a large
#      install, deliberately not part of scripts/setup.sh or the tests),
#   2. run the examples with the mortise binary into a temporary folder,
#   3. render the PNGs with xvfb-run pvbatch scripts/render_contact.py into the examples'
#      folders (examples/contact_patch, edge_contact, edge_to_edge_crossed, edge_to_edge_parallel).
#
#   bash scripts/pictures.sh            # everything
#   MORTISE=path/to/mortise PICTURES_RUNS=/tmp/runs bash scripts/pictures.sh
#
# MORTISE defaults to build/release/bin/mortise (cmake --preset ci && cmake --build --preset ci
# --target mortise_app). PICTURES_RUNS keeps the example results there (and reuses a run whose
# summary.json is newer than its input); by default they go to a temporary folder removed at
# the end. Takes about 1.5 minutes on 2 cores once the tools are installed.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
mortise="${MORTISE:-build/release/bin/mortise}"
[ -x "$mortise" ] || {
  echo "pictures: no mortise binary at $mortise; build it first:" >&2
  echo "  cmake --preset ci && cmake --build --preset ci --target mortise_app" >&2
  exit 1
}

bash "$repo/scripts/setup_pictures.sh"

if [ -n "${PICTURES_RUNS:-}" ]; then
  runs="$PICTURES_RUNS"
  mkdir -p "$runs"
else
  runs="$(mktemp -d)"
  trap 'rm -rf "$runs"' EXIT
fi

# case name (= render_contact.py's case, output folder) and input file
cases=(
  "contact_patch_hex8_pls examples/contact_patch/contact_patch_hex8_pls.yaml"
  "edge_contact examples/edge_contact/edge_contact.yaml"
  "edge_contact_mortar examples/edge_contact/edge_contact_mortar.yaml"
  "edge_contact_mortar_standard examples/edge_contact/edge_contact_mortar_standard.yaml"
  "edge_contact_nts examples/edge_contact/edge_contact_nts.yaml"
  "edge_contact_hex20 examples/edge_contact/edge_contact_hex20.yaml"
  "edge_to_edge_crossed examples/edge_to_edge_crossed/edge_to_edge_crossed.yaml"
  "edge_to_edge_parallel examples/edge_to_edge_parallel/edge_to_edge_parallel.yaml"
)
for c in "${cases[@]}"; do
  read -r name input <<<"$c"
  out="$runs/$name"
  if [ -n "${PICTURES_RUNS:-}" ] && [ "$out/summary.json" -nt "$input" ] &&
     [ "$out/summary.json" -nt "$mortise" ]; then
    echo "pictures: reusing $out"
    continue
  fi
  echo "pictures: mortise run $input -o $out"
  start=$SECONDS
  "$mortise" run "$input" -o "$out" >"$runs/$name.log" 2>&1 ||
    { echo "pictures: $input failed, see $runs/$name.log" >&2; tail -5 "$runs/$name.log" >&2; exit 1; }
  echo "pictures:   done in $((SECONDS - start)) s"
done

# Debian's pvbatch embeds /usr/bin/python3's interpreter; keep another Python's settings out.
# -noreset: without it pvbatch aborted in about half the runs on this machine kind ("bad X
# server connection", SIGABRT; the X server resets whenever its last client disconnects, and
# pvbatch opens the display more than once); with it, no failure seen.
echo "pictures: rendering"
set +e
env -u PYTHONHOME -u PYTHONPATH \
  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
  pvbatch "$repo/scripts/render_contact.py" "$runs" "$repo" 2>&1 | grep -v '^\s*$'
status=${PIPESTATUS[0]}
set -e
[ "$status" -eq 0 ] || { echo "pictures: rendering failed (exit $status)" >&2; exit "$status"; }
echo "pictures: done"
