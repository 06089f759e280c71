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

# folder -> folders its code may include (besides itself and system headers); every folder
# that defines a library target (tubescope_library in its CMakeLists.txt) must be listed.
core_all="core/util core/record core/database"
declare -A allowed=(
  [core/util]=""
  [core/record]="core/util"
  [core/database]="core/util core/record"
  [calibration]="$core_all"
  [acquisition/sim]="$core_all calibration"
  [acquisition/live]="$core_all calibration"
  [analysis/stereo]="core/util core/record calibration"
  [analysis/tracking]="core/util calibration analysis/stereo"
  [analysis/fields]="core/util core/record calibration analysis/stereo analysis/tracking
                     analysis/fit analysis/cloud analysis/surface analysis/uncertainty"
  [analysis/cloud]="core/util"
  [analysis/fit]="core/util"
  [analysis/stagger]="core/util analysis/fit"
  [analysis/surface]="core/util core/record analysis/fit analysis/cloud"
  [analysis/uncertainty]="core/util core/record calibration"
  [analysis/monitoring]="core/util core/record analysis/fit analysis/surface"
  [analysis/pipeline]="core/util core/record calibration analysis/stereo analysis/cloud analysis/fit
                       analysis/stagger analysis/surface analysis/uncertainty"
  [analysis/results]="$core_all"
  [analysis/processing]="$core_all calibration analysis/cloud analysis/fit analysis/stagger
                         analysis/surface analysis/monitoring analysis/pipeline analysis/results
                         analysis/stereo analysis/tracking analysis/fields"
  [registration]="core/util core/record calibration"
  [reports]="$core_all calibration analysis/fit analysis/surface analysis/monitoring analysis/results
             analysis/stereo analysis/tracking analysis/cloud analysis/fields"
)
folder_of() {  # the target folder a file belongs to (its internal/ headers included)
  case $1 in
    core/*/* | acquisition/*/* | analysis/*/*) echo "$1" | cut -d/ -f1-2 ;;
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
    [[ $target == "$folder" ]] && ok=1
    for a in ${allowed[$folder]}; do [[ $target == "$a" ]] && ok=1; done
    ((ok)) || say "$file includes \"$inc\": $folder may use only:" ${allowed[$folder]}
    if [[ $inc == */internal/* && $target != "$folder" ]]; then
      say "$file includes \"$inc\": a header of $target/internal/ is private to $target"
    fi
  done < <(sed -n 's/^#include "\([a-z_]*\/[^"]*\)".*/\1/p' "$file")
done < <(find core calibration acquisition analysis registration reports -name '*.h' -o -name '*.cc' | sort)

# Every library folder is in the table above.
while IFS= read -r cmake; do
  folder=${cmake%/CMakeLists.txt}
  [[ $folder == acquisition ]] && folder=acquisition/live  # its target's sources live there
  [[ -n ${allowed[$folder]+x} ]] || say "$folder defines a library but has no layering rule here"
done < <(grep -l 'tubescope_library(' core/*/CMakeLists.txt calibration/CMakeLists.txt \
           acquisition/CMakeLists.txt acquisition/*/CMakeLists.txt analysis/*/CMakeLists.txt \
           registration/CMakeLists.txt reports/CMakeLists.txt)

# Internal headers that include a vendor library on purpose (only .cc files include them; the
# console's Qt headers: app/console is the top layer, only app/ and its tests include it).
internal='^(analysis/cloud/pcl_cloud\.h|core/util/options_json\.h|reports/deformation_scene\.h|app/console/.*\.h)$'
vendor='^#include <(sqlite3\.h|spdlog/|pcl/|vtk|arv\.h|ceres/|torch/|Q[A-Z]|QVTK|nlohmann/)'
while IFS= read -r header; do
  [[ $header =~ $internal ]] && continue
  if grep -Eq "$vendor" "$header"; then
    say "$header: a public header includes a private vendor header: $(grep -Em1 "$vendor" "$header")"
  fi
done < <(find core calibration acquisition analysis registration reports app -name '*.h' | sort)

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
