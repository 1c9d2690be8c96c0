// libFuzzer target: arbitrary bytes as an MCAP file. The reader must never crash, must report damage as
// issues instead of failing, and recover must write a file that reads back cleanly with as many messages.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_common.hpp"
#include "usvt/mcap/reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string input = "/tmp/usvt_fuzz_mcap_" + std::to_string(::getpid()) + ".mcap";
  static const std::string output = "/tmp/usvt_fuzz_mcap_" + std::to_string(::getpid()) + "_out.mcap";
  std::FILE* f = std::fopen(input.c_str(), "wb");
  if (f == nullptr) return 0;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);

  auto reader = usvt::mcap::Reader::open(input);
  if (!reader) return 0;  // no magic: rejected with a message
  const auto count = [](const usvt::mcap::Channel&, const usvt::mcap::Message&) { return true; };
  usvt::mcap::ReadReport sequential;
  USVT_FUZZ_CHECK(reader->read_sequential({}, count, sequential).is_ok());
  if (reader->has_summary()) {
    usvt::mcap::ReadReport indexed;
    USVT_FUZZ_CHECK(reader->read_indexed({}, count, indexed).is_ok());
  }
  const auto recovered = usvt::mcap::recover(input, output);
  USVT_FUZZ_CHECK(recovered.has_value());
  auto again = usvt::mcap::Reader::open(output);
  USVT_FUZZ_CHECK(again.has_value() && again->has_summary());
  usvt::mcap::ReadReport clean;
  std::uint64_t messages = 0;
  USVT_FUZZ_CHECK(again
                      ->read_indexed(
                          {},
                          [&](const usvt::mcap::Channel&, const usvt::mcap::Message&) {
                            ++messages;
                            return true;
                          },
                          clean)
                      .is_ok());
  USVT_FUZZ_CHECK(clean.issues.empty());
  USVT_FUZZ_CHECK(messages == recovered->messages);
  return 0;
}
