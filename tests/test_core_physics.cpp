// Physics invariants of the plant (§2.1, Appendix A), run on every bundled vehicle file.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "auvdx/core/controller.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

class EveryVehicle : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryVehicle, MassMatrixIsSymmetricPositiveDefinite) {
  const VehicleParams p = load_vehicle(GetParam());
  const Eigen::Matrix<double, 5, 5> M = mass_matrix(p);
  EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> es(M);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // m14 = m z_g, m25 = m x_g, m34 = −m x_g (A1).
  EXPECT_DOUBLE_EQ(M(0, 3), p.mass_kg * p.z_g_m);
  EXPECT_DOUBLE_EQ(M(1, 4), p.mass_kg * p.x_g_m);
  EXPECT_DOUBLE_EQ(M(2, 3), -p.mass_kg * p.x_g_m);
}

TEST_P(EveryVehicle, TrueQuasiVelocityTransformDiagonalisesM) {
  const VehicleParams p = load_vehicle(GetParam());
  const Eigen::Matrix<double, 5, 5> M = mass_matrix(p);
  // Ŷ of (7) built from the true parameters (W = 0).
  NominalSettings exact;
  exact.error_W = 0.0;
  const NominalModel<double> n =
      make_nominal<double>(p, p.x_g_m, p.z_g_m, ControllerKind::kQV, exact);
  Eigen::Matrix<double, 5, 5> Y = Eigen::Matrix<double, 5, 5>::Identity();
  Y(0, 3) = n.Y14;
  Y(1, 4) = n.Y25;
  Y(2, 3) = n.Y34;
  const Eigen::Matrix<double, 5, 5> N = Y.transpose() * M * Y;
  const double scale = M.cwiseAbs().maxCoeff();
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (i != j) {
        EXPECT_NEAR(N(i, j), 0.0, 1e-12 * scale) << "N(" << i << "," << j << ")";
      }
    }
  }
  // N_i as in the paper: N1 = m11, N2 = m22, N3 = m33, N4 = m44 − m14²/m11 − m34²/m33,
  // N5 = m55 − m25²/m22.
  EXPECT_NEAR(N(0, 0), M(0, 0), 1e-9 * scale);
  EXPECT_NEAR(N(1, 1), M(1, 1), 1e-9 * scale);
  EXPECT_NEAR(N(2, 2), M(2, 2), 1e-9 * scale);
  EXPECT_NEAR(N(3, 3), M(3, 3) - M(0, 3) * M(0, 3) / M(0, 0) - M(2, 3) * M(2, 3) / M(2, 2),
              1e-9 * scale);
  EXPECT_NEAR(N(4, 4), M(4, 4) - M(1, 4) * M(1, 4) / M(1, 1), 1e-9 * scale);
  EXPECT_NEAR(N(3, 3), n.N4, 1e-9 * scale);
  EXPECT_NEAR(N(4, 4), n.N5, 1e-9 * scale);
}

TEST_P(EveryVehicle, CoriolisDoesNoWork) {
  // νᵀC°(ν) = 0: with damping and restoring off, F = −C°, so νᵀF must vanish.
  VehicleParams p = load_vehicle(GetParam());
  for (const ParamInfo& info : vehicle_param_table()) {
    if (info.role == ParamRole::kDamping) p.*info.member = 0.0;
  }
  p.gravity_m_s2 = 0.0;
  const Model<double> md = make_model<double>(p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    Vec5d nu;
    for (int i = 0; i < 5; ++i) nu[i] = U(rng);
    const Vec5d F = generalised_forces(md, nu, 0.3, std::sqrt(1 - 0.09));
    const double scale = md.m22 * nu.squaredNorm() * nu.norm();
    EXPECT_NEAR(nu.dot(F), 0.0, 1e-12 * scale);
  }
}

// Open-loop run from a non-zero velocity with every component non-zero.
RunSetup free_motion(const std::string& vehicle_file, bool damping) {
  RunOverrides ov;
  ov.vehicle_file = vehicle_file;
  ov.controller = ControllerKind::kOpenLoop;
  RunSetup s = test::setup("qv-linear.yaml", ov);
  if (!damping) {
    for (const ParamInfo& info : vehicle_param_table()) {
      if (info.role == ParamRole::kDamping) s.vehicle.*info.member = 0.0;
    }
  }
  s.vehicle.gravity_m_s2 = 0.0;  // W = 0: no restoring moment
  s.scenario.disturbance = Disturbance{};
  s.scenario.open_loop.table = {{0.0, 0.0, 0.0, 0.0}};
  s.scenario.initial_velocity << 0.4, -0.2, 0.15, 0.004, -0.03;
  s.scenario.divergence.max_pitch_rad = 1.55;
  s.scenario.duration_s = 100.0;
  s.scenario.time_step_s = 0.01;
  s.scenario.divergence.max_position_error_m = 1e6;
  return s;
}

TEST_P(EveryVehicle, KineticEnergyConservedWithoutDampingRestoringOrInput) {
  const RunSetup s = free_motion(GetParam(), false);
  const RunResult r = run(s, true);
  ASSERT_FALSE(r.status.diverged) << r.status.reason;
  const double K0 = r.timeseries.front().kinetic_energy;
  ASSERT_GT(K0, 0.0);
  double worst = 0.0;
  for (const auto& sm : r.timeseries)
    worst = std::max(worst, std::abs(sm.kinetic_energy - K0) / K0);
  EXPECT_LT(worst, 1e-6);
  // And the motion is not trivial: the velocity direction changes (Coriolis acts).
  const Vec5d nu_end = r.timeseries.back().nu;
  EXPECT_GT((nu_end - r.timeseries.front().nu).norm(), 1e-3);
}

TEST_P(EveryVehicle, KineticEnergyNeverRisesWithDampingAndNoInput) {
  const RunSetup s = free_motion(GetParam(), true);
  const RunResult r = run(s, true);
  ASSERT_FALSE(r.status.diverged) << r.status.reason;
  const double K0 = r.timeseries.front().kinetic_energy;
  for (std::size_t k = 1; k < r.timeseries.size(); ++k) {
    ASSERT_LE(r.timeseries[k].kinetic_energy, r.timeseries[k - 1].kinetic_energy + 1e-12 * K0)
        << "at t = " << r.timeseries[k].t;
  }
  EXPECT_LT(r.timeseries.back().kinetic_energy, 0.5 * K0);
}

INSTANTIATE_TEST_SUITE_P(Bundled, EveryVehicle, ::testing::ValuesIn(test::vehicle_files()),
                         [](const auto& info) {
                           std::string n = std::filesystem::path(info.param).stem().string();
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(Restoring, PitchMomentMatchesDesignNote) {
  // g4 = W (z_g sinθ + x_g cosθ); ROPOS: m14 = m z_g = 226.8 kg m (DESIGN.md).
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml"));
  const Model<double> md = make_model<double>(p);
  EXPECT_NEAR(md.m14, 226.8, 1e-9);
  EXPECT_NEAR(md.m25, 113.4, 1e-9);
  const double th = 0.2;
  EXPECT_NEAR(restoring_pitch(md, std::sin(th), std::cos(th)),
              2268 * 9.81 * (0.1 * std::sin(th) + 0.05 * std::cos(th)), 1e-9);
}

}  // namespace
}  // namespace auvdx
