// The virtual instruments read off the fields (docs/tracking.md): the rig's (rig.yaml `gauges:`
// and `extensometers:`) and those given on the command line, by unique name.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/fields/virtual_extensometer.h"
#include "analysis/fields/virtual_gauge.h"
#include "core/record/rig.h"

namespace tubescope {

struct VirtualInstruments {
  std::vector<GaugeSpec> gauges;
  std::vector<ExtensometerSpec> extensometers;

  bool empty() const { return gauges.empty() && extensometers.empty(); }
};

// rig.yaml's instruments, then the given texts' (--gauge, --extensometer). Throws Error naming
// the file and key ("rig.yaml: gauges[1]: ...") or the text that is wrong, and a name given
// twice.
VirtualInstruments CollectInstruments(const Rig& rig, const std::filesystem::path& rig_file,
                                      const std::vector<std::string>& gauges,
                                      const std::vector<std::string>& extensometers);

}  // namespace tubescope
