// The path table (io/path_table.hpp): one column list writes and reads it.
#include <gtest/gtest.h>

#include "core/errors.hpp"
#include "io/path_table.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_path_table {
using namespace packwave;

namespace {

PathRow sample_row(bool moduli) {
  PathRow r;
  r.index = 3;
  r.unloading = true;
  r.target_pressure = 3.16227766e5;
  r.pressure = 316227.1;
  r.phi = 0.6391;
  r.z_star = 6.01;
  r.equilibrium = true;
  r.steps = 12400;
  r.wall_seconds = 1.25;
  r.residual_force = 0.81;
  r.has_moduli = moduli;
  r.B = 1.5e8;
  r.V_P = 612.5;
  r.floppy_modes = 12;
  r.moduli_status = "ok";
  r.moduli_seconds = 0.5;
  r.contact_numbers = {3, 0, 1, 7};
  r.state = "state_03_3.16e+05Pa.pwstate";
  return r;
}

}  // namespace

TEST(PathTable, RowsRoundTrip) {
  const std::vector<PathRow> rows{sample_row(true), sample_row(false)};
  const std::string text = format_path_table(rows);
  const std::vector<PathRow> back = parse_path_table(text, "path.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(format_path_table(back), text);  // the written forms are read back exactly
  EXPECT_EQ(back[0].index, 3);
  EXPECT_TRUE(back[0].unloading);
  EXPECT_TRUE(back[0].equilibrium);
  EXPECT_EQ(back[0].steps, 12400);
  EXPECT_DOUBLE_EQ(back[0].B, 1.5e8);
  EXPECT_EQ(back[0].contact_numbers, (std::vector<long>{3, 0, 1, 7}));
  EXPECT_FALSE(back[1].has_moduli);
  EXPECT_EQ(back[1].moduli_status, "skipped");
  EXPECT_EQ(back[1].state, rows[1].state);
}

TEST(PathTable, HeaderListsTheColumnsOnce) {
  const auto cols = path_table_columns();
  EXPECT_EQ(cols.front(), "index");
  EXPECT_EQ(cols.back(), "state");
  EXPECT_NE(path_table_header().find("target_pressure,pressure,phi"), std::string::npos);
  for (size_t a = 0; a < cols.size(); ++a)
    for (size_t b = a + 1; b < cols.size(); ++b) EXPECT_NE(cols[a], cols[b]);
}

TEST(PathTable, BadFieldsNameTheRowAndColumn) {
  std::string text = format_path_table({sample_row(true)});
  try {
    (void)parse_path_table("a,b\n1,2\n", "other.csv");
    FAIL() << "accepted another table";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a packwave path table"), std::string::npos);
  }
  const auto at = text.find(",true,");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, ",maybe,");
  try {
    (void)parse_path_table(text, "path.csv");
    FAIL() << "accepted a bad field";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path.csv: data row 1: column 'equilibrium' expects true or false"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace packwave_test_path_table
