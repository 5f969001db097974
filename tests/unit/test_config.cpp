// The declared configuration schema: defaults, round trip, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "config/config.hpp"
#include "config/domain.hpp"
#include "core/errors.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_config {
using namespace packwave;

TEST(Config, DefaultDocumentParsesToTheDefaults) {
  const Config c = parse_config(default_config_toml(), "defaults.toml");
  EXPECT_EQ(config_toml(c), config_toml(Config{}));
  EXPECT_DOUBLE_EQ(c.material.young_modulus, 70e9);
  EXPECT_DOUBLE_EQ(c.contact.damping_ratio, 0.98);
}

TEST(Config, TheDefaultDocumentListsEveryKey) {
  // Every key of the schema, as config_toml writes them all, in its section of
  // the commented defaults that the error messages send users to (the
  // laboratory's keys were missing from it).
  const std::string doc = default_config_toml();
  std::istringstream all(config_toml(Config{}));
  std::string line, section;
  int keys = 0;
  while (std::getline(all, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line;
      EXPECT_NE(doc.find("\n" + section + "\n"), std::string::npos) << section;
      continue;
    }
    const std::string key = line.substr(0, line.find(" = "));
    const auto at = doc.find("\n" + section + "\n");
    if (at == std::string::npos) continue;  // the section's absence is reported above
    const auto next = doc.find("\n[", at + 1);
    const auto in_section = doc.substr(at, next == std::string::npos ? std::string::npos : next - at);
    EXPECT_NE(in_section.find("\n" + key + " = "), std::string::npos) << section << " " << key;
    ++keys;
  }
  EXPECT_GT(keys, 100);
}

TEST(Config, ValuesAreRead) {
  const Config c = parse_config(
      "[material]\ndiameter = 3e-4\n[contact]\nfriction = 0.5\nlever_arm = \"radius\"\n"
      "[preparation]\ngrains = 4000\n",
      "x.toml");
  EXPECT_DOUBLE_EQ(c.material.diameter, 3e-4);
  EXPECT_DOUBLE_EQ(c.contact.friction, 0.5);
  EXPECT_EQ(c.contact.lever_arm, LeverArm::Radius);
  EXPECT_EQ(c.preparation.grains, 4000);
  EXPECT_EQ(c.contact_law().friction, 0.5);
}

TEST(Config, EveryErrorIsReportedAtOnceWithFileLineAndKey) {
  const std::string text =
      "[material]\n"
      "diameter = -1.0\n"      // line 2: out of range
      "poisson_ratio = 0.5\n"  // line 3: exclusive bound
      "colour = \"red\"\n"     // line 4: unknown key
      "[preparation]\n"
      "grains = \"many\"\n"  // line 6: wrong type
      "[nonsense]\n"
      "x = 1\n";  // line 8: unknown section
  try {
    (void)parse_config(text, "bad.toml");
    FAIL() << "no error";
  } catch (const InputErrors& e) {
    const auto& m = e.messages();
    ASSERT_EQ(m.size(), 5U) << e.what();
    const std::string all = e.what();
    EXPECT_NE(all.find("bad.toml:2: key 'material.diameter' expects a number > 0.0 [m], got -1"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("bad.toml:3: key 'material.poisson_ratio' expects a number in (-1.0, 0.5)"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("bad.toml:4: unknown key 'material.colour'"), std::string::npos) << all;
    EXPECT_NE(all.find("bad.toml:6: key 'preparation.grains' expects an integer"), std::string::npos) << all;
    EXPECT_NE(all.find("unknown key 'nonsense'"), std::string::npos) << all;
  }
}

TEST(Config, SyntaxErrorNamesTheLine) {
  try {
    (void)parse_config("[material]\ndiameter = = 3\n", "syntax.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("syntax.toml:2"), std::string::npos) << e.what();
  }
}

TEST(Config, UnstableTimeStepFactorIsRejected) {
  EXPECT_THROW((void)parse_config("[integration]\ndt_factor = 0.8\n", "x.toml"), InputError);
  EXPECT_THROW((void)parse_config("[contact]\nfriction = -0.1\n", "x.toml"), InputError);
  EXPECT_THROW((void)parse_config("[contact]\nlever_arm = \"middle\"\n", "x.toml"), InputError);
}

TEST(Domain, MeanOverlapIsHertzsAtTheDensePackingsMeanForce) {
  // config/domain.hpp: F = pi a^2 sigma / (z Phi) with z = 6, Phi = 0.64, and
  // Hertz's F = (4/3) E* sqrt(R*) h^(3/2), E* = E~ / 2, R* = a / 4 (MODEL.md
  // s.2), inverted here by hand: to rounding.
  const Config c;
  const Material& m = c.material;
  const double a = m.diameter, sigma = 1e7;
  const double f = std::numbers::pi * a * a * sigma / (6.0 * 0.64);
  const double e_star = 0.5 * m.plane_strain_modulus();
  const double h = std::pow(3.0 * f / (4.0 * e_star * std::sqrt(0.25 * a)), 2.0 / 3.0);
  EXPECT_NEAR(dense_mean_overlap(m, sigma), h / a, 1e-12);
  // The domain's bound is where that overlap is the configured one, and the
  // paper's path (to 100 MPa) lies inside it for glass; a stress above it is
  // refused with its key, one below it is not.
  const double limit = max_model_stress(m, c.validation.max_mean_overlap);
  EXPECT_NEAR(dense_mean_overlap(m, limit), c.validation.max_mean_overlap, 1e-12);
  EXPECT_GT(limit, 1e8);
  EXPECT_TRUE(stress_domain_error(c, 1e8, "x").empty());
  const std::string e = stress_domain_error(c, 2.0 * limit, "preparation.pressure");
  EXPECT_EQ(e.rfind("preparation.pressure: ", 0), 0u) << e;
}

}  // namespace packwave_test_config
