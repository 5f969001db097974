// Names as data (core/names.hpp): every table round-trips, its names are those
// the files and JSON documents have always held, unknown names are refused, and
// the files that held enums as integers before the names still read.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "config/config.hpp"
#include "config/schema.hpp"
#include "core/errors.hpp"
#include "core/names.hpp"
#include "elasticity/stiffness.hpp"
#include "io/checkpoint.hpp"
#include "io/packing_file.hpp"
#include "io/state_file.hpp"
#include "protocols/enthalpy_minimiser.hpp"
#include "protocols/preparation.hpp"
#include "protocols/pressure_path.hpp"
#include "study/plan.hpp"
#include "support/packings.hpp"
#include "wave/pulse.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_names {
using namespace packwave;

namespace {

/// The table of E is `expected`, in this order (the names are those of the
/// hand-written functions the tables replaced: summary.json, pulse.json, the
/// configuration and the golden tests hold them), and round-trips.
template <class E>
void expect_table(const std::vector<std::pair<E, std::string>>& expected) {
  const auto& table = EnumNames<E>::table;
  ASSERT_EQ(table.size(), expected.size()) << EnumNames<E>::what;
  std::set<std::string> names;
  for (std::size_t k = 0; k < table.size(); ++k) {
    EXPECT_EQ(table[k].first, expected[k].first) << EnumNames<E>::what << " entry " << k;
    EXPECT_EQ(std::string(to_string(expected[k].first)), expected[k].second) << EnumNames<E>::what;
    EXPECT_EQ(parse_enum<E>(to_string(table[k].first)), table[k].first) << table[k].second;
    EXPECT_EQ(to_enum<E>(table[k].second), table[k].first);
    names.insert(table[k].second);
  }
  EXPECT_EQ(names.size(), table.size()) << EnumNames<E>::what << ": a name twice";
  std::vector<std::string> listed;
  for (const auto& [e, name] : expected) listed.push_back(name);
  EXPECT_EQ(enum_names<E>(), listed);
  for (const char* unknown : {"", "?", "unknown", " A", "P "})
    EXPECT_FALSE(parse_enum<E>(unknown).has_value()) << EnumNames<E>::what << ": '" << unknown << "'";
  EXPECT_THROW((void)to_enum<E>("unknown"), InputError);
}

}  // namespace

