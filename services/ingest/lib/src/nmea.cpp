#include "usvt/ingest/nmea.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "usvt/common/log.hpp"

namespace usvt::ingest::nmea {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kNsPerDay = 86'400 * kNsPerS;
constexpr double kKphPerKn = 1.852;

// Field text -> value: empty = absent (ok, no value); otherwise must be a whole number.
struct Field {
  bool ok = true;
  std::optional<double> value;
};

Field parse_number(std::string_view text) {
  Field field;
  if (text.empty()) return field;
  char buffer[64];
  if (text.size() >= sizeof(buffer)) {
    field.ok = false;
    return field;
  }
  text.copy(buffer, text.size());
  buffer[text.size()] = '\0';
  char* end = nullptr;
  const double value = std::strtod(buffer, &end);
  if (end != buffer + text.size() || !std::isfinite(value)) {
    field.ok = false;
    return field;
  }
  field.value = value;
  return field;
}

std::vector<std::string_view> split_fields(std::string_view body) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = body.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(body.substr(start));
      return fields;
    }
    fields.push_back(body.substr(start, comma - start));
    start = comma + 1;
  }
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool all_digits(std::string_view text) {
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
  }
  return !text.empty();
}

int digits_value(std::string_view text) {
  int value = 0;
  for (const char c : text)
    value = value * 10 + (c - '0');
  return value;
}

// "hhmmss[.fff...]" -> ns of the day, exactly. ok=false on a malformed field.
bool parse_time_of_day(std::string_view text, std::optional<std::int64_t>& out) {
  out.reset();
  if (text.empty()) return true;
  if (text.size() < 6 || !all_digits(text.substr(0, 6))) return false;
  const int hours = digits_value(text.substr(0, 2));
  const int minutes = digits_value(text.substr(2, 2));
  const int seconds = digits_value(text.substr(4, 2));
  if (hours > 23 || minutes > 59 || seconds > 60) return false;
  std::int64_t fraction_ns = 0;
  if (text.size() > 6) {
    if (text[6] != '.') return false;
    const std::string_view fraction = text.substr(7);
    if (!fraction.empty() && !all_digits(fraction)) return false;
    std::int64_t scale = kNsPerS;
    for (std::size_t i = 0; i < fraction.size() && i < 9; ++i) {
      scale /= 10;
      fraction_ns += (fraction[i] - '0') * scale;
    }
  }
  out = ((hours * 60LL + minutes) * 60LL + seconds) * kNsPerS + fraction_ns;
  return true;
}

// Days since 1970-01-01 of a proleptic Gregorian date (civil-from-days inverse, era based).
std::int64_t days_from_civil(std::int64_t year, unsigned month, unsigned day) {
  year -= month <= 2 ? 1 : 0;
  const std::int64_t era = (year >= 0 ? year : year - 399) / 400;
  const auto year_of_era = static_cast<unsigned>(year - era * 400);
  const unsigned day_of_year = (153 * (month > 2 ? month - 3 : month + 9) + 2) / 5 + day - 1;
  const unsigned day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + static_cast<std::int64_t>(day_of_era) - 719468;
}

struct CivilDate {
  std::int64_t year;
  unsigned month;
  unsigned day;
};

CivilDate civil_from_days(std::int64_t days) {
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const auto day_of_era = static_cast<unsigned>(days - era * 146097);
  const unsigned year_of_era =
      (day_of_era - day_of_era / 1460 + day_of_era / 36524 - day_of_era / 146096) / 365;
  const unsigned day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
  const unsigned mp = (5 * day_of_year + 2) / 153;
  const unsigned day = day_of_year - (153 * mp + 2) / 5 + 1;
  const unsigned month = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t year = static_cast<std::int64_t>(year_of_era) + era * 400 + (month <= 2 ? 1 : 0);
  return {year, month, day};
}

// "ddmm.mmmm" + hemisphere -> signed degrees. `degree_digits` is 2 for latitude, 3 for longitude.
bool parse_coordinate(std::string_view value, std::string_view hemisphere, int degree_digits, char positive,
                      char negative, std::optional<double>& out) {
  out.reset();
  if (value.empty() && hemisphere.empty()) return true;
  if (value.empty() || hemisphere.size() != 1) return false;
  const auto dot = value.find('.');
  const std::size_t integer_digits = dot == std::string_view::npos ? value.size() : dot;
  if (integer_digits != static_cast<std::size_t>(degree_digits) + 2) return false;
  const Field degrees = parse_number(value.substr(0, static_cast<std::size_t>(degree_digits)));
  const Field minutes = parse_number(value.substr(static_cast<std::size_t>(degree_digits)));
  if (!degrees.ok || !minutes.ok || !degrees.value || !minutes.value || *minutes.value >= 60.0) return false;
  double result = *degrees.value + *minutes.value / 60.0;
  if (hemisphere[0] == negative) {
    result = -result;
  } else if (hemisphere[0] != positive) {
    return false;
  }
  out = result;
  return true;
}

