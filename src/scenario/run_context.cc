#include "scenario/run_context.h"

#include "control/controller.h"
#include "estimation/estimator.h"
#include "scenario/navigation_stage.h"
#include "sim/simulator.h"

namespace carbench::scenario {

RunContext::RunContext(const Scenario& sc, std::int64_t seed_in, std::vector<RunObserver*> observers_in)
    : scenario(sc), seed(seed_in), observers(std::move(observers_in)) {}

RunContext::~RunContext() = default;

void RunContext::setReference(core::Path path) {
  reference = std::move(path);
  schedule = reference;
  for (auto& p : schedule.points) p.t += scenario.controller_timing.start_delay_s;
}

bool RunContext::started() const { return now >= core::toNanos(scenario.controller_timing.start_delay_s); }

bool RunContext::done() const {
  if (path_done_at && now - *path_done_at > core::kNanosPerSecond / 2) return true;
  return navigation && navigation->finished();
}

void RunContext::deliver(const core::SensorMessage& message) {
  for (auto* t : tasks) t->onMessage(*this, message);
}

void RunContext::publishEstimate(const core::Odometry& e) {
  for (auto* t : tasks) t->onEstimate(*this, e);
}

void RunContext::publishCommand(const core::Twist& cmd) {
  sim->publish(cmd);
  command = cmd;
  for (auto* t : tasks) t->onCommand(*this, cmd);
}

Task::Task(std::string name, double rate_hz, double phase_s)
    : name_(std::move(name)), every_step_(rate_hz <= 0.0), schedule_(every_step_ ? 1.0 : rate_hz, phase_s) {}

void Task::step(RunContext& ctx) {
  if (!every_step_) {
    if (!schedule_.due(ctx.now)) return;
    while (schedule_.due(ctx.now)) schedule_.advance();
  }
  run(ctx);
}

}  // namespace carbench::scenario
