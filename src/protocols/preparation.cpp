#include "protocols/preparation.hpp"

#include <chrono>

#include "core/errors.hpp"
#include "core/parse.hpp"

namespace packwave {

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

PreparationStage checkpoint_stage(const std::string& text, const std::string& source) {
  std::optional<PreparationStage> stage = parse_enum<PreparationStage>(text);
  if (!stage)
    if (const auto v = parse_integer(text)) stage = enum_from_integer<PreparationStage>(*v);
  if (stage && *stage != PreparationStage::Minimisation) return *stage;
  std::string names;
  for (const auto& [s, name] : EnumNames<PreparationStage>::table)
    if (s != PreparationStage::Minimisation) names += (names.empty() ? "" : ", ") + std::string(name);
  throw InputError(source + ": checkpoint stage '" + text + "' is not one of " + names);
}

PreparationOutcome prepare_packing(Simulation& sim, const PreparationPlan& plan,
                                   const PreparationProgress& progress, PreparationStart start) {
  using Clock = std::chrono::steady_clock;
  PreparationOutcome out;
  auto cost = [&](PreparationStage stage, long steps, long evaluations, Clock::time_point t0) {
    out.stages.push_back(
        {to_string(stage), steps, evaluations, std::chrono::duration<double>(Clock::now() - t0).count()});
    out.force_evaluations += evaluations;
  };
  // A compression to equilibrium at P0. With `hand_over`, it stops early (and
  // says so) once every controlled stress is within minimiser.handover_stress
  // of P0: the gas has jammed, the minimiser takes over. That test comes before
  // the caller's progress, so no checkpoint is taken at the check that hands over.
  struct Compressed {
    bool equilibrium = false;
    bool handed_over = false;
  };
  auto compress = [&](PreparationStage stage, bool hand_over, long settle_steps) {
    const auto t0 = Clock::now();
    Compressed res;
    CompressionParams params = plan.settings.compression;
    params.settle_steps = settle_steps;
    const long step0 = sim.step();
    const CompressionOutcome c =
        compress_to_equilibrium(sim, params, [&](const Simulation& s, const EquilibriumResiduals& r) {
          const bool at_pressure = r.stress < plan.minimiser.handover_stress;
          if (at_pressure && stage == PreparationStage::Assembly && out.steps_to_pressure < 0)
            out.steps_to_pressure = s.step() - step0;
          if (at_pressure && hand_over) {
            res.handed_over = true;
            return false;
          }
          return !progress || progress(stage, s, r, out.force_evaluations + (s.step() - step0));
        });
    out.steps += c.steps;
    cost(stage, c.steps, c.steps, t0);
    out.residuals = c.residuals;
    out.equilibrium = c.equilibrium;
    out.status = c.status;
    out.message = c.message;
    if (!c.equilibrium && !res.handed_over) out.failed_stage = to_string(stage);
    res.equilibrium = c.equilibrium;
    return res;
  };
  // A minimisation of the end game at pressure p, as `stage`; false when it
  // stopped or failed (a spent budget goes on: the dynamics finishes the end game).
  auto minimise = [&](PreparationStage stage, double p, std::optional<MinimiserOutcome>& slot) {
    const auto t0 = Clock::now();
    const MinimiserOutcome m = minimise_enthalpy(
        sim, p, plan.settings.compression.tolerances, plan.minimiser,
        [&](const Simulation& s, long evaluations, const EquilibriumResiduals& r) {
          return !progress || progress(stage, s, r, out.force_evaluations + evaluations);
        },
        plan.settings.compression.check_interval);
    cost(stage, 0, m.evaluations, t0);
    slot = m;
    out.residuals = m.residuals;
    if (m.status == MinimiserStatus::Stopped || m.status == MinimiserStatus::NumericalTrouble) {
      out.equilibrium = false;
      out.failed_stage = to_string(stage);
      if (m.status == MinimiserStatus::NumericalTrouble) {
        out.status = RunStatus::NumericalTrouble;
        out.message = m.message;
      } else {
        out.status = RunStatus::Stopped;
      }
      return false;
    }
    return true;
  };
  // The assembly: the dynamics until the gas has jammed, then for a
  // frictionless law the minimiser (at the preload, then unloading to P0) and
  // the settling from rest, which confirms the criterion (or, when the
  // minimiser did not converge, finishes the end game by the dynamics).
  auto assemble = [&] {
    if (start.stage == PreparationStage::Settling)
      return compress(PreparationStage::Settling, false, 0).equilibrium;  // resumed there
    const double p0 = plan.settings.compression.pressure;
    const bool preloaded = plan.minimiser.preload > 1.0;
    if (start.stage != PreparationStage::Unloading) {
      const bool minimising = plan.end_game == EndGame::Minimise && sim.law().friction == 0.0;
      const Compressed dyn = compress(PreparationStage::Assembly, minimising, 0);
      if (!dyn.handed_over) return dyn.equilibrium;
      // The packing is stiffer at the preload and its creep towards the jammed
      // density shorter (enthalpy_minimiser.hpp, MinimiserParams::preload).
      if (preloaded) out.preload_pressure = plan.minimiser.preload * p0;
      if (!minimise(PreparationStage::Minimisation, preloaded ? out.preload_pressure : p0,
                    preloaded ? out.preload : out.minimiser))
        return false;
    }
    if (preloaded || start.stage == PreparationStage::Unloading) {
      // At rest at the preload (or resumed there): the caller's checkpoint.
      if (progress && !progress(PreparationStage::Unloading, sim, out.residuals, out.force_evaluations)) {
        out.equilibrium = false;
        out.failed_stage = to_string(PreparationStage::Unloading);
        return false;
      }
      if (!minimise(PreparationStage::Unloading, p0, out.minimiser)) return false;
    }
    return compress(PreparationStage::Settling, false, plan.minimiser.confirm_steps).equilibrium;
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

  if (start.stage == PreparationStage::Assembly || start.stage == PreparationStage::Settling ||
      start.stage == PreparationStage::Unloading) {
    if (start.stage == PreparationStage::Assembly && !start.resumed) {
      sim.set_time_step(plan.settings.time_step);
      sim.set_friction(assembly_friction(plan), true);
    }
    if (!assemble() || plan.protocol != Protocol::C) return out;
  }
  if (plan.protocol != Protocol::C) return out;
  if (start.stage != PreparationStage::FinalCompression) {
    const auto t0 = Clock::now();
    const long step0 = sim.step();
    const MixingOutcome mix = dilate_and_mix(sim, plan.mixing, [&](const Simulation& s, double) {
      return !progress || progress(PreparationStage::Mixing, s, EquilibriumResiduals{},
                                   out.force_evaluations + (s.step() - step0));
    });
    cost(PreparationStage::Mixing, mix.steps, mix.steps, t0);
    out.mixing = mix;
    out.steps += mix.steps;
    if (mix.status == RunStatus::NumericalTrouble || mix.status == RunStatus::Stopped) {
      out.equilibrium = false;
      out.status = mix.status;
      out.message = mix.message;
      out.failed_stage = to_string(PreparationStage::Mixing);
      return out;
    }
    restore_loading();
  }
  if (start.stage == PreparationStage::FinalCompression && !start.resumed) restore_loading();
  compress(PreparationStage::FinalCompression, false, 0);
  return out;
}

}  // namespace packwave