bool number_field(std::string_view text, std::optional<double>& out) {
  const Field field = parse_number(text);
  out = field.value;
  return field.ok;
}

ParseResult fail(SentenceError error, std::string detail) {
  ParseResult result;
  result.error = error;
  result.detail = std::move(detail);
  return result;
}

ParseResult parse_gga(const std::vector<std::string_view>& f) {
  if (f.size() < 10) return fail(SentenceError::kMalformed, "GGA needs at least 10 fields");
  Gga gga;
  std::optional<double> quality;
  std::optional<double> satellites;
  if (!parse_time_of_day(f[1], gga.time_of_day_ns)) return fail(SentenceError::kMalformed, "GGA time");
  if (!parse_coordinate(f[2], f[3], 2, 'N', 'S', gga.latitude_deg)) {
    return fail(SentenceError::kMalformed, "GGA latitude");
  }
  if (!parse_coordinate(f[4], f[5], 3, 'E', 'W', gga.longitude_deg)) {
    return fail(SentenceError::kMalformed, "GGA longitude");
  }
  if (!number_field(f[6], quality)) return fail(SentenceError::kMalformed, "GGA fix quality");
  if (!number_field(f[7], satellites)) return fail(SentenceError::kMalformed, "GGA satellites");
  if (!number_field(f[8], gga.hdop)) return fail(SentenceError::kMalformed, "GGA HDOP");
  if (!number_field(f[9], gga.altitude_m)) return fail(SentenceError::kMalformed, "GGA altitude");
  // Small counts: a value that is not a whole number in range is no count (and would not fit an int).
  const auto whole_in = [](const std::optional<double>& v, double max) {
    return !v || (*v >= 0.0 && *v <= max && std::floor(*v) == *v);
  };
  if (!whole_in(quality, 9.0)) return fail(SentenceError::kMalformed, "GGA fix quality");
  if (!whole_in(satellites, 999.0)) return fail(SentenceError::kMalformed, "GGA satellites");
  gga.fix_quality = quality ? static_cast<int>(*quality) : 0;
  if (satellites) gga.satellites = static_cast<int>(*satellites);
  ParseResult result;
  result.sentence = gga;
  return result;
}

ParseResult parse_rmc(const std::vector<std::string_view>& f) {
  if (f.size() < 10) return fail(SentenceError::kMalformed, "RMC needs at least 10 fields");
  Rmc rmc;
  if (!parse_time_of_day(f[1], rmc.time_of_day_ns)) return fail(SentenceError::kMalformed, "RMC time");
  if (f[2] != "A" && f[2] != "V" && !f[2].empty()) return fail(SentenceError::kMalformed, "RMC status");
  rmc.active = f[2] == "A";
  if (!parse_coordinate(f[3], f[4], 2, 'N', 'S', rmc.latitude_deg)) {
    return fail(SentenceError::kMalformed, "RMC latitude");
  }
  if (!parse_coordinate(f[5], f[6], 3, 'E', 'W', rmc.longitude_deg)) {
    return fail(SentenceError::kMalformed, "RMC longitude");
  }
  if (!number_field(f[7], rmc.speed_kn)) return fail(SentenceError::kMalformed, "RMC speed");
  if (!number_field(f[8], rmc.course_true_deg)) return fail(SentenceError::kMalformed, "RMC course");
  if (!f[9].empty()) {
    if (f[9].size() != 6 || !all_digits(f[9])) return fail(SentenceError::kMalformed, "RMC date");
    const int day = digits_value(f[9].substr(0, 2));
    const int month = digits_value(f[9].substr(2, 2));
    const int yy = digits_value(f[9].substr(4, 2));
    if (day < 1 || day > 31 || month < 1 || month > 12) return fail(SentenceError::kMalformed, "RMC date");
    const int year = yy < 80 ? 2000 + yy : 1900 + yy;
    rmc.date_days = days_from_civil(year, static_cast<unsigned>(month), static_cast<unsigned>(day));
  }
  ParseResult result;
  result.sentence = rmc;
  return result;
}

