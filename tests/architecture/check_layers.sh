#!/usr/bin/env bash
# The layering of docs/architecture.md, checked on the source tree and the built tests:
#  1. every #include "x/..." of a folder names a folder its target may use;
#  2. no public header of ours includes a vendor header that must stay private
#     (sqlite3, spdlog, PCL, VTK, Aravis, Ceres, libtorch, Qt, nlohmann::json), except the
#     few internal headers listed below, which only .cc files include;
#  3. the test binaries named after --no-aravis do not link Aravis.
# Usage: check_layers.sh SOURCE_DIR [--no-aravis BINARY...]
set -uo pipefail
src=$1
shift
fail=0
say() { printf '%s\n' "$*" >&2; fail=1; }

# folder -> folders its code may include (besides itself and system headers)
declare -A allowed=(
  [core]="core"
  [calibration]="core calibration"
  [acquisition/sim]="core calibration acquisition/sim"
  [acquisition/live]="core calibration acquisition/live"
  [analysis]="core calibration analysis"
  [analysis/registration]="core calibration analysis/registration"
  [reports]="core calibration analysis reports"
)
folder_of() {  # the target folder a file belongs to
  case $1 in
    acquisition/sim/*) echo acquisition/sim ;;
    acquisition/live/*) echo acquisition/live ;;
    analysis/registration/*) echo analysis/registration ;;
    *) echo "${1%%/*}" ;;
  esac
}
cd "$src" || exit 2
while IFS= read -r file; do
  folder=$(folder_of "$file")
  [[ -n ${allowed[$folder]+x} ]] || continue
  while IFS= read -r inc; do
    target=$(folder_of "$inc")
    ok=0
    for a in ${allowed[$folder]}; do [[ $target == "$a" ]] && ok=1; done
    ((ok)) || say "$file includes \"$inc\": $folder may use only: ${allowed[$folder]}"
  done < <(sed -n 's/^#include "\([a-z_]*\/[^"]*\)".*/\1/p' "$file")
done < <(find core calibration acquisition analysis reports -name '*.h' -o -name '*.cc' | sort)

# Internal headers that include a vendor library on purpose (only .cc files include them; the
# console's Qt headers: app/console is the top layer, only app/ and its tests include it).
internal='^(analysis/pcl_cloud\.h|core/options_json\.h|reports/deformation_scene\.h|app/console/.*\.h)$'
vendor='^#include <(sqlite3\.h|spdlog/|pcl/|vtk|arv\.h|ceres/|torch/|Q[A-Z]|QVTK|nlohmann/)'
while IFS= read -r header; do
  [[ $header =~ $internal ]] && continue
  if grep -Eq "$vendor" "$header"; then
    say "$header: a public header includes a private vendor header: $(grep -Em1 "$vendor" "$header")"
  fi
done < <(find core calibration acquisition analysis reports app -name '*.h' | sort)

if [[ ${1:-} == --no-aravis ]]; then
  shift
  for bin in "$@"; do
    if [[ ! -x $bin ]]; then
      say "$bin: not built"
    elif readelf -d "$bin" | grep -q 'NEEDED.*libaravis'; then
      say "$bin links Aravis: the simulator and the tube pipeline must not need it"
    fi
  done
fi
if ((fail)); then
  exit 1
fi
echo "layering ok"
