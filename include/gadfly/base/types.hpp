/// @file types.hpp  Basic value types shared by every module.
#pragma once

#include <array>
#include <cstdint>
#include <cstddef>

#include "gadfly/build_config.hpp"

namespace gadfly {

using Real = config::Real;
/// A 3-vector of doubles; 1D and 2D runs leave the unused components at zero.
using Vec3 = std::array<double, 3>;
/// A symmetric 3x3 matrix as (xx, yy, zz, xy, xz, yz).
using Sym3 = std::array<double, 6>;
/// A 3x3 matrix as three rows.
using Mat3 = std::array<Vec3, 3>;
/// A 3-vector of hydro precision.
using RVec3 = std::array<Real, 3>;
using ParticleId = std::uint64_t;
/// Integer timeline tick (numerics.md 5.2).
using IntTime = std::int64_t;

inline constexpr int kNumTypes = 6;  ///< GADGET particle types 0..5
inline constexpr int kDim = config::kDim;

}  // namespace gadfly