ParseResult parse_vtg(const std::vector<std::string_view>& f) {
  // $--VTG,course_true,T,course_mag,M,speed_kn,N,speed_kph,K[,mode]
  if (f.size() < 9) return fail(SentenceError::kMalformed, "VTG needs at least 9 fields");
  Vtg vtg;
  if (!number_field(f[1], vtg.course_true_deg)) return fail(SentenceError::kMalformed, "VTG true course");
  if (!number_field(f[3], vtg.course_magnetic_deg))
    return fail(SentenceError::kMalformed, "VTG magnetic course");
  if (!number_field(f[5], vtg.speed_kn)) return fail(SentenceError::kMalformed, "VTG speed (kn)");
  if (!number_field(f[7], vtg.speed_kph)) return fail(SentenceError::kMalformed, "VTG speed (km/h)");
  ParseResult result;
  result.sentence = vtg;
  return result;
}

std::string with_checksum(const std::string& body) {
  char tail[8];
  std::snprintf(tail, sizeof(tail), "*%02X\r\n", checksum(body));
  return "$" + body + tail;
}

std::string format_time_of_day(std::int64_t stamp_ns) {
  const std::int64_t stamp_ms = (stamp_ns >= 0 ? stamp_ns + 500'000 : stamp_ns - 500'000) / 1'000'000;
  std::int64_t ms_of_day = stamp_ms % (kNsPerDay / 1'000'000);
  if (ms_of_day < 0) ms_of_day += kNsPerDay / 1'000'000;
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "%02d%02d%02d.%03d", static_cast<int>(ms_of_day / 3'600'000),
                static_cast<int>(ms_of_day / 60'000 % 60), static_cast<int>(ms_of_day / 1000 % 60),
                static_cast<int>(ms_of_day % 1000));
  return buffer;
}

std::string format_coordinate(double degrees, int degree_digits, char positive, char negative) {
  constexpr long long kUnitsPerMinute = 10'000'000;  // 1e-7 minute
  const long long total = std::llround(std::fabs(degrees) * 60.0 * static_cast<double>(kUnitsPerMinute));
  const long long whole_degrees = total / (60 * kUnitsPerMinute);
  const long long rest = total % (60 * kUnitsPerMinute);
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%0*lld%02lld.%07lld,%c", degree_digits, whole_degrees,
                rest / kUnitsPerMinute, rest % kUnitsPerMinute, degrees < 0.0 ? negative : positive);
  return buffer;
}

std::string format_decimal(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  return buffer;
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

const char* to_string(SentenceError error) {
  switch (error) {
    case SentenceError::kNoDollar:
      return "no '$'";
    case SentenceError::kBadChecksum:
      return "bad checksum";
    case SentenceError::kUnsupported:
      return "unsupported sentence";
    case SentenceError::kMalformed:
      return "malformed sentence";
  }
  return "?";
}

std::uint8_t checksum(std::string_view body) {
  std::uint8_t sum = 0;
  for (const char c : body)
    sum = static_cast<std::uint8_t>(sum ^ static_cast<std::uint8_t>(c));
  return sum;
}

ParseResult parse_sentence(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' '))
    line.remove_suffix(1);
  if (line.empty() || line.front() != '$')
    return fail(SentenceError::kNoDollar, "line does not start with '$'");
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos || star + 3 != line.size()) {
    return fail(SentenceError::kBadChecksum, "missing checksum");
  }
  const int high = hex_value(line[star + 1]);
  const int low = hex_value(line[star + 2]);
  const std::string_view body = line.substr(1, star - 1);
  if (high < 0 || low < 0) return fail(SentenceError::kBadChecksum, "checksum is not hex");
  const std::uint8_t computed = checksum(body);
  if (computed != high * 16 + low) {
    char detail[48];
    std::snprintf(detail, sizeof(detail), "checksum %c%c, computed %02X", line[star + 1], line[star + 2],
                  computed);
    return fail(SentenceError::kBadChecksum, detail);
  }
  const std::vector<std::string_view> fields = split_fields(body);
  const std::string_view address = fields[0];
  if (address.size() != 5) return fail(SentenceError::kMalformed, "address field is not 5 characters");
  const std::string_view type = address.substr(2);
  if (type == "GGA") return parse_gga(fields);
  if (type == "RMC") return parse_rmc(fields);
  if (type == "VTG") return parse_vtg(fields);
  return fail(SentenceError::kUnsupported, std::string(address));
}

