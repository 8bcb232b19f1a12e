// Example (a): a vehicle, a controller configuration and a scenario built in code (no file is
// read), assembled into a RunSpec and simulated; then the same run with the CL controller and
// with the CG moved, each a new RunSpec sharing the unchanged parts.
#include <auvdx/auvdx.hpp>
#include <cstdio>
#include <exception>

#include "ropos_run.hpp"

namespace {

void print(const char* label, const auvdx::RunResult& r) {
  const auvdx::Indices& ix = r.indices;
  std::printf("%s RMS_e_L = %.4f m, RMS_e_A = %.5f rad, MIAC_tau_u = %.2f N, samples = %ld\n",
              label, ix.rms_e_L, ix.rms_e_A, ix.miac[0], ix.samples);
}

}  // namespace

int main() {
  try {
    std::printf("auvdx %s\n", auvdx::kVersion);
    const auvdx::RunSpec qv(example::ropos(), example::qv_gains_26(),
                            example::linear_scenario(200.0));
    const auvdx::RunResult a = auvdx::run(qv);
    std::printf("status: %s\n", a.status.diverged ? "diverged" : "ok");
    print("QV", a);
    for (const auto& [name, value] : a.indices.named())
      std::printf("  %s = %.6g\n", name.c_str(), value);

    // The CL controller on the same vehicle and scenario.
    auvdx::ControllerConfig cl_config = qv.controller();
    cl_config.kind = auvdx::ControllerKind::kCL;
    const auvdx::RunResult b = auvdx::run(qv.with_controller(cl_config));
    print("CL", b);

    // The vehicle owns its CG: moving it changes the run.
    const auvdx::RunSpec moved = qv.with_vehicle(qv.vehicle().with_cg(0.2, 0.1, "example"));
    const auvdx::RunResult c = auvdx::run(moved);
    print("QV, x_g = 0.2 m:", c);
    if (a.status.diverged || b.status.diverged || c.status.diverged) return 1;
    std::printf("CG moved: RMS_e_L changed %s\n",
                c.indices.rms_e_L != a.indices.rms_e_L ? "yes" : "no");
    return c.indices.rms_e_L != a.indices.rms_e_L ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simulate_in_code: %s\n", e.what());
    return 1;
  }
}