TEST(Names, EveryTableRoundTripsWithTheNamesOfTheFiles) {
  expect_table<Protocol>({{Protocol::A, "A"}, {Protocol::B, "B"}, {Protocol::C, "C"}, {Protocol::D, "D"}});
  expect_table<EndGame>({{EndGame::Minimise, "minimise"}, {EndGame::Dynamics, "dynamics"}});
  expect_table<PreparationStage>({{PreparationStage::Assembly, "assembly"},
                                  {PreparationStage::Mixing, "mixing"},
                                  {PreparationStage::FinalCompression, "final compression"},
                                  {PreparationStage::Minimisation, "minimisation"},
                                  {PreparationStage::Settling, "settling"},
                                  {PreparationStage::Unloading, "unloading"}});
  expect_table<Loading>({{Loading::Isotropic, "isotropic"},
                         {Loading::Oedometric, "oedometric"},
                         {Loading::Triaxial, "triaxial"}});
  expect_table<MinimiserMethod>({{MinimiserMethod::Lbfgs, "lbfgs"}, {MinimiserMethod::Fire, "fire"}});
  expect_table<MinimiserStatus>({{MinimiserStatus::Converged, "converged"},
                                 {MinimiserStatus::Budget, "budget"},
                                 {MinimiserStatus::Uphill, "uphill"},
                                 {MinimiserStatus::Stopped, "stopped"},
                                 {MinimiserStatus::NumericalTrouble, "numerical_trouble"}});
  expect_table<WaveType>({{WaveType::P, "P"}, {WaveType::S, "S"}});
  expect_table<PulseStatus>({{PulseStatus::Ok, "ok"},
                             {PulseStatus::NoStiffness, "no_stiffness"},
                             {PulseStatus::NumericalTrouble, "numerical_trouble"},
                             {PulseStatus::Stopped, "stopped"}});
  expect_table<SourceSignal>({{SourceSignal::Ricker, "ricker"}, {SourceSignal::SineBurst, "sine-burst"}});
  expect_table<ModuliStatus>({{ModuliStatus::Ok, "ok"},
                              {ModuliStatus::Shifted, "shifted"},
                              {ModuliStatus::NoGeometric, "no-geometric"},
                              {ModuliStatus::Singular, "singular"},
                              {ModuliStatus::IllConditioned, "ill-conditioned"},
                              {ModuliStatus::NoNetwork, "no-network"}});
  expect_table<PackingFormat>({{PackingFormat::State, "packwave-state"},
                               {PackingFormat::LammpsData, "lammps-data"},
                               {PackingFormat::Vtk, "vtk"}});
  expect_table<SampleStage>({{SampleStage::Prepare, "preparation"},
                             {SampleStage::Path, "compression path"},
                             {SampleStage::Reference, "isotropic reference path"},
                             {SampleStage::Pulse, "pulses"},
                             {SampleStage::Done, "done"},
                             {SampleStage::Failed, "failed"}});
  expect_table<RunStatus>({{RunStatus::Completed, "completed"},
                           {RunStatus::Stopped, "stopped"},
                           {RunStatus::NumericalTrouble, "numerical_trouble"}});
  expect_table<LeverArm>({{LeverArm::ContactPoint, "contact_point"}, {LeverArm::Radius, "radius"}});
  expect_table<AxisControl>({{AxisControl::Strain, "strain"}, {AxisControl::Stress, "stress"}});
}

TEST(Names, MessagesAndIntegers) {
  EXPECT_EQ(expected_names<Protocol>(), "one of A, B, C, D");
  try {
    (void)to_enum<Protocol>("E");
    FAIL() << "accepted procedure E";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "protocol 'E' is not one of A, B, C, D");
  }
  // The integers of the files written before the names: the enumerators' values.
  EXPECT_EQ(enum_from_integer<PreparationStage>(2), PreparationStage::FinalCompression);
  EXPECT_EQ(enum_from_integer<PreparationStage>(5), PreparationStage::Unloading);
  EXPECT_FALSE(enum_from_integer<PreparationStage>(6).has_value());
  EXPECT_FALSE(enum_from_integer<LeverArm>(-1).has_value());
  static_assert(parse_enum<WaveType>("S") == WaveType::S);  // usable at compile time
}

TEST(Names, TheConfigurationTakesItsChoicesFromTheTables) {
  const std::map<std::string, std::vector<std::string>> expected = {
      {"contact.lever_arm", enum_names<LeverArm>()},
      {"preparation.end_game", enum_names<EndGame>()},
      {"minimiser.method", enum_names<MinimiserMethod>()},
      {"pulse.signal", enum_names<SourceSignal>()},
      {"study.procedures", {"A", "B", "C", "D", "E1", "E2"}},  // and the laboratory's samples
      {"laboratory.container", enum_names<Container>()},
      {"laboratory.deposition", enum_names<Deposition>()},
      {"study.path", {"isotropic", "oedometric"}}};  // no triaxial study
  std::size_t seen = 0;
  for (const auto& f : config_schema()) {
    const auto it = expected.find(f.key);
    if (it == expected.end()) continue;
    EXPECT_EQ(f.choices, it->second) << f.key;
    ++seen;
  }
  EXPECT_EQ(seen, expected.size());
  const Config c = parse_config(
      "[contact]\nlever_arm = \"radius\"\n[pulse]\nsignal = \"sine-burst\"\n[study]\npath = \"oedometric\"\n",
      "names.toml");
  EXPECT_EQ(c.contact.lever_arm, LeverArm::Radius);
  EXPECT_EQ(c.pulse.signal, SourceSignal::SineBurst);
  EXPECT_EQ(c.study.path, Loading::Oedometric);
  EXPECT_THROW((void)parse_config("[study]\npath = \"triaxial\"\n", "x.toml"), InputError);
  const std::string back = config_toml(c);
  EXPECT_NE(back.find("lever_arm = \"radius\""), std::string::npos);
  EXPECT_NE(back.find("signal = \"sine-burst\""), std::string::npos);
  EXPECT_NE(back.find("path = \"oedometric\""), std::string::npos);
}

