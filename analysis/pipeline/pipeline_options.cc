#include "analysis/pipeline/pipeline_options.h"

namespace tubescope {

void PipelineOptions::Check(const Rig& rig) const {
  options::CheckWithin("stereo", stereo);
  options::CheckWithin("filter", filter);
  options::CheckWithin("stagger", stagger);
  options::CheckWithin("cylinder", cylinder);
  options::CheckWithin("height_field", height_field);
  options::CheckWithin("mesh", mesh);
  options::CheckWithin("section", section);
  options::CheckWithin("uncertainty", uncertainty);
  std::string pairs;
  for (const StereoPair& p : rig.pairs) pairs += (pairs.empty() ? "" : ", ") + p.id;
  options::Expect(reference_pair.empty() || rig.Pair(reference_pair) != nullptr, "reference_pair",
                  reference_pair, "a pair of the rig (" + pairs + ")");
  options::Expect(min_pair_points >= 1, "min_pair_points", min_pair_points, "a number >= 1");
}

}  // namespace tubescope
