#pragma once
/// \file run.hpp
/// The description of one closed-loop run: a vehicle, a controller configuration and a
/// scenario, each validated and immutable once inside a RunSpec. A RunSpec is a cheap value (it
/// shares its three parts); changing one part gives a new RunSpec and leaves the others shared.
/// The simulator keeps a copy of the RunSpec it was built from, so no temporary can dangle.
///
/// Each fact lives in one place: the CG and the actuator limits (values and whether they are
/// enforced) in the Vehicle; the law, gains, nominal-model rule and anti-windup in the
/// ControllerConfig; time, trajectory, disturbance and initial state in the Scenario.
#include <memory>
#include <string>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/scenario.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

class RunSpec {
 public:
  /// Validates the controller and the scenario (the vehicle validated itself); InputError
  /// naming `source` otherwise. A closed-loop controller needs gains.
  RunSpec(Vehicle vehicle, ControllerConfig controller, Scenario scenario,
          const std::string& source = "code");

  const Vehicle& vehicle() const { return *vehicle_; }
  const ControllerConfig& controller() const { return *controller_; }
  const Scenario& scenario() const { return *scenario_; }
  /// A name for messages and reports: the scenario's name.
  const std::string& name() const { return scenario_->name; }

  RunSpec with_vehicle(Vehicle v) const;
  RunSpec with_controller(ControllerConfig c, const std::string& source = "code") const;
  RunSpec with_scenario(Scenario s, const std::string& source = "code") const;

 private:
  RunSpec() = default;
  std::shared_ptr<const Vehicle> vehicle_;
  std::shared_ptr<const ControllerConfig> controller_;
  std::shared_ptr<const Scenario> scenario_;
};

}  // namespace auvdx
