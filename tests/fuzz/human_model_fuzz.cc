// Fuzzes the human model description parser (assets/human/*.json) with arbitrary text.
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "intentsim/sim/human_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto model = intentsim::sim::HumanModel::Parse(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    // A model that parses must be usable.
    intentsim::sim::HumanPose pose;
    intentsim::sim::ForwardKinematics(model, model.default_offsets(),
                                      Eigen::VectorXd::Zero(intentsim::sim::kNumJointColumns),
                                      &pose);
  } catch (const std::exception&) {
  }
  return 0;
}
