#include "body/bvh.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER({
  const auto motion = d3p::ParseBvh(text, "fuzz.bvh");
  std::vector<Eigen::Isometry3d> world;
  if (motion.num_frames() > 0) motion.ForwardKinematics(0, &world);
})
