// The plan and the tables of a study (study/plan.hpp, study/tables.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "study/cost_model.hpp"
#include "study/plan.hpp"
#include "study/tables.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_study {
using namespace packwave;
namespace fs = std::filesystem;

TEST(StudyPlan, LongestFirstAndCWaitsForItsA) {
  Config cfg;
  cfg.study.procedures = {"C", "B"};
  cfg.study.samples = 2;
  cfg.study.first_seed = 7;
  cfg.study.pressures = {1e4, 1e5};
  cfg.study.cycle = true;
  const StudyPlan plan = plan_study(cfg, "/tmp/study", "test");
  ASSERT_EQ(plan.samples.size(), 6u);  // A (for C, not reported), then C, then B, each per seed
  EXPECT_EQ(plan.points, 3u);          // 1e4, 1e5, back to 1e4
  const char* order[] = {"A", "A", "C", "C", "B", "B"};
  const long seeds[] = {7, 8, 7, 8, 7, 8};
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(plan.samples[k].procedure, order[k]);
    EXPECT_EQ(plan.samples[k].seed, seeds[k]);
  }
  EXPECT_FALSE(plan.samples[0].reported);
  EXPECT_TRUE(plan.samples[2].reported);
  EXPECT_EQ(plan.samples[2].depends_on, 0);  // C s7 after A s7
  EXPECT_EQ(plan.samples[3].depends_on, 1);  // C s8 after A s8
  EXPECT_EQ(plan.samples[4].depends_on, -1);
  const auto prep = stage_arguments(plan, 2, SampleStage::Prepare);
  EXPECT_EQ(prep[0], "prepare");
  EXPECT_EQ(prep.back(), "/tmp/study/A/s7/prepare/state.pwstate");  // --from its A
  const auto path = stage_arguments(plan, 4, SampleStage::Path);
  EXPECT_EQ(path[0], "compress");
  EXPECT_EQ(path.back(), "--cycle");
  EXPECT_NE(std::find(path.begin(), path.end(), "10000,100000"), path.end());
}

TEST(StudyPlan, PreparationsStartBeforeTheShortPaths) {
  // The runner's order among ready stages (plan.hpp, stage_tier): a
  // preparation, pulses, or a path whose pulses follow, before any other path.
  StudySample plain, pulsed;
  pulsed.pulse = true;
  EXPECT_EQ(stage_tier(plain, SampleStage::Prepare), 0);
  EXPECT_EQ(stage_tier(plain, SampleStage::Path), 1);
  EXPECT_EQ(stage_tier(plain, SampleStage::Reference), 1);
  EXPECT_EQ(stage_tier(pulsed, SampleStage::Path), 0);
  EXPECT_EQ(stage_tier(pulsed, SampleStage::Reference), 0);
  EXPECT_EQ(stage_tier(pulsed, SampleStage::Pulse), 0);
}

TEST(StudyPlan, PressuresMustIncrease) {
  // A rule of the configuration (config/config.cpp, config_rules), checked
  // when a study file is read, with the file and both pressures named.
  try {
    (void)parse_config("[study]\npressures = [1e5, 1e4]\n", "x.toml");
    ADD_FAILURE() << "decreasing pressures accepted";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("x.toml: study.pressures must increase strictly, got 10000 after 100000"),
        std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW((void)parse_config("[study]\npressures = [1e4, 1e5]\n", "x.toml"));
}

TEST(StudyPlan, FinishedStagesAreReadFromDisk) {
  const fs::path dir = fs::temp_directory_path() / "packwave_test_study_plan";
  fs::remove_all(dir);
  Config cfg;
  cfg.study.procedures = {"D"};
  const StudyPlan plan = plan_study(cfg, dir, "test");
  const StudySample& s = plan.samples[0];
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Prepare);
  fs::create_directories(s.dir / "prepare");
  write_file_atomically(s.dir / "prepare" / "state.pwstate", "x");
  write_file_atomically(s.dir / "prepare" / "summary.json", "{\"equilibrium\": false}");
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Prepare);  // not in equilibrium
  write_file_atomically(s.dir / "prepare" / "summary.json", "{\"phi\": 0.6, \"equilibrium\": true}");
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Path);
  fs::remove_all(dir);
}

