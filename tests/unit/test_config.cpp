// The declared configuration schema: defaults, round trip, and bad input.
#include <gtest/gtest.h>

#include "config/config.hpp"
#include "core/errors.hpp"

using namespace packwave;

TEST(Config, DefaultDocumentParsesToTheDefaults) {
  const Config c = parse_config(default_config_toml(), "defaults.toml");
  EXPECT_EQ(config_toml(c), config_toml(Config{}));
  EXPECT_DOUBLE_EQ(c.material.young_modulus, 70e9);
  EXPECT_DOUBLE_EQ(c.contact.damping_ratio, 0.98);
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
