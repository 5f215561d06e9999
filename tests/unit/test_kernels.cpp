// Kernels (numerics.md 1.1-1.2): normalisation, derivatives, constants, neighbour numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gadfly/kernels/kernels.hpp"

namespace k = gadfly::kernels;

namespace {

// Radial moment C_D * S_D * int_0^1 q^(D-1+p) w(q) dq, S_D = D V_D the unit-sphere surface.
// Composite Simpson on [0,1/2] and [1/2,1] (w is a polynomial on each piece, so the quadrature
// error is ~ (1/n)^4 |w''''| ~ 1e-13 with n = 2000).
template <class K>
double radial_moment(int p) {
  constexpr int D = K::kDim;
  const double surface = D * k::kUnitBallVolume<D>;
  auto f = [&](double q) {
    double w, dw;
    K::eval(q, w, dw);
    return std::pow(q, D - 1 + p) * w;
  };
  double total = 0.0;
  for (int piece = 0; piece < 2; ++piece) {
    const double a = 0.5 * piece;
    const int n = 2000;
    const double h = 0.5 / n;
    double s = f(a) + f(a + 0.5);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
    total += s * h / 3.0;
  }
  return K::kNorm * surface * total;
}

// Cartesian lattice sum of W(|x|, H) dx^D over a grid with spacing dx = H/50: an independent
// check of the normalisation through kernel_W.
template <class K>
double lattice_sum(double H) {
  constexpr int D = K::kDim;
  const int n = 50;
  const double dx = H / n;
  double sum = 0.0;
  const int ny = D >= 2 ? n : 0, nz = D >= 3 ? n : 0;
  for (int i = -n; i <= n; ++i)
    for (int j = -ny; j <= ny; ++j)
      for (int l = -nz; l <= nz; ++l) {
        const double r = dx * std::sqrt(double(i * i + j * j + l * l));
        sum += k::kernel_W<K>(r, H);
      }
  return sum * std::pow(dx, D);
}

}  // namespace

template <class K>
class KernelTest : public ::testing::Test {};

using AllKernels =
    ::testing::Types<k::CubicSpline<1>, k::CubicSpline<2>, k::CubicSpline<3>, k::WendlandC2<1>,
                     k::WendlandC2<2>, k::WendlandC2<3>, k::WendlandC4<1>, k::WendlandC4<2>,
                     k::WendlandC4<3>, k::WendlandC6<1>, k::WendlandC6<2>, k::WendlandC6<3>>;
TYPED_TEST_SUITE(KernelTest, AllKernels);

TYPED_TEST(KernelTest, NormalisedToOne) {
  // Radial quadrature: tolerance 1e-10 (Simpson error ~1e-13).
  EXPECT_NEAR(radial_moment<TypeParam>(0), 1.0, 1e-10) << TypeParam::kName;
  // Cartesian lattice, spacing H/50: the M4 second derivative jumps at q = 1/2, so the lattice
  // error is larger than for the smooth Wendland functions; 1e-4 covers both.
  EXPECT_NEAR(lattice_sum<TypeParam>(0.7), 1.0, 1e-4) << TypeParam::kName;
}

TYPED_TEST(KernelTest, GammaMatchesKernelVariance) {
  // gamma_K = H / (2 sigma_W), sigma_W^2 = (1/D) int r^2 W d^Dx (numerics.md 1.2), H = 1.
  constexpr int D = TypeParam::kDim;
  const double sigma = std::sqrt(radial_moment<TypeParam>(2) / D);
  EXPECT_NEAR(1.0 / (2.0 * sigma), TypeParam::kGamma, 1e-10) << TypeParam::kName;
}

TYPED_TEST(KernelTest, CompactSupportAndCentre) {
  double w, dw;
  TypeParam::eval(0.0, w, dw);
  EXPECT_DOUBLE_EQ(w, 1.0);
  EXPECT_DOUBLE_EQ(dw, 0.0);
  TypeParam::eval(1.0, w, dw);
  EXPECT_EQ(w, 0.0);
  EXPECT_EQ(dw, 0.0);
  TypeParam::eval(1.5, w, dw);
  EXPECT_EQ(w, 0.0);
  EXPECT_EQ(dw, 0.0);
  // Just inside the support the kernel is tiny and positive, its slope tiny and negative.
  TypeParam::eval(1.0 - 1e-6, w, dw);
  EXPECT_GT(w, 0.0);
  EXPECT_LT(w, 1e-15);
  EXPECT_LE(dw, 0.0);
  EXPECT_GT(dw, -1e-10);
  EXPECT_DOUBLE_EQ(k::kernel_W0<TypeParam>(0.5), TypeParam::kNorm / std::pow(0.5, TypeParam::kDim));
}