TEST(StudyPlan, LaboratorySamplesPulseEveryStepOfTheirTable) {
  // study.pulse sends the laboratory samples' pulses (every seed) through
  // their laboratory.csv; the stage is done when pulses.csv has a row per row
  // of it (session/laboratory_pulses.cpp writes one per step).
  const fs::path dir = fs::temp_directory_path() / "packwave_test_study_lab_pulses";
  fs::remove_all(dir);
  Config cfg;
  cfg.study.procedures = {"E1", "D"};
  cfg.study.samples = 2;
  cfg.study.pulse = true;
  const StudyPlan plan = plan_study(cfg, dir, "test");
  ASSERT_EQ(plan.samples.size(), 4u);
  EXPECT_TRUE(plan.samples[0].pulse && plan.samples[1].pulse);   // E1, both seeds
  EXPECT_TRUE(plan.samples[2].pulse && !plan.samples[3].pulse);  // D, the first seed only
  const StudySample& s = plan.samples[0];
  const auto args = stage_arguments(plan, 0, SampleStage::Pulse);
  EXPECT_EQ(args[0], "pulse");
  EXPECT_EQ(args[1], (s.dir / "laboratory" / "laboratory.csv").string());
  fs::create_directories(s.dir / "laboratory");
  write_file_atomically(s.dir / "laboratory" / "summary.json", "{\"status\": \"completed\"}");
  write_file_atomically(s.dir / "laboratory" / "laboratory.csv", "step,phase\n1,preload\n2,path\n3,path\n");
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Pulse);
  fs::create_directories(s.dir / "pulse");
  write_file_atomically(s.dir / "pulse" / "pulses.csv", "step,V_P_lab\n1,500\n2,510\n");
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Pulse);  // one step short
  write_file_atomically(s.dir / "pulse" / "pulses.csv", "step,V_P_lab\n1,500\n2,510\n3,520\n");
  EXPECT_EQ(stage_on_disk(s, plan.points), SampleStage::Done);
  Config dry = cfg;
  dry.study.pulse = false;  // without study.pulse the deposited sample is done
  fs::remove(s.dir / "pulse" / "pulses.csv");
  EXPECT_EQ(stage_on_disk(plan_study(dry, dir, "test").samples[0], plan.points), SampleStage::Done);
  fs::remove_all(dir);
}

TEST(StudyTables, SummaryIsTheMeanAndSampleDeviation) {
  // Two samples of D at one point: phi 0.58 and 0.60 give mean 0.59 and sample
  // standard deviation 0.01 sqrt(2); the row out of equilibrium is left out;
  // moduli only from rows whose moduli are ok.
  CsvTable t;
  t.header = {"procedure", "seed", "index", "branch", "target_pressure", "equilibrium", "moduli_status"};
  for (const auto& c : summary_columns()) t.header.push_back(c);
  auto row = [&](const char* seed, const char* eq, const char* status, double phi, double b) {
    std::vector<std::string> r{"D", seed, "0", "loading", "10000", eq, status};
    for (const auto& c : summary_columns())
      r.push_back(c == "phi" ? std::to_string(phi) : c == "B" ? std::to_string(b) : "1");
    t.rows.push_back(r);
  };
  row("1", "true", "ok", 0.58, 100.0);
  row("2", "true", "singular", 0.60, 300.0);
  row("3", "false", "ok", 0.90, 900.0);
  const CsvTable s = summarise(t);
  ASSERT_EQ(s.rows.size(), 1u);
  EXPECT_EQ(s.rows[0][s.column("samples")], "2");
  // The table prints 9 significant digits: half a unit of the 9th is 5e-9 relative at most.
  EXPECT_NEAR(std::stod(s.rows[0][s.column("phi_mean")]), 0.59, 5e-9 * 0.59);
  EXPECT_NEAR(std::stod(s.rows[0][s.column("phi_std")]), 0.01 * std::sqrt(2.0), 5e-9 * 0.0142);
  EXPECT_DOUBLE_EQ(std::stod(s.rows[0][s.column("B_mean")]), 100.0);  // the singular row's B left out
}

TEST(StudyTables, OverlayFilesAreCheckedAndMerged) {
  const fs::path f = fs::temp_directory_path() / "packwave_test_lab.csv";
  write_file_atomically(f, "# a citation\nsource,sample,pressure,V_P,V_S\nlab,E1,1e5,500,\n");
  EXPECT_EQ(merged_lab_data({f.string()}), "source,sample,pressure,V_P,V_S\nlab,E1,1e5,500,\n");
  write_file_atomically(f, "source,sample,pressure,V_P,V_S\nlab,E1,-1,500,300\n");
  EXPECT_THROW((void)merged_lab_data({f.string()}), InputError);
  fs::remove(f);
}

