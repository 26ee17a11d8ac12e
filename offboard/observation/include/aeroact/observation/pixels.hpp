#pragma once
// The small frames a learned policy sees: the service's decoded camera frame averaged over
// factor x factor blocks (320 x 240 -> 64 x 48 for factor 5), rounded to the nearest integer.
// The dataset writer stores these and the served model computes them with this one function,
// so training and serving see the same pixels.
#include <cstdint>
#include <vector>

namespace aeroact::observation {

// rgb: width x height x 3, row-major; throws std::invalid_argument when the size is not a
// multiple of factor or the buffer is not width x height x 3.
std::vector<uint8_t> area_downsample(const std::vector<uint8_t>& rgb, int width, int height, int factor);

}  // namespace aeroact::observation