TYPED_TEST(KernelTest, MonotoneDecreasing) {
  double prev = 2.0;
  for (int i = 0; i <= 1000; ++i) {
    double w, dw;
    TypeParam::eval(i * 1e-3, w, dw);
    EXPECT_LE(w, prev);
    EXPECT_LE(dw, 0.0);
    prev = w;
  }
}

TYPED_TEST(KernelTest, RadialDerivativeMatchesFiniteDifference) {
  const double H = 0.8, eps = 1e-6;
  for (int i = 1; i < 100; ++i) {
    const double r = H * (i + 0.37) / 100.0;  // avoids q = 1/2 where M4's w'' jumps
    const double fd =
        (k::kernel_W<TypeParam>(r + eps, H) - k::kernel_W<TypeParam>(r - eps, H)) / (2 * eps);
    EXPECT_NEAR(k::kernel_dWdr<TypeParam>(r, H), fd, 1e-6 * (1.0 + std::fabs(fd)))
        << TypeParam::kName << " r=" << r;
  }
}

TYPED_TEST(KernelTest, SupportDerivativeIdentityAndFiniteDifference) {
  // dW/dH = -(D W + r dW/dr)/H (numerics.md 1.1), and a central difference in H.
  constexpr int D = TypeParam::kDim;
  const double H = 1.3, eps = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const double r = H * (i + 0.37) / 100.0;
    const double dWdH = k::kernel_dWdH<TypeParam>(r, H);
    const double identity =
        -(D * k::kernel_W<TypeParam>(r, H) + r * k::kernel_dWdr<TypeParam>(r, H)) / H;
    EXPECT_NEAR(dWdH, identity, 1e-13 * (1.0 + std::fabs(identity)));
    const double fd =
        (k::kernel_W<TypeParam>(r, H + eps) - k::kernel_W<TypeParam>(r, H - eps)) / (2 * eps);
    EXPECT_NEAR(dWdH, fd, 1e-6 * (1.0 + std::fabs(fd))) << TypeParam::kName << " r=" << r;
  }
  // The three-output eval agrees with the two-output one.
  const k::ScaledKernel<TypeParam> sk(H);
  double W2, dW2, W3, dW3, dH3;
  sk.eval(0.3 * H, W2, dW2);
  sk.eval(0.3 * H, W3, dW3, dH3);
  EXPECT_EQ(W2, W3);
  EXPECT_EQ(dW2, dW3);
}

TEST(Kernels, CubicSplineContinuousAtHalf) {
  double wl, dwl, wr, dwr;
  k::CubicSpline<3>::eval(std::nextafter(0.5, 0.0), wl, dwl);
  k::CubicSpline<3>::eval(0.5, wr, dwr);
  EXPECT_NEAR(wl, 0.25, 1e-15);
  EXPECT_NEAR(wr, 0.25, 1e-15);
  EXPECT_NEAR(dwl, -1.5, 1e-14);
  EXPECT_NEAR(dwr, -1.5, 1e-14);
}

TEST(Kernels, NormalisationConstantsMatchNumericsTable) {
  // Exact fractions (numerics.md 1.1 table) and the quoted decimals.
  EXPECT_DOUBLE_EQ(k::CubicSpline<1>::kNorm, 4.0 / 3.0);
  EXPECT_NEAR(k::CubicSpline<2>::kNorm, 1.818914, 1e-6);
  EXPECT_NEAR(k::CubicSpline<3>::kNorm, 2.546479, 1e-6);
  EXPECT_DOUBLE_EQ(k::WendlandC2<1>::kNorm, 1.25);
  EXPECT_NEAR(k::WendlandC2<2>::kNorm, 2.228169, 1e-6);
  EXPECT_NEAR(k::WendlandC2<3>::kNorm, 3.342254, 1e-6);
  EXPECT_DOUBLE_EQ(k::WendlandC4<1>::kNorm, 1.5);
  EXPECT_NEAR(k::WendlandC4<2>::kNorm, 2.864789, 1e-6);
  EXPECT_NEAR(k::WendlandC4<3>::kNorm, 4.923856, 1e-6);
  EXPECT_DOUBLE_EQ(k::WendlandC6<1>::kNorm, 55.0 / 32.0);
  EXPECT_NEAR(k::WendlandC6<2>::kNorm, 3.546882, 1e-6);
  EXPECT_NEAR(k::WendlandC6<3>::kNorm, 6.788953, 1e-6);
}