TEST(StudyPlan, OedometricStudiesPassTheirPath) {
  Config cfg;
  cfg.study.procedures = {"D"};
  cfg.study.path = Loading::Oedometric;
  const StudyPlan plan = plan_study(cfg, "/tmp/s", "test");
  const auto args = stage_arguments(plan, 0, SampleStage::Path);
  const auto at = std::find(args.begin(), args.end(), "--path");
  ASSERT_NE(at, args.end());
  EXPECT_EQ(*(at + 1), "oedometric");
  const auto prep = stage_arguments(plan, 0, SampleStage::Prepare);
  EXPECT_EQ(std::find(prep.begin(), prep.end(), "--path"), prep.end());  // the preparation is the same
  // The isotropic reference of the same sample: no --path, its own directory and log.
  ASSERT_TRUE(plan.samples[0].reference);
  const auto ref = stage_arguments(plan, 0, SampleStage::Reference);
  EXPECT_EQ(std::find(ref.begin(), ref.end(), "--path"), ref.end());
  const auto out = std::find(ref.begin(), ref.end(), "--output");
  ASSERT_NE(out, ref.end());
  EXPECT_EQ(*(out + 1), (plan.samples[0].dir / "isotropic").string());
  EXPECT_EQ(stage_log(plan.samples[0], SampleStage::Reference), plan.samples[0].dir / "isotropic.log");
  Config iso = cfg;
  iso.study.path = Loading::Isotropic;
  EXPECT_FALSE(plan_study(iso, "/tmp/s", "test").samples[0].reference);
}

TEST(StudyTables, IsotropicReferenceVelocityIsInterpolatedLogLog) {
  // V_P = c P^(1/4) at 1e4 and 1e5 Pa: log-log interpolation is exact for a
  // power law, so at 3e4 Pa it gives c (3e4)^(1/4) to rounding; unloading rows
  // and rows without moduli are not used; outside the pressures: NaN.
  const double c = 60.0;
  auto row = [&](double p, bool unloading, bool moduli) {
    PathRow r;
    r.pressure = p;
    r.unloading = unloading;
    r.equilibrium = true;
    r.has_moduli = moduli;
    r.moduli_status = moduli ? "ok" : "skipped";
    r.V_P = c * std::pow(p, 0.25) * (unloading ? 2.0 : 1.0);
    return r;
  };
  const std::vector<PathRow> ref{row(1e4, false, true), row(1e5, false, true), row(3e4, true, true),
                                 row(5e4, false, false)};
  EXPECT_NEAR(isotropic_velocity_at(ref, 3e4), c * std::pow(3e4, 0.25), 1e-12 * c * std::pow(3e4, 0.25));
  EXPECT_DOUBLE_EQ(isotropic_velocity_at(ref, 1e4), c * std::pow(1e4, 0.25));
  EXPECT_TRUE(std::isnan(isotropic_velocity_at(ref, 2e5)));
  EXPECT_TRUE(std::isnan(isotropic_velocity_at(ref, 5e3)));
}

