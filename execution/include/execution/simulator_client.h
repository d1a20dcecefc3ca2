#pragma once
// The execution interface over hironx-sim's JSON-RPC protocol (see simulator.h).

#include <memory>
#include <string>

#include "execution/controller.h"
#include "geometry/robot_model.h"

namespace cellplan::execution {

class SimulatorClient : public Controller {
 public:
  // Connects to HOST:PORT; throws ControllerError(kConnection) naming the address when it cannot.
  SimulatorClient(const geometry::RobotModel& robot, const std::string& address, double timeout_s = 120.0);
  ~SimulatorClient() override;

  void setJointAnglesOfGroup(const std::string& group, const Eigen::VectorXd& angles, double tm) override;
  void setJointAnglesSequenceOfGroup(const std::string& group, const std::vector<Eigen::VectorXd>& angles,
                                     const std::vector<double>& tms) override;
  void setJointAnglesSequenceOfGroups(const std::vector<std::string>& groups,
                                      const std::vector<std::vector<Eigen::VectorXd>>& angles,
                                      const std::vector<double>& tms) override;
  bool startsGroupsTogether() const override { return true; }
  void waitInterpolationOfGroup(const std::string& group) override;
  void clearOfGroup(const std::string& group, double tm) override;
  void setHandWidth(const std::string& hand, double width, double tm) override;
  void servoOn() override;
  void servoOff() override;
  void goInitial(double tm) override;
  void goOffPose(double tm) override;
  Eigen::VectorXd jointAngles() override;
  bool isEmpty() override;
  ControllerStatus status() override;
  // getObjectPose; nullopt when hironx-sim follows no object (started without --plan).
  std::optional<ObservedObject> observedObject() override;

  // A raw call, for tests and tools: the result, or ControllerError with the server's code.
  std::string call(const std::string& method, const std::string& params_json);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::execution
