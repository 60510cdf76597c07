// One libFuzzer target; DDMR_FUZZ_ENTRY names the entry point of fuzz_entries.hpp it drives.
#include <cstddef>
#include <cstdint>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ddmr::fuzz::DDMR_FUZZ_ENTRY(data, size);
  return 0;
}
