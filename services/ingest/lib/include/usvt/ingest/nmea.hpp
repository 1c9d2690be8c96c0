#pragma once
// NMEA 0183 GPS sentences: GGA, RMC and VTG from any talker (GP, GN, GL, GA, ...), parsed from lines or from
// a byte stream, combined per epoch into GpsFix values, and generated (for the sensor sender and tests).
//
// A sentence is "$<talker><type>,<fields>*<checksum>" with the checksum the XOR of the bytes between '$' and
// '*' as two hex digits. Lines must carry a correct checksum. Empty fields ("") are allowed everywhere and
// mean "not known"; a field that is present but not a number is a malformed sentence.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::ingest::nmea {

// Global Positioning System fix data.
struct Gga {
  std::optional<std::int64_t> time_of_day_ns;  // UTC time of day
  std::optional<double> latitude_deg;          // north positive
  std::optional<double> longitude_deg;         // east positive
  int fix_quality = 0;                         // 0: no fix
  std::optional<int> satellites;
  std::optional<double> hdop;
  std::optional<double> altitude_m;  // above mean sea level
};

// Recommended minimum data.
struct Rmc {
  std::optional<std::int64_t> time_of_day_ns;
  bool active = false;  // status 'A' (valid), 'V' void
  std::optional<double> latitude_deg;
  std::optional<double> longitude_deg;
  std::optional<double> speed_kn;
  std::optional<double> course_true_deg;
  std::optional<std::int64_t> date_days;  // days since 1970-01-01 from ddmmyy (yy < 80: 20yy)
};

// Course over ground and ground speed.
struct Vtg {
  std::optional<double> course_true_deg;
  std::optional<double> course_magnetic_deg;
  std::optional<double> speed_kn;
  std::optional<double> speed_kph;
};

using Sentence = std::variant<Gga, Rmc, Vtg>;

enum class SentenceError {
  kNoDollar,     // line does not start with '$'
  kBadChecksum,  // checksum missing, not hex, or not matching
  kUnsupported,  // a valid sentence of another type (GSV, GSA, ...)
  kMalformed,    // too few fields or a field that is not a number
};
const char* to_string(SentenceError error);

struct ParseResult {
  std::optional<Sentence> sentence;
  std::optional<SentenceError> error;  // set when sentence is empty
  std::string detail;                  // what was wrong, for the log
};

// Parses one line (trailing CR/LF tolerated).
ParseResult parse_sentence(std::string_view line);

struct NmeaCounters {
  std::uint64_t lines = 0;
  std::uint64_t sentences = 0;  // GGA/RMC/VTG accepted
  std::uint64_t bad_checksum = 0;
  std::uint64_t malformed = 0;  // includes lines without '$'
  std::uint64_t unsupported = 0;
  std::uint64_t overlong = 0;  // lines longer than NmeaStream::kMaxLineBytes, discarded
  std::uint64_t fixes = 0;
  std::uint64_t incomplete_epochs = 0;  // epochs that ended without a position
};

// Splits a byte stream (serial port, UDP payloads) into lines and parses them. Bad lines are counted and
// logged (rate limited by the caller's logger level), never fatal.
class NmeaStream {
 public:
  static constexpr std::size_t kMaxLineBytes = 256;  // the standard says 82; be lenient with long talkers

  // Calls `on_sentence` for every accepted sentence. `source` names the stream in log messages.
  void feed(std::string_view bytes, const std::function<void(const Sentence&)>& on_sentence);
  [[nodiscard]] const NmeaCounters& counters() const { return counters_; }
  NmeaCounters& counters() { return counters_; }
  void set_source(std::string source) { source_ = std::move(source); }

 private:
  void finish_line(const std::function<void(const Sentence&)>& on_sentence);

  std::string source_ = "nmea";
  std::string line_;
  bool discarding_ = false;
  NmeaCounters counters_;
};

enum SentenceKind : unsigned { kGga = 1U, kRmc = 2U, kVtg = 4U };

struct AssemblerOptions {
  // Sentence kinds a receiver sends per epoch; when all have arrived the fix is emitted at once, otherwise
  // when the next epoch (a different UTC time) starts, or on flush().
  unsigned expected_kinds = kGga | kRmc | kVtg;
};

// A GPS fix with the receiver's time when the sentences carried one.
struct TimedFix {
  GpsFix fix;                                  // fix.stamp_ns left 0: the caller stamps it (SensorStamper)
  std::optional<std::int64_t> sensor_time_ns;  // UTC from the sentences [ns since the epoch]
};

// Combines GGA/RMC/VTG of one epoch. The date comes from RMC; without one, from the receive time (the UTC day
// that puts the time of day closest to it, so fixes just before midnight get yesterday's date).
class FixAssembler {
 public:
  explicit FixAssembler(AssemblerOptions options = {}) : options_(options) {}

  // Zero, one or (rarely) two finished fixes.
  std::vector<TimedFix> add(const Sentence& sentence, std::int64_t receive_ns, NmeaCounters& counters);
  // Finishes the epoch in progress.
  std::optional<TimedFix> flush(NmeaCounters& counters);

 private:
  struct Epoch {
    std::optional<std::int64_t> time_of_day_ns;
    std::int64_t receive_ns = 0;
    unsigned seen = 0;
    Gga gga;
    Rmc rmc;
    Vtg vtg;
  };
  std::optional<TimedFix> finish(NmeaCounters& counters);

  AssemblerOptions options_;
  std::optional<Epoch> epoch_;
};

// Generation. Each returns one sentence with checksum and CRLF. Latitude/longitude to 1e-7 minutes, time to
// the millisecond (rounded), speeds and courses to 0.001. fix.valid = false writes GGA quality 0 / RMC status
// 'V'.
std::string format_gga(const GpsFix& fix, const std::string& talker = "GP");
std::string format_rmc(const GpsFix& fix, const std::string& talker = "GP");
std::string format_vtg(const GpsFix& fix, const std::string& talker = "GP");
// GGA, RMC and VTG of one fix, concatenated.
std::string format_fix(const GpsFix& fix, const std::string& talker = "GP");
// "*HH" checksum of the text between '$' and '*' (exposed for tests).
std::uint8_t checksum(std::string_view body);

}  // namespace usvt::ingest::nmea
