#pragma once
//! std::floor and std::ceil to int, exact for values in int's range: baseline x86-64 has no rounding
//! instruction, so std::floor is a call, and the rasterizers round twice per row of every edge or triangle.

namespace unfold {

inline int floor_to_int(double v) {
  const int t = static_cast<int>(v);  // towards zero
  return t - (v < t);
}
inline int ceil_to_int(double v) {
  const int t = static_cast<int>(v);
  return t + (v > t);
}

}  // namespace unfold
