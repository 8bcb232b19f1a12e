// Physics invariants of the plant (§2.1, Appendix A), run on every bundled vehicle file.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/integrator.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

class EveryVehicle : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryVehicle, MassMatrixIsSymmetricPositiveDefinite) {
  const VehicleParams p = load_vehicle(GetParam()).params();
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
  const VehicleParams p = load_vehicle(GetParam()).params();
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
  VehicleParams p = load_vehicle(GetParam()).params();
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

// Free motion of ν alone (with W = 0 the body-frame dynamics do not depend on η), integrated
// with the simulator's own BS3 step, from a velocity with every component non-zero.
struct FreeMotion {
  std::vector<double> K;  ///< ½νᵀMν at every step
  Vec5d nu_end;
};

FreeMotion free_motion(const std::string& vehicle_file, bool damping) {
  VehicleParams p = load_vehicle(vehicle_file).params();
  if (!damping) {
    for (const ParamInfo& info : vehicle_param_table()) {
      if (info.role == ParamRole::kDamping) p.*info.member = 0.0;
    }
  }
  p.gravity_m_s2 = 0.0;  // W = 0: no restoring moment
  const Model<double> md = make_model<double>(p);
  auto f = [&](double, const Vec5d& nu, Vec5d& dnu) {
    dnu = plant_acceleration(md, Vec5d(generalised_forces(md, nu, 0.0, 1.0)));
  };
  // Scale the initial velocity to the vehicle: ~0.4 m/s and ~0.1 rad/s for a 2 m vehicle.
  const double L = p.length_m;
  Vec5d nu;
  nu << 0.2 * L, -0.1 * L, 0.08 * L, 0.05, -0.08;
  FreeMotion fm;
  const double h = 0.01;
  Vec5d k1;
  f(0.0, nu, k1);
  fm.K.push_back(kinetic_energy(md, nu));
  const Vec5d nu0 = nu;
  for (int i = 0; i < 10000; ++i) {  // 100 s
    nu = bs3_step(f, i * h, nu, k1, h);
    f((i + 1) * h, nu, k1);
    fm.K.push_back(kinetic_energy(md, nu));
  }
  fm.nu_end = nu;
  EXPECT_GT((nu - nu0).norm(), 1e-3) << "the motion is trivial (Coriolis did not act)";
  return fm;
}

TEST_P(EveryVehicle, KineticEnergyConservedWithoutDampingRestoringOrInput) {
  const FreeMotion fm = free_motion(GetParam(), false);
  const double K0 = fm.K.front();
  ASSERT_GT(K0, 0.0);
  double worst = 0.0;
  for (double K : fm.K) worst = std::max(worst, std::abs(K - K0) / K0);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(EveryVehicle, KineticEnergyNeverRisesWithDampingAndNoInput) {
  const FreeMotion fm = free_motion(GetParam(), true);
  const double K0 = fm.K.front();
  for (std::size_t k = 1; k < fm.K.size(); ++k) {
    ASSERT_LE(fm.K[k], fm.K[k - 1] + 1e-12 * K0) << "at step " << k;
  }
  EXPECT_LT(fm.K.back(), 0.5 * K0);
}

INSTANTIATE_TEST_SUITE_P(Bundled, EveryVehicle, ::testing::ValuesIn(test::vehicle_files()),
                         [](const auto& info) {
                           std::string n = std::filesystem::path(info.param).stem().string();
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(Restoring, PitchMomentMatchesThePaper) {
  // g4 = W (z_g sinθ + x_g cosθ) (Reading R4, core/MODEL.md); ROPOS: m14 = m z_g = 226.8 kg m
  // and m25 = m x_g = 113.4 kg m as §4.1 states.
  const VehicleParams p = load_vehicle(test::data("vehicles/ropos.yaml")).params();
  const Model<double> md = make_model<double>(p);
  EXPECT_NEAR(md.m14, 226.8, 1e-9);
  EXPECT_NEAR(md.m25, 113.4, 1e-9);
  const double th = 0.2;
  EXPECT_NEAR(restoring_pitch(md, std::sin(th), std::cos(th)),
              2268 * 9.81 * (0.1 * std::sin(th) + 0.05 * std::cos(th)), 1e-9);
}

}  // namespace
}  // namespace auvdx

namespace auvdx {
namespace {

TEST(OpenLoop, SteadySurgeSpeedBalancesThrustAndDamping) {
  // CG on the z axis (x_g = 0): θ = 0 is an equilibrium; τ_u = 500 N alone gives the steady
  // speed of X_u u + X_|u|u u² = τ_u: u = (−725 + √(725² + 4·1000·500)) / 2000 m/s.
  const RunSpec centred = test::with_params(test::setup("ropos-open-loop.yaml"), {"x_g"}, {0.0});
  const RunSpec s = test::edit_scenario(centred, [](Scenario& sc) {
    sc.open_loop.table = {{0.0, 500.0, 0.0, 0.0}};
    sc.duration_s = 300.0;
  });
  const RunResult r = run(s, true);
  ASSERT_FALSE(r.status.diverged) << r.status.reason;
  const double u_expected = (-725.0 + std::sqrt(725.0 * 725.0 + 4.0 * 1000.0 * 500.0)) / 2000.0;
  EXPECT_NEAR(r.timeseries.back().nu[0], u_expected, 1e-6);
  EXPECT_NEAR(r.timeseries.back().eta[3], 0.0, 1e-9);
  EXPECT_NEAR(r.timeseries.back().eta[1], 0.0, 1e-9);
}

TEST(OpenLoop, TimeTableIsInterpolatedAndLimited) {
  const RunSpec s = test::setup("ropos-open-loop.yaml");
  const RunResult r = run(s, true);
  ASSERT_FALSE(r.status.diverged) << r.status.reason;
  const auto at = [&](double t) { return r.timeseries[static_cast<std::size_t>(t / 0.05 + 0.5)]; };
  EXPECT_DOUBLE_EQ(at(30).tau[2], 0.0);
  EXPECT_NEAR(at(60.5).tau[2], 75.0, 1e-9);  // halfway up the ramp from 60 s to 61 s
  EXPECT_DOUBLE_EQ(at(100).tau[2], 150.0);
  EXPECT_DOUBLE_EQ(at(200).tau[2], -150.0);
  // The yaw torque turns the vehicle; the held pitch torque keeps θ near 0 against W x_g.
  EXPECT_GT(at(150).eta[4], 0.5);
  EXPECT_LT(std::abs(at(100).eta[3]), 0.05);
  // With limits on, a command beyond |τ_r| ≤ 350 N m is clipped and counted.
  const RunSpec big = test::edit_scenario(s, [](Scenario& sc) {
    sc.open_loop.table = {{0.0, 0.0, 1112.5, 500.0}};
    sc.duration_s = 10.0;
  });
  const RunResult rb = run(big, true);
  EXPECT_DOUBLE_EQ(rb.timeseries.back().tau[2], 350.0);
  // Saturated throughout a 10-s run: exactly 10 s (200 intervals of 0.05 s, not 201 samples).
  EXPECT_NEAR(rb.indices.saturated_s[2], 10.0, 1e-9);
}

}  // namespace
}  // namespace auvdx
