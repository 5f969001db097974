#include "protocols/preparation.hpp"

#include "core/errors.hpp"

namespace packwave {

const char* protocol_name(Protocol p) {
  switch (p) {
    case Protocol::A: return "A";
    case Protocol::B: return "B";
    case Protocol::C: return "C";
    case Protocol::D: return "D";
  }
  return "?";
}

Protocol parse_protocol(const std::string& name) {
  if (name == "A") return Protocol::A;
  if (name == "B") return Protocol::B;
  if (name == "C") return Protocol::C;
  if (name == "D") return Protocol::D;
  throw InputError("protocol '" + name + "' is not one of A, B, C, D");
}

double assembly_friction(const PreparationPlan& plan) {
  switch (plan.protocol) {
    case Protocol::A:
    case Protocol::C: return 0.0;
    case Protocol::B: return plan.lubricated_friction;
    case Protocol::D: return plan.loading_friction;
  }
  return 0.0;
}

PreparationOutcome prepare_packing(
    Simulation& sim, const PreparationPlan& plan,
    const std::function<bool(const std::string&, const Simulation&, const EquilibriumResiduals&)>& progress,
    bool from_a_state) {
  PreparationOutcome out;
  auto compress = [&](const std::string& stage) {
    const CompressionOutcome c = compress_to_equilibrium(
        sim, plan.compression, [&](const Simulation& s, const EquilibriumResiduals& r) {
          return !progress || progress(stage, s, r);
        });
    out.steps += c.steps;
    out.residuals = c.residuals;
    out.equilibrium = c.equilibrium;
    out.status = c.status;
    out.message = c.message;
    if (!c.equilibrium) out.failed_stage = stage;
    return c.equilibrium;
  };

  sim.set_time_step(plan.time_step);
  if (plan.protocol != Protocol::C) {
    sim.set_friction(assembly_friction(plan), true);
    compress(std::string("assembly ") + protocol_name(plan.protocol));
    return out;
  }
  if (!from_a_state) {
    sim.set_friction(0.0, true);
    if (!compress("C: assembly A")) return out;
  }
  const MixingOutcome mix = dilate_and_mix(sim, plan.mixing, [&](const Simulation& s, double) {
    return !progress || progress("C: mixing", s, EquilibriumResiduals{});
  });
  out.mixing = mix;
  out.steps += mix.steps;
  if (mix.status == RunStatus::NumericalTrouble) {
    out.equilibrium = false;
    out.status = mix.status;
    out.message = mix.message;
    out.failed_stage = "C: mixing";
    return out;
  }
  // Back to the loading law: friction (every contact starts at F_T = 0), damping.
  HertzMindlinParams law = sim.law();
  law.friction = plan.loading_friction;
  law.damping_ratio = plan.damping_ratio;
  sim.set_law(law);
  sim.set_friction(plan.loading_friction, true);
  sim.set_free_grain_damping(plan.free_grain_damping);
  sim.set_global_damping(plan.global_damping);
  sim.set_time_step(plan.time_step);
  compress("C: compression");
  return out;
}

}  // namespace packwave
