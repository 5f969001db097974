// LAMMPS data files (atom_style sphere): round trip and bad input.
#include <gtest/gtest.h>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"
#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_lammps_data {
using namespace packwave;

TEST(LammpsData, RoundTripKeepsGeometryAndVelocities) {
  const Material m = test::glass();
  Mat3 shape;
  shape << 1.0, 0.2, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 1.0;
  const Simulation sim = test::dense_random(m, test::law_of(m, 0.3, 0.0), 200, 0.6, 4, 1e-2, 10.0, shape);
  const LammpsPacking back = parse_lammps_data(format_lammps_data(sim), "rt.data");
  ASSERT_EQ(back.radius.size(), size_t(sim.grains().size()));
  EXPECT_LT((back.cell.matrix() - sim.cell().matrix()).norm(), 1e-15 * sim.cell().matrix().norm());
  for (Index k = 0; k < sim.grains().size(); ++k) {
    EXPECT_DOUBLE_EQ(back.radius[k], sim.grains().radius[k]);
    // Same position modulo the cell (image flags restore the unwrapped one).
    const Vec3 d = back.reduced[k] - sim.grains().reduced[k];
    EXPECT_LT(d.norm(), 1e-12);
    EXPECT_LT((back.velocity[k] - sim.grains().velocity[k]).norm(),
              1e-15 + 1e-12 * sim.grains().velocity[k].norm());
  }
}

TEST(LammpsData, GeneralCellIsRotatedToLammpsForm) {
  // A cell that is not upper triangular is written in LAMMPS's form; pair
  // distances are unchanged by the rotation.
  const Material m = test::glass();
  const Mat3 rot = Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  const Simulation sim = test::dense_random(m, test::law_of(m, 0.3, 0.0), 100, 0.6, 4, 0.0, 0.0, rot);
  const LammpsPacking back = parse_lammps_data(format_lammps_data(sim), "rot.data");
  const Mat3& h = back.cell.matrix();
  EXPECT_EQ(h(1, 0), 0.0);
  EXPECT_EQ(h(2, 0), 0.0);
  EXPECT_EQ(h(2, 1), 0.0);
  EXPECT_NEAR(h.determinant(), sim.cell().volume(), 1e-12 * sim.cell().volume());
  for (Index k = 1; k < 10; ++k) {
    const Vec3 d0 = sim.cell().matrix() * (sim.grains().reduced[k] - sim.grains().reduced[0]);
    const Vec3 d1 = h * (back.reduced[k] - back.reduced[0]);
    EXPECT_NEAR(d0.norm(), d1.norm(), 1e-12 * d0.norm());
  }
}

TEST(LammpsData, BadFilesNameTheLine) {
  const std::string head =
      "comment\n\n2 atoms\n1 atom types\n0 1e-3 xlo xhi\n0 1e-3 ylo yhi\n0 1e-3 zlo zhi\n\nAtoms # "
      "sphere\n\n";
  auto message = [](const std::string& text) {
    try {
      (void)parse_lammps_data(text, "bad.data");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(head + "1 1 -3e-4 2500 0 0 0\n2 1 3e-4 2500 5e-4 5e-4 5e-4\n")
                .find("bad.data:11: diameter must be positive"),
            std::string::npos);
  EXPECT_NE(message(head + "1 1 3e-4 2500 0 zero 0\n").find("bad.data:11: expected a finite number for y"),
            std::string::npos);
  EXPECT_NE(message(head + "1 1 3e-4 2500 0 0 0\n").find("atom 2 is missing"), std::string::npos);
  EXPECT_NE(message(head + "1 1 3e-4 2500 0 0\n").find("7 or 10 columns"), std::string::npos);
  EXPECT_NE(message("comment\n\n2 atoms\n").find("xlo xhi"), std::string::npos);
}

}  // namespace packwave_test_lammps_data