void NmeaStream::feed(std::string_view bytes, const std::function<void(const Sentence&)>& on_sentence) {
  for (const char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (discarding_) {
        discarding_ = false;
        line_.clear();
      } else if (!line_.empty()) {
        finish_line(on_sentence);
      }
      continue;
    }
    if (discarding_) continue;
    if (line_.size() >= kMaxLineBytes) {
      ++counters_.lines;
      ++counters_.overlong;
      usvt::log::get().warn("{}: line longer than {} bytes discarded", source_, kMaxLineBytes);
      discarding_ = true;
      line_.clear();
      continue;
    }
    line_.push_back(c);
  }
}

void NmeaStream::finish_line(const std::function<void(const Sentence&)>& on_sentence) {
  ++counters_.lines;
  const ParseResult result = parse_sentence(line_);
  if (result.sentence) {
    ++counters_.sentences;
    on_sentence(*result.sentence);
  } else if (result.error) {
    switch (*result.error) {
      case SentenceError::kBadChecksum:
        ++counters_.bad_checksum;
        break;
      case SentenceError::kUnsupported:
        ++counters_.unsupported;
        break;
      case SentenceError::kNoDollar:
      case SentenceError::kMalformed:
        ++counters_.malformed;
        break;
    }
    if (*result.error != SentenceError::kUnsupported) {
      usvt::log::get().warn("{}: line {}: {} ({}): '{}'", source_, counters_.lines, to_string(*result.error),
                            result.detail, line_);
    }
  }
  line_.clear();
}

std::vector<TimedFix> FixAssembler::add(const Sentence& sentence, std::int64_t receive_ns,
                                        NmeaCounters& counters) {
  std::vector<TimedFix> out;
  std::optional<std::int64_t> time;
  unsigned kind = 0;
  if (const auto* gga = std::get_if<Gga>(&sentence)) {
    time = gga->time_of_day_ns;
    kind = kGga;
  } else if (const auto* rmc = std::get_if<Rmc>(&sentence)) {
    time = rmc->time_of_day_ns;
    kind = kRmc;
  } else {
    kind = kVtg;
  }
  // A new time, or a second sentence of a kind already seen, starts a new epoch.
  if (epoch_ &&
      ((time && epoch_->time_of_day_ns && *time != *epoch_->time_of_day_ns) || (epoch_->seen & kind))) {
    if (auto fix = finish(counters)) out.push_back(*fix);
  }
  if (!epoch_) {
    epoch_ = Epoch{};
    epoch_->receive_ns = receive_ns;
  }
  if (time) epoch_->time_of_day_ns = time;
  epoch_->seen |= kind;
  if (const auto* gga = std::get_if<Gga>(&sentence)) {
    epoch_->gga = *gga;
  } else if (const auto* rmc = std::get_if<Rmc>(&sentence)) {
    epoch_->rmc = *rmc;
  } else {
    epoch_->vtg = std::get<Vtg>(sentence);
  }
  if ((epoch_->seen & options_.expected_kinds) == options_.expected_kinds) {
    if (auto fix = finish(counters)) out.push_back(*fix);
  }
  return out;
}

std::optional<TimedFix> FixAssembler::flush(NmeaCounters& counters) {
  return finish(counters);
}

