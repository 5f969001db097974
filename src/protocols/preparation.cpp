#include "protocols/preparation.hpp"

#include "core/errors.hpp"

namespace packwave {

const char* protocol_name(Protocol p) {
  switch (p) {
    case Protocol::A:
      return "A";
    case Protocol::B:
      return "B";
    case Protocol::C:
      return "C";
    case Protocol::D:
      return "D";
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
    case Protocol::C:
      return 0.0;
    case Protocol::B:
      return plan.lubricated_friction;
    case Protocol::D:
      return plan.loading_friction;
  }
  return 0.0;
}

const char* stage_name(PreparationStage s) {
  switch (s) {
    case PreparationStage::Assembly:
      return "assembly";
    case PreparationStage::Mixing:
      return "mixing";
    case PreparationStage::FinalCompression:
      return "final compression";
  }
  return "?";
}

PreparationOutcome prepare_packing(Simulation& sim, const PreparationPlan& plan,
                                   const PreparationProgress& progress, PreparationStart start) {
  PreparationOutcome out;
  auto compress = [&](PreparationStage stage) {
    const CompressionOutcome c = compress_to_equilibrium(
        sim, plan.settings.compression, [&](const Simulation& s, const EquilibriumResiduals& r) {
          return !progress || progress(stage, s, r);
        });
    out.steps += c.steps;
    out.residuals = c.residuals;
    out.equilibrium = c.equilibrium;
    out.status = c.status;
    out.message = c.message;
    if (!c.equilibrium) out.failed_stage = stage_name(stage);
    return c.equilibrium;
  };
  // Loading law of C after its mixing: friction (every contact at F_T = 0), damping.
  auto restore_loading = [&] {
    HertzMindlinParams law = sim.law();
    law.friction = plan.loading_friction;
    law.damping_ratio = plan.damping_ratio;
    sim.set_law(law);
    sim.set_friction(plan.loading_friction, true);
    sim.set_free_grain_damping(plan.settings.free_grain_damping);
    sim.set_global_damping(plan.settings.global_damping);
    sim.set_time_step(plan.settings.time_step);
  };

  if (start.stage == PreparationStage::Assembly) {
    if (!start.resumed) {
      sim.set_time_step(plan.settings.time_step);
      sim.set_friction(assembly_friction(plan), true);
    }
    if (!compress(PreparationStage::Assembly) || plan.protocol != Protocol::C) return out;
  }
  if (plan.protocol != Protocol::C) return out;
  if (start.stage != PreparationStage::FinalCompression) {
    const MixingOutcome mix = dilate_and_mix(sim, plan.mixing, [&](const Simulation& s, double) {
      return !progress || progress(PreparationStage::Mixing, s, EquilibriumResiduals{});
    });
    out.mixing = mix;
    out.steps += mix.steps;
    if (mix.status == RunStatus::NumericalTrouble) {
      out.equilibrium = false;
      out.status = mix.status;
      out.message = mix.message;
      out.failed_stage = stage_name(PreparationStage::Mixing);
      return out;
    }
    restore_loading();
  }
  if (start.stage == PreparationStage::FinalCompression && !start.resumed) restore_loading();
  compress(PreparationStage::FinalCompression);
  return out;
}

}  // namespace packwave
