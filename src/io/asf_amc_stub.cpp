// Placeholder until the ASF/AMC reader lands (replaced by asf_reader.cpp / amc_reader.cpp).
#include "vtmotion/asf_amc.hpp"
namespace vtmotion {
MotionFile read_asf_amc(const std::filesystem::path& asf, const std::filesystem::path&, double) {
  throw ParseError({asf.string(), 0, 0}, "ASF/AMC reading is not implemented yet");
}
}  // namespace vtmotion
