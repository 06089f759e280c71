#include "analysis/fields/virtual_instruments.h"

#include <fmt/core.h>

#include <set>

#include "core/util/error.h"

namespace tubescope {
namespace {

// Parses `texts` with `parse` into `out`; a rig file's entries name the file and the key.
template <class Spec, class Parse>
void ParseAll(const std::vector<std::string>& texts, Parse parse, const std::filesystem::path& file,
              const char* key, std::vector<Spec>& out) {
  for (std::size_t i = 0; i < texts.size(); ++i) {
    try {
      out.push_back(parse(texts[i]));
    } catch (const Error& e) {
      if (file.empty()) throw;
      throw Error(fmt::format("{}: {}[{}]: {}", file.string(), key, i, e.what()));
    }
  }
}

}  // namespace

VirtualInstruments CollectInstruments(const Rig& rig, const std::filesystem::path& rig_file,
                                      const std::vector<std::string>& gauges,
                                      const std::vector<std::string>& extensometers) {
  VirtualInstruments out;
  ParseAll(rig.gauges, ParseGauge, rig_file, "gauges", out.gauges);
  ParseAll(rig.extensometers, ParseExtensometer, rig_file, "extensometers", out.extensometers);
  ParseAll(gauges, ParseGauge, {}, "", out.gauges);
  ParseAll(extensometers, ParseExtensometer, {}, "", out.extensometers);
  std::set<std::string> names;
  auto unique = [&names](const std::string& name) {
    if (!names.insert(name).second) {
      throw Error(
          fmt::format("the instrument name '{}' is given twice (rig.yaml and the command "
                      "line share one set of names)",
                      name));
    }
  };
  for (const GaugeSpec& g : out.gauges) unique(g.name);
  for (const ExtensometerSpec& e : out.extensometers) unique(e.name);
  return out;
}

}  // namespace tubescope