TEST(Kernels, GammaMatchesNumericsTable) {
  // numerics.md 1.2, quoted to 6 decimals.
  EXPECT_NEAR(k::CubicSpline<1>::kGamma, 1.732051, 1e-6);
  EXPECT_NEAR(k::CubicSpline<2>::kGamma, 1.778002, 1e-6);
  EXPECT_NEAR(k::CubicSpline<3>::kGamma, 1.825742, 1e-6);
  EXPECT_NEAR(k::WendlandC2<1>::kGamma, 1.620185, 1e-6);
  EXPECT_NEAR(k::WendlandC2<2>::kGamma, 1.897367, 1e-6);
  EXPECT_NEAR(k::WendlandC2<3>::kGamma, 1.936492, 1e-6);
  EXPECT_NEAR(k::WendlandC4<1>::kGamma, 1.936492, 1e-6);
  // The table quotes 2.171239; the variance integral gives 2.1712406 (GammaMatchesKernelVariance).
  EXPECT_NEAR(k::WendlandC4<2>::kGamma, 2.171239, 2e-6);
  EXPECT_NEAR(k::WendlandC4<3>::kGamma, 2.207940, 1e-6);
  EXPECT_NEAR(k::WendlandC6<1>::kGamma, 2.207940, 1e-6);
  EXPECT_NEAR(k::WendlandC6<2>::kGamma, 2.415230, 1e-6);
  EXPECT_NEAR(k::WendlandC6<3>::kGamma, 2.449490, 1e-6);
}

TEST(Kernels, NeighbourNumbersMatchNumericsTable) {
  // numerics.md 1.2: M4 3D N=32 -> H/dx = 1.97, eta = 1.079; C6 3D N=295 -> 4.13, 1.686;
  // M4 1D N=4 -> H/dx = 2, eta = 1.155; C2 2D N=20 -> 2.52, 1.330.
  EXPECT_NEAR(k::support_for_neighbours<3>(32.0, 1.0), 1.97, 5e-3);
  EXPECT_NEAR(k::eta_for_neighbours<k::CubicSpline<3>>(32.0), 1.079, 5e-4);
  EXPECT_NEAR(k::support_for_neighbours<3>(295.0, 1.0), 4.13, 5e-3);
  EXPECT_NEAR(k::eta_for_neighbours<k::WendlandC6<3>>(295.0), 1.686, 5e-4);
  EXPECT_NEAR(k::support_for_neighbours<1>(4.0, 1.0), 2.0, 1e-12);
  EXPECT_NEAR(k::eta_for_neighbours<k::CubicSpline<1>>(4.0), 1.155, 5e-4);
  EXPECT_NEAR(k::support_for_neighbours<2>(20.0, 1.0), 2.52, 5e-3);
  EXPECT_NEAR(k::eta_for_neighbours<k::WendlandC2<2>>(20.0), 1.330, 5e-4);
  // Round trips.
  EXPECT_NEAR(k::neighbour_number<3>(k::support_for_neighbours<3>(48.0, 0.1), 0.1), 48.0, 1e-10);
  using K = k::WendlandC4<2>;
  EXPECT_NEAR(k::neighbours_for_eta<K>(k::eta_for_neighbours<K>(40.0)), 40.0, 1e-10);
}

TEST(Kernels, DefaultKernelFollowsBuildConfig) {
  using K = k::DefaultKernel<>;
  EXPECT_EQ(K::kDim, gadfly::config::kDim);
  const std::string name = K::kName;
  switch (gadfly::config::kKernel) {
    case gadfly::config::KernelKind::Cubic:
      EXPECT_EQ(name, "cubic spline M4");
      break;
    case gadfly::config::KernelKind::WendlandC2:
      EXPECT_EQ(name, "Wendland C2");
      break;
    case gadfly::config::KernelKind::WendlandC4:
      EXPECT_EQ(name, "Wendland C4");
      break;
    case gadfly::config::KernelKind::WendlandC6:
      EXPECT_EQ(name, "Wendland C6");
      break;
  }
}
