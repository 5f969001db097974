// State files: a save/load round trip resumes bit for bit; damaged files are
// rejected with a message naming the file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/state_file.hpp"
#include "protocols/preparation.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_state_file {
using namespace packwave;

namespace {

const Material kGlass = test::glass();

Simulation running_packing() {
  Simulation sim = test::dense_random(kGlass, test::law_of(kGlass, 0.3, 0.98), 300, 0.57, 5, 1e-2, 50.0);
  CellControl c{CellDrive::isotropic_pressure(1e6), {}};
  c.law.deviatoric_damping_ratio = 0.25;  // its own damping of the shape changes, which the file must keep
  sim.set_control(c);
  sim.run(200);
  return sim;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(StateFile, ResumedRunContinuesBitForBit) {
  Simulation straight = running_packing();
  Simulation resumed = decode_state(encode_state(straight), "memory");
  EXPECT_EQ(encode_state(resumed), encode_state(straight));  // the round trip itself is exact
  straight.run(700);
  resumed.run(700);
  EXPECT_EQ(straight.step(), resumed.step());
  EXPECT_TRUE(same_bits(straight.grains().reduced, resumed.grains().reduced));
  EXPECT_TRUE(same_bits(straight.grains().velocity, resumed.grains().velocity));
  EXPECT_TRUE(same_bits(straight.grains().omega, resumed.grains().omega));
  EXPECT_EQ(std::memcmp(straight.cell().matrix().data(), resumed.cell().matrix().data(), sizeof(Mat3)), 0);
  EXPECT_EQ(encode_state(straight), encode_state(resumed));
}

TEST(StateFile, SavedFileLoadsBack) {
  const Simulation sim = running_packing();
  const auto path = std::filesystem::temp_directory_path() / "packwave_test_state.pwstate";
  save_state(path, sim);
  const Simulation back = load_state(path);
  EXPECT_EQ(encode_state(back), encode_state(sim));
  // Each pair's force and torques, rebuilt from the saved normal force and
  // history, are those of the pass that ran before the save, bit for bit.
  long touching = 0;
  for (Index p = 0; p < static_cast<Index>(sim.neighbors().pairs().size()); ++p) {
    const PairContact a = sim.pair_contact(p), b = back.pair_contact(p);
    touching += sim.contacts().touching[p];
    ASSERT_EQ(std::memcmp(&a, &b, sizeof(PairContact)), 0) << "pair " << p;
  }
  EXPECT_GT(touching, 0);
  std::filesystem::remove(path);
}

/// The bytes of a state file with a new payload (size and checksum redone).
std::string with_payload(const std::string& file, std::uint32_t version, const std::string& payload) {
  constexpr size_t kHeader = 8 + 4 + 8;
  std::string out = file.substr(0, kHeader);
  const std::uint64_t size = payload.size();
  std::memcpy(out.data() + 8, &version, sizeof(version));
  std::memcpy(out.data() + 12, &size, sizeof(size));
  const std::uint64_t sum = fnv1a64(payload);
  out += payload;
  out.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
  return out;
}

const std::string kFixture = std::string(PACKWAVE_TEST_DATA) + "/v3_D60.pwstate";

TEST(StateFile, VersionThreeFileLoadsAndConvertsExactly) {
  // tests/data/v3_D60.pwstate was written by the version-3 writer (packwave of
  // December 2026, `packwave prepare --protocol D`, 60 grains, seed 2). It
  // loads, and its version-4 encoding decodes to the same simulation.
  const Simulation v3 = load_state(kFixture);
  EXPECT_EQ(v3.grains().size(), 60);
  const std::string v4 = encode_state(v3);
  const Simulation back = decode_state(v4, "v4.pwstate");
  EXPECT_EQ(encode_state(back), v4);
  EXPECT_TRUE(same_bits(back.grains().reduced, v3.grains().reduced));
  EXPECT_TRUE(same_bits(back.contacts().history, v3.contacts().history));
  EXPECT_EQ(back.control().law.deviatoric_damping_ratio, v3.control().law.deviatoric_damping_ratio);
}

TEST(StateFile, VersionTwoFileLoadsWithTheDampingItWasWrittenWith) {
  // A version-2 file is a version-3 one without the deviatoric damping ratio
  // (8 bytes after the cell's damping ratio, at byte 240 of the payload: the
  // material, law, integration and control fields before it). It was written
  // by a build whose cell damped its shape changes with damping_ratio.
  const std::string v3 = read_file(kFixture);
  const Simulation sim = decode_state(v3, "v3.pwstate");
  constexpr size_t kHeader = 8 + 4 + 8;
  constexpr size_t kOffset = 4 * 8 + (4 * 8 + 4) + 5 * 8 + (3 * 4 + 3 * 8 + 9 * 8) + 3 * 8;
  double stored = 0.0;
  std::memcpy(&stored, v3.data() + kHeader + kOffset, sizeof(double));
  ASSERT_EQ(stored, sim.control().law.deviatoric_damping_ratio);  // the layout assumed here is the writer's
  ASSERT_NE(sim.control().law.deviatoric_damping_ratio, sim.control().law.damping_ratio);
  std::string payload = v3.substr(kHeader, v3.size() - kHeader - 8);
  payload.erase(kOffset, sizeof(double));
  const Simulation old = decode_state(with_payload(v3, 2, payload), "v2.pwstate");
  EXPECT_EQ(old.control().law.deviatoric_damping_ratio, sim.control().law.damping_ratio);
  EXPECT_EQ(old.control().law.damping_ratio, sim.control().law.damping_ratio);
  EXPECT_TRUE(same_bits(old.grains().reduced, sim.grains().reduced));
}

TEST(StateFile, KeyedParametersAreReadByNameWithDefaults) {
  // Versions 4 to 6 hold their parameters by name: remove the entry of one (as a file
  // written before that parameter existed would lack it) and the reader takes
  // the struct's default; the metadata round-trips.
  const Simulation sim = running_packing();
  const std::string file = encode_state(sim, {{"note", "kept"}});
  StateMetadata meta;
  (void)decode_state(file, "meta.pwstate", 1, {}, &meta);
  EXPECT_EQ(meta.at("note"), "kept");
  const std::string key = "cell.deviatoric_damping_ratio";
  constexpr size_t kHeader = 8 + 4 + 8;
  std::string payload = file.substr(kHeader, file.size() - kHeader - 8);
  const size_t at = payload.find(key);
  ASSERT_NE(at, std::string::npos);
  payload.erase(at - 4, 4 + key.size() + 1 + 8);  // length, key, kind, value
  std::uint64_t count = 0;
  std::memcpy(&count, payload.data(), sizeof(count));
  --count;
  std::memcpy(payload.data(), &count, sizeof(count));
  const Simulation back = decode_state(with_payload(file, 6, payload), "older.pwstate");
  EXPECT_EQ(back.control().law.deviatoric_damping_ratio, CellLaw{}.deviatoric_damping_ratio);
  EXPECT_EQ(back.control().law.damping_ratio, sim.control().law.damping_ratio);
  EXPECT_TRUE(same_bits(back.grains().velocity, sim.grains().velocity));
}

TEST(StateFile, AVersionFiveFileIsDry) {
  // Version 6 adds a flag per pair, last (a liquid bridge): the same payload
  // without it, labelled 5, reads back with no bridge and the same grains.
  const Simulation sim = running_packing();
  const std::string file = encode_state(sim);
  constexpr size_t kHeader = 8 + 4 + 8;
  std::string payload = file.substr(kHeader, file.size() - kHeader - 8);
  payload.resize(payload.size() - sim.neighbors().pairs().size());
  const Simulation back = decode_state(with_payload(file, 5, payload), "v5.pwstate");
  EXPECT_FALSE(back.capillary().active());
  EXPECT_EQ(back.bridges().bridges, 0);
  EXPECT_TRUE(same_bits(back.grains().reduced, sim.grains().reduced));
}

TEST(StateFile, TruncatedFileIsRejected) {
  const std::string bytes = encode_state(running_packing());
  for (size_t cut : {size_t(4), size_t(20), bytes.size() / 2, bytes.size() - 1}) {
    try {
      (void)decode_state(bytes.substr(0, cut), "cut.pwstate");
      FAIL() << "accepted a file cut at " << cut;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.pwstate"), std::string::npos);
    }
  }
}

TEST(StateFile, CorruptedFileIsRejectedByTheChecksum) {
  std::string bytes = encode_state(running_packing());
  bytes[bytes.size() / 2] ^= 0x10;
  try {
    (void)decode_state(bytes, "flip.pwstate");
    FAIL() << "accepted a corrupted file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST(StateFile, OtherFilesAreRejected) {
  EXPECT_THROW((void)decode_state("LAMMPS data file\n", "x.data"), InputError);
  EXPECT_THROW((void)load_state("/nonexistent/dir/state.pwstate"), InputError);
}

TEST(Checkpoint, KeepsTheSettlingStageAndTheMinimisersEvaluations) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "packwave_test_checkpoint";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Simulation sim = running_packing();
  save_checkpoint(dir, sim, {"A", to_string(PreparationStage::Settling), sim.step(), 0, 23829});
  const auto ck = load_checkpoint(dir, 1, StateValidation{});
  ASSERT_TRUE(ck.has_value());
  EXPECT_EQ(ck->record.protocol, "A");
  EXPECT_EQ(checkpoint_stage(ck->record.stage, "ck"), PreparationStage::Settling);
  EXPECT_EQ(ck->record.evaluations, 23829);
  EXPECT_EQ(encode_state(ck->sim), encode_state(sim));
  // The minimisation is never checkpointed: such a record is damaged
  // (tests/unit/test_names.cpp: the stages of older records, by integer).
  save_checkpoint(dir, sim, {"A", to_string(PreparationStage::Minimisation), sim.step(), 0, 0});
  const auto damaged = load_checkpoint(dir, 1, StateValidation{});
  ASSERT_TRUE(damaged.has_value());
  EXPECT_THROW((void)checkpoint_stage(damaged->record.stage, "ck"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace packwave_test_state_file
