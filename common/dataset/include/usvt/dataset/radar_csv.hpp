#pragma once
// Radar CSV, one file per camera frame (radar/<seq>/NNNNNN.csv), one point per row, columns found by header
// name:
//   timestamp, range, doppler, azimuth, elevation, power, x, y, z, comp_height, comp_velocity, u, v, label,
//   instance
// Header names are matched case-insensitively after trimming and dropping a unit suffix ("range (m)" ->
// range). Aliases: rcs -> power. A leading unnamed column (empty name or pandas' "Unnamed: 0") is an index
// and ignored, as are unknown columns (one warning per file). Required: range, doppler, azimuth, elevation,
// power, x, y, z. Optional: timestamp, comp_height, comp_velocity, u, v, label, instance; a point gets the
// RadarPointFlag bit of an optional value only when its column exists and the field is a finite number (empty
// or NaN = absent).
//
// Timestamps: seconds with a fraction ("1669876543.123456789", read exactly to the ns) or an integer whose
// magnitude decides the unit (< 1e10 s, < 1e13 ms, < 1e16 us, else ns). The scan stamp is the first row's.
//
// Bad rows (wrong field count, non-numeric or non-finite required value, bad timestamp) are skipped and
// reported; a label that is no class in the numbering is dropped with a warning (point kept, label -1). Fatal
// (Expected error): missing file (kNotFound), empty file or missing required column (kParseError, "file:1:
// ...").

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "usvt/common/status.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/dataset/parse_report.hpp"
#include "usvt/types/sensor.hpp"

namespace usvt::dataset {

struct RadarCsvReadOptions {
  ClassNumbering label_numbering = ClassNumbering::kAuto;  // kAuto: detect from the labels of this file
};

struct RadarCsvWriteOptions {
  ClassNumbering label_numbering = ClassNumbering::kOneBased;  // must not be kAuto
  bool write_index_column = false;  // leading unnamed index column, like pandas' to_csv
  bool power_as_rcs = false;        // name the power column "rcs" (older files)
  // Optional columns are written when at least one point has the value (points without it get an empty
  // field).
};

// The double-precision option: the numeric columns as the file's text gives them in double (RadarPoint keeps
// float), one entry per accepted point in scan.points order. A value is NaN where its column is absent or the
// field empty. Consumers that must see exactly what another tool reading the same file in float64 sees
// (usvt-cluster's offline mode against scikit-learn) take these instead of the points' floats.
struct RadarCsvDoubles {
  std::vector<double> range, doppler, azimuth, elevation, power, x, y, z, comp_height, comp_velocity;
  // Canonical names of the columns the header has, in file order ("doppler" for a column headed
  // "velocity"); unknown and index columns are not listed.
  std::vector<std::string> columns;
  [[nodiscard]] bool has_column(std::string_view canonical_name) const;
};

// `source` names the text in messages; scan.frame is taken from a "NNNNNN.csv" file name in `source` (0 if
// none). `doubles`, when given, is cleared and filled as described above.
Expected<RadarScan> parse_radar_csv(std::string_view text, const std::string& source,
                                    const RadarCsvReadOptions& options = {}, ParseReport* report = nullptr,
                                    RadarCsvDoubles* doubles = nullptr);
Expected<RadarScan> read_radar_csv(const std::string& path, const RadarCsvReadOptions& options = {},
                                   ParseReport* report = nullptr, RadarCsvDoubles* doubles = nullptr);

// Every row carries scan.stamp_ns as the timestamp (seconds with 9 decimals).
std::string format_radar_csv(const RadarScan& scan, const RadarCsvWriteOptions& options = {});
Status write_radar_csv(const std::string& path, const RadarScan& scan,
                       const RadarCsvWriteOptions& options = {});

// Shared timestamp rule above, exposed for the other CSV readers; ok = false if `field` is not a timestamp
// (or is beyond +-9e9 s).
struct TimestampParse {
  bool ok = false;
  std::int64_t ns = 0;
};
TimestampParse parse_timestamp_ns(std::string_view field);
// "<seconds>.<9 digits>", e.g. 1669876543.000000001.
std::string format_timestamp_s(std::int64_t ns);

}  // namespace usvt::dataset