TEST(StudyPlan, ExpectedCostFollowsTheStepModel) {
  // The model of plan.hpp on the terms of the cost-model table
  // (study/cost_model.csv, whatever the last fit made them): linear in the
  // samples, inverse in the rate (but the moduli, also scaled by the rate),
  // the A of a C counted when A is not studied, twice the path points for an
  // oedometric study.
  const auto term = [](const char* q, const char* k) {
    for (const CostTerm& t : cost_model())
      if (t.quantity == q && t.key == k) return t;
    ADD_FAILURE() << "no term " << q << " " << k;
    return CostTerm{};
  };
  const CostTerm a_dyn = term("preparation_steps", "A"), a_min = term("preparation_steps", "A_minimised");
  const double c = term("preparation_steps", "C").scale, d4000 = term("preparation_steps", "D").scale;
  const double path = term("path_steps", "all").scale, moduli = term("moduli_seconds", "all").scale;
  Config cfg;
  cfg.preparation.grains = 4000;
  cfg.study.procedures = {"D"};
  cfg.study.samples = 1;
  cfg.study.pressures = {1e4, 1e5};
  EXPECT_DOUBLE_EQ(expected_preparation_steps("A", 4000, EndGame::Dynamics), a_dyn.scale);
  EXPECT_NEAR(expected_preparation_steps("A", 500, EndGame::Dynamics),
              a_dyn.scale * std::pow(0.125, a_dyn.exponent), 1e-6);
  // The end game changes A's cost only (the default minimises).
  EXPECT_DOUBLE_EQ(expected_preparation_steps("A", 4000), a_min.scale);
  EXPECT_NEAR(expected_preparation_steps("A", 1000), a_min.scale * std::pow(0.25, a_min.exponent), 1e-6);
  EXPECT_DOUBLE_EQ(expected_preparation_steps("C", 4000, EndGame::Dynamics),
                   expected_preparation_steps("C", 4000));
  const double rate = 1e7;
  const double d = expected_core_seconds(cfg, rate);
  // D at 4000: its steps + 2 points of the path, at 4000 grains, over 1e7; 2 stiffness matrices.
  EXPECT_NEAR(d, (d4000 + 2 * path) * 4000 / rate + 2 * moduli, 1e-9);
  EXPECT_NEAR(expected_core_seconds(cfg, 2 * rate), d / 2, 1e-9);
  cfg.study.samples = 3;
  EXPECT_NEAR(expected_core_seconds(cfg, rate), 3 * d, 1e-9);
  cfg.study.samples = 1;
  cfg.study.procedures = {"C"};
  // C counts its A, minimised or by the dynamics.
  EXPECT_NEAR(expected_core_seconds(cfg, rate), (c + a_min.scale + 2 * path) * 4000 / rate + 2 * moduli,
              1e-9);
  EXPECT_NEAR(expected_chain_seconds(cfg, rate), expected_core_seconds(cfg, rate), 1e-9);
  cfg.preparation.end_game = EndGame::Dynamics;
  EXPECT_NEAR(expected_core_seconds(cfg, rate), (c + a_dyn.scale + 2 * path) * 4000 / rate + 2 * moduli,
              1e-9);
  cfg.study.procedures = {"D"};
  cfg.study.path = Loading::Oedometric;
  EXPECT_NEAR(expected_core_seconds(cfg, rate), (d4000 + 4 * path) * 4000 / rate + 4 * moduli, 1e-9);
  // A liquid: D's wet steps and the wet path's, where the table has them; a
  // procedure never measured wet (B) takes its dry term.
  const double d_wet = term("preparation_steps", "D_wet").scale, path_wet = term("path_steps", "wet").scale;
  EXPECT_DOUBLE_EQ(expected_preparation_steps("D", 4000, EndGame::Dynamics, true), d_wet);
  EXPECT_DOUBLE_EQ(expected_preparation_steps("B", 4000, EndGame::Dynamics, true),
                   expected_preparation_steps("B", 4000, EndGame::Dynamics));
  cfg.study.path = Loading::Isotropic;
  cfg.capillary.liquid_content = 0.005;
  EXPECT_NEAR(expected_core_seconds(cfg, rate), (d_wet + 2 * path_wet) * 4000 / rate + 2 * moduli, 1e-9);
}

TEST(StudyCostModel, TheTableParsesAndItsRowsAreChecked) {
  // Every quantity the plan reads is there, for every procedure.
  for (const char* p : {"A", "A_minimised", "B", "C", "D"})
    EXPECT_GT(cost_term("preparation_steps", p, 4000), 0.0);
  for (const char* p : {"A", "B", "C", "D"}) EXPECT_GT(cost_term("pulse_steps", p, 4000), 0.0);
  EXPECT_GT(cost_term("path_steps", "D", 4000), 0.0);  // a key absent for its quantity: "all"
  // scale (N / 4000)^exponent
  const auto t = parse_cost_model("# c\nquantity,key,scale,exponent,unit\nx,all,2,0.5,s\n", "m.csv");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].scale, 2.0);
  EXPECT_EQ(t[0].exponent, 0.5);
  EXPECT_EQ(t[0].unit, "s");
  for (const char* bad : {"quantity,key,scale,exponent,unit\nx,all,-2,0.5,s\n",
                          "quantity,key,scale,exponent,unit\nx,all,two,0.5,s\n",
                          "quantity,key,scale,exponent,unit\nx,all\n", "q,k\nx,all,2,0.5,s\n"}) {
    try {
      (void)parse_cost_model(bad, "m.csv");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("m.csv:"), std::string::npos) << e.what();
    }
  }
}

TEST(StudyPlan, MeasuredRateIsPositiveAndFinite) {
  Config cfg;
  cfg.preparation.grains = 300;
  const double r = measure_rate(cfg, 0.05);
  EXPECT_TRUE(std::isfinite(r));
  EXPECT_GT(r, 1e4);  // particle-steps/s: any machine that runs the tests is above this
}

}  // namespace packwave_test_study
