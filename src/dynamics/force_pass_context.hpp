// The constants of one force pass, shared by its ranges (force_pass.hpp):
// what the pass's parallel region (force_pass_region.cpp) hands the range
// passes (force_pass.cpp, force_partition.cpp).
#pragma once

#include "dynamics/force_pass.hpp"
#include "dynamics/pair_inputs.hpp"

namespace packwave {

struct ForcePass::Context {
  const ForcePassInput& in;
  Grains& grains;
  ContactTable& table;
  bool diagonal;
  pass_detail::Branches branch;
};

}  // namespace packwave
