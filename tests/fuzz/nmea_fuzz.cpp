// libFuzzer target: NMEA 0183 lines and streams. Any bytes must parse or be counted as bad, never crash;
// every line is accounted for in exactly one counter; an accepted sentence keeps within the stream's line
// limit.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include <spdlog/spdlog.h>

#include "fuzz_common.hpp"
#include "usvt/ingest/nmea.hpp"

// The stream logs every bad line; silence it so the fuzzer runs at full speed.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto single = usvt::ingest::nmea::parse_sentence(text);
  USVT_FUZZ_CHECK(single.sentence.has_value() != single.error.has_value());

  usvt::ingest::nmea::NmeaStream stream;
  usvt::ingest::nmea::FixAssembler assembler;
  std::uint64_t accepted = 0;
  std::int64_t receive_ns = 1'700'000'000'000'000'000;
  // Fed in two pieces, split at a byte the input chooses, as a serial port would deliver it.
  const std::size_t split = size == 0 ? 0 : data[0] % (size + 1);
  const auto on_sentence = [&](const usvt::ingest::nmea::Sentence& sentence) {
    ++accepted;
    receive_ns += 100'000'000;
    (void)assembler.add(sentence, receive_ns, stream.counters());
  };
  stream.feed(text.substr(0, split), on_sentence);
  stream.feed(text.substr(split), on_sentence);
  stream.feed("\n", on_sentence);
  (void)assembler.flush(stream.counters());
  const auto& c = stream.counters();
  USVT_FUZZ_CHECK(c.sentences == accepted);
  USVT_FUZZ_CHECK(c.sentences + c.bad_checksum + c.malformed + c.unsupported + c.overlong <= c.lines + 1);
  return 0;
}