std::optional<TimedFix> FixAssembler::finish(NmeaCounters& counters) {
  if (!epoch_) return std::nullopt;
  const Epoch epoch = *epoch_;
  epoch_.reset();
  const bool has_gga = (epoch.seen & kGga) != 0U;
  const bool has_rmc = (epoch.seen & kRmc) != 0U;
  std::optional<double> latitude = has_gga ? epoch.gga.latitude_deg : std::nullopt;
  std::optional<double> longitude = has_gga ? epoch.gga.longitude_deg : std::nullopt;
  if ((!latitude || !longitude) && has_rmc) {
    latitude = epoch.rmc.latitude_deg;
    longitude = epoch.rmc.longitude_deg;
  }
  if (!latitude || !longitude) {
    ++counters.incomplete_epochs;
    return std::nullopt;
  }
  TimedFix timed;
  GpsFix& fix = timed.fix;
  fix.latitude_deg = *latitude;
  fix.longitude_deg = *longitude;
  fix.altitude_m = has_gga ? epoch.gga.altitude_m.value_or(0.0) : 0.0;
  fix.satellites = has_gga ? epoch.gga.satellites.value_or(0) : 0;
  fix.valid = (!has_gga || epoch.gga.fix_quality > 0) && (!has_rmc || epoch.rmc.active);
  const bool has_vtg = (epoch.seen & kVtg) != 0U;
  if (has_vtg && epoch.vtg.course_true_deg) {
    fix.true_heading_deg = *epoch.vtg.course_true_deg;
  } else if (has_rmc && epoch.rmc.course_true_deg) {
    fix.true_heading_deg = *epoch.rmc.course_true_deg;
  }
  if (has_vtg && epoch.vtg.course_magnetic_deg) fix.magnetic_heading_deg = *epoch.vtg.course_magnetic_deg;
  if (has_vtg && epoch.vtg.speed_kph) {
    fix.ground_speed_mps = *epoch.vtg.speed_kph / 3.6;
  } else if (has_vtg && epoch.vtg.speed_kn) {
    fix.ground_speed_mps = *epoch.vtg.speed_kn * kKphPerKn / 3.6;
  } else if (has_rmc && epoch.rmc.speed_kn) {
    fix.ground_speed_mps = *epoch.rmc.speed_kn * kKphPerKn / 3.6;
  }
  if (epoch.time_of_day_ns) {
    std::optional<std::int64_t> days = has_rmc ? epoch.rmc.date_days : std::nullopt;
    if (!days) {
      // The receive day, or its neighbour when that puts the fix closer to the receive time (midnight).
      const std::int64_t receive_day = floor_div(epoch.receive_ns, kNsPerDay);
      std::int64_t best = receive_day;
      std::int64_t best_gap = -1;
      for (std::int64_t candidate = receive_day - 1; candidate <= receive_day + 1; ++candidate) {
        const std::int64_t gap = std::llabs(candidate * kNsPerDay + *epoch.time_of_day_ns - epoch.receive_ns);
        if (best_gap < 0 || gap < best_gap) {
          best_gap = gap;
          best = candidate;
        }
      }
      days = best;
    }
    timed.sensor_time_ns = *days * kNsPerDay + *epoch.time_of_day_ns;
  }
  ++counters.fixes;
  return timed;
}

std::string format_gga(const GpsFix& fix, const std::string& talker) {
  char tail[96];
  std::snprintf(tail, sizeof(tail), ",%d,%02d,1.0,%.3f,M,0.0,M,,", fix.valid ? 1 : 0,
                fix.satellites < 0 ? 0 : fix.satellites, fix.altitude_m);
  return with_checksum(talker + "GGA," + format_time_of_day(fix.stamp_ns) + "," +
                       format_coordinate(fix.latitude_deg, 2, 'N', 'S') + "," +
                       format_coordinate(fix.longitude_deg, 3, 'E', 'W') + tail);
}

std::string format_rmc(const GpsFix& fix, const std::string& talker) {
  const std::int64_t stamp_ms =
      (fix.stamp_ns >= 0 ? fix.stamp_ns + 500'000 : fix.stamp_ns - 500'000) / 1'000'000;
  const CivilDate date = civil_from_days(floor_div(stamp_ms, kNsPerDay / 1'000'000));
  char date_text[16];
  std::snprintf(date_text, sizeof(date_text), "%02u%02u%02d", date.day, date.month,
                static_cast<int>(((date.year % 100) + 100) % 100));
  const double speed_kn = fix.ground_speed_mps * 3.6 / kKphPerKn;
  return with_checksum(talker + "RMC," + format_time_of_day(fix.stamp_ns) + (fix.valid ? ",A," : ",V,") +
                       format_coordinate(fix.latitude_deg, 2, 'N', 'S') + "," +
                       format_coordinate(fix.longitude_deg, 3, 'E', 'W') + "," + format_decimal(speed_kn) +
                       "," + format_decimal(fix.true_heading_deg) + "," + date_text + ",,," +
                       (fix.valid ? "A" : "N"));
}

std::string format_vtg(const GpsFix& fix, const std::string& talker) {
  const double speed_kph = fix.ground_speed_mps * 3.6;
  return with_checksum(talker + "VTG," + format_decimal(fix.true_heading_deg) + ",T," +
                       format_decimal(fix.magnetic_heading_deg) + ",M," +
                       format_decimal(speed_kph / kKphPerKn) + ",N," + format_decimal(speed_kph) + ",K," +
                       (fix.valid ? "A" : "N"));
}

std::string format_fix(const GpsFix& fix, const std::string& talker) {
  return format_gga(fix, talker) + format_rmc(fix, talker) + format_vtg(fix, talker);
}

}  // namespace usvt::ingest::nmea
