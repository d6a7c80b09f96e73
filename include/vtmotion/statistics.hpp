#pragma once
// Small statistics over plain numbers, shared by the layers that measure motions.
#include <vector>

namespace vtmotion {

// The linear-interpolation percentile (numpy's default): q in [0, 100] (clamped); NaN for an empty list.
double percentile(std::vector<double> values, double q);

}  // namespace vtmotion