TEST(Names, CheckpointStagesByNameAndTheOldIntegers) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "packwave_test_names_checkpoint";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Material glass = test::glass();
  const Simulation sim = test::dense_random(glass, test::law_of(glass, 0.3, 0.98), 60, 0.5, 3, 1e-2, 50.0);
  // As prepare writes it now: the stage by name.
  save_checkpoint(dir, sim, {"C", to_string(PreparationStage::FinalCompression), sim.step(), 0, 0});
  auto ck = load_checkpoint(dir, 1, StateValidation{});
  ASSERT_TRUE(ck.has_value());
  EXPECT_EQ(ck->record.stage, "final compression");
  EXPECT_EQ(checkpoint_stage(ck->record.stage, "ck"), PreparationStage::FinalCompression);
  // As the builds before the names wrote it: the same metadata, the stage's integer.
  save_state(checkpoint_path(dir), sim,
             {{"checkpoint.protocol", "C"},
              {"checkpoint.stage", "2"},
              {"checkpoint.step", std::to_string(sim.step())},
              {"checkpoint.first_step", "0"},
              {"checkpoint.evaluations", "0"}});
  ck = load_checkpoint(dir, 1, StateValidation{});
  ASSERT_TRUE(ck.has_value());
  EXPECT_EQ(checkpoint_stage(ck->record.stage, "ck"), PreparationStage::FinalCompression);
  EXPECT_EQ(checkpoint_stage("4", "ck"), PreparationStage::Settling);
  EXPECT_EQ(checkpoint_stage("unloading", "ck"), PreparationStage::Unloading);
  // The minimisation is never checkpointed; other texts are damage.
  for (const char* bad : {"minimisation", "3", "6", "-1", "Assembly", ""})
    EXPECT_THROW((void)checkpoint_stage(bad, "ck"), InputError) << bad;
  std::filesystem::remove_all(dir);
}

TEST(Names, StateFilesHoldTheLeverArmAndTheModesByNameAndReadTheOldNumbers) {
  // tests/data/D4000_long_z.pwstate, an early version-4 file: the lever arm as
  // the integer 0 and the drive's modes as the reals 1, 1, 1.
  const Simulation old = load_state(std::string(PACKWAVE_TEST_DATA) + "/D4000_long_z.pwstate");
  EXPECT_EQ(old.law().lever_arm, LeverArm::ContactPoint);
  for (AxisControl m : old.control().drive.mode) EXPECT_EQ(m, AxisControl::Stress);
  const Material glass = test::glass();
  Simulation sim = test::dense_random(glass, test::law_of(glass, 0.3, 0.98), 60, 0.5, 3, 1e-2, 50.0);
  HertzMindlinParams law = sim.law();
  law.lever_arm = LeverArm::Radius;
  sim.set_law(law);
  CellControl control = sim.control();
  control.drive.mode = {AxisControl::Strain, AxisControl::Stress, AxisControl::Strain};
  sim.set_control(control);
  const std::string bytes = encode_state(sim);
  EXPECT_NE(bytes.find("radius"), std::string::npos);
  EXPECT_NE(bytes.find("strain,stress,strain"), std::string::npos);
  const Simulation back = decode_state(bytes, "names.pwstate");
  EXPECT_EQ(back.law().lever_arm, LeverArm::Radius);
  EXPECT_EQ(back.control().drive.mode, control.drive.mode);
  EXPECT_EQ(encode_state(back), bytes);
}

}  // namespace packwave_test_names
