// libFuzzer target: the state-file reader (io/state_file.hpp). The input is
// taken as a payload and wrapped in a valid header and checksum, so that the
// fuzzer explores the payload parser and the validation rather than the
// checksum test; with a first byte of 0 the rest is decoded raw instead, with
// a first byte of 1, 2 or 3 the rest is wrapped as a file of that older version
// (still read), any other input is wrapped as the current version (4, its
// keyed section first). Any input must either decode or throw InputError.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/errors.hpp"
#include "io/state_file.hpp"

namespace {

void put_u32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void put_u64(std::string& s, std::uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes;
  if (size > 0 && data[0] == 0) {
    bytes.assign(reinterpret_cast<const char*>(data) + 1, size - 1);
  } else {
    const bool older = size > 0 && (data[0] >= 1 && data[0] <= 3);
    const std::string payload(reinterpret_cast<const char*>(data) + (older ? 1 : 0), size - (older ? 1 : 0));
    bytes = "PKWSTATE";
    put_u32(bytes, older ? data[0] : 4);
    put_u64(bytes, payload.size());
    bytes += payload;
    put_u64(bytes, packwave::fnv1a64(payload));
  }
  try {
    (void)packwave::decode_state(bytes, "fuzz.pwstate");
  } catch (const packwave::InputError&) {
  }
  return 0;
}
