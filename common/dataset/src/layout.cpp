#include "usvt/dataset/layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "text_util.hpp"
#include "usvt/dataset/calibration_io.hpp"

namespace usvt::dataset {

namespace fs = std::filesystem;

const char* to_string(Split split) {
  return split == Split::kTrain ? "train" : "test";
}

std::string frame_file_stem(std::uint32_t frame) {
  std::array<char, 16> buffer{};
  const int n = std::snprintf(buffer.data(), buffer.size(), "%06u", frame);
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

SequencePaths SequencePaths::make(const std::string& root, Split split, const std::string& name) {
  SequencePaths p;
  p.root = root;
  p.split = split;
  p.name = name;
  const std::string base = root.empty() || root.back() == '/' ? root : root + "/";
  p.sequence_dir = base + "images/" + to_string(split) + "/" + name;
  p.seqinfo = p.sequence_dir + "/seqinfo.ini";
  p.image_dir = p.sequence_dir + "/img1";
  p.timestamps = p.image_dir + "/timestamps.csv";
  p.gt = p.sequence_dir + "/gt/gt.txt";
  p.det = p.sequence_dir + "/det/det.txt";
  p.radar_dir = base + "radar/" + name;
  p.gps = base + "gps/" + name + ".csv";
  p.imu = base + "imu/" + name + ".csv";
  p.calib_yaml = base + "calib/" + name + ".yaml";
  p.calib_txt_dir = base + "calib/" + name;
  return p;
}

std::string SequencePaths::image(std::uint32_t frame, const std::string& im_ext) const {
  return image_dir + "/" + frame_file_stem(frame) + im_ext;
}

std::string SequencePaths::image_in(const SeqInfo& info, std::uint32_t frame) const {
  return sequence_dir + "/" + info.im_dir + "/" + frame_file_stem(frame) + info.im_ext;
}

std::string SequencePaths::radar(std::uint32_t frame) const {
  return radar_dir + "/" + frame_file_stem(frame) + ".csv";
}

std::string SequencePaths::calib_txt(std::uint32_t frame) const {
  return calib_txt_dir + "/" + frame_file_stem(frame) + ".txt";
}

Status SequencePaths::create_directories() const {
  const std::string base = root.empty() || root.back() == '/' ? root : root + "/";
  for (const std::string& dir : {image_dir, sequence_dir + "/gt", sequence_dir + "/det", radar_dir,
                                 base + "gps", base + "imu", base + "calib"}) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return error(StatusCode::kIoError, "cannot create directory '" + dir + "': " + ec.message());
  }
  return Status::ok();
}

Expected<Dataset> Dataset::open(const std::string& root) {
  std::error_code ec;
  const fs::path images = fs::path(root) / "images";
  if (!fs::is_directory(images, ec)) {
    return error(StatusCode::kNotFound,
                 "no dataset at '" + root + "': '" + images.string() + "' is not a directory");
  }
  Dataset dataset;
  dataset.root_ = root;
  for (const Split split : {Split::kTrain, Split::kTest}) {
    const fs::path split_dir = images / to_string(split);
    if (!fs::is_directory(split_dir, ec)) continue;
    std::vector<std::string> names;
    std::vector<std::string> missing;
    for (fs::directory_iterator it(split_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (!it->is_directory(ec)) continue;
      const fs::path seqinfo = it->path() / "seqinfo.ini";
      if (fs::is_regular_file(seqinfo, ec)) {
        names.push_back(it->path().filename().string());
      } else {
        missing.push_back(seqinfo.string());
      }
    }
    std::sort(names.begin(), names.end());
    std::sort(missing.begin(), missing.end());
    for (const auto& name : names)
      dataset.sequences_.push_back(SequencePaths::make(root, split, name));
    dataset.missing_seqinfo_.insert(dataset.missing_seqinfo_.end(), missing.begin(), missing.end());
  }
  return dataset;
}

std::vector<SequencePaths> Dataset::sequences(Split split) const {
  std::vector<SequencePaths> out;
  for (const auto& s : sequences_) {
    if (s.split == split) out.push_back(s);
  }
  return out;
}

Expected<SequencePaths> Dataset::sequence(const std::string& name) const {
  for (const auto& s : sequences_) {
    if (s.name == name) return s;
  }
  for (const auto& seqinfo : missing_seqinfo_) {
    if (fs::path(seqinfo).parent_path().filename() == name) {
      return error(StatusCode::kNotFound, "sequence '" + name + "': '" + seqinfo +
                                              "' is missing (the folder exists, but a sequence needs "
                                              "its seqinfo.ini)");
    }
  }
  return error(StatusCode::kNotFound, "no sequence '" + name + "' under '" + root_ + "/images/{train,test}'");
}

namespace {

// Frame numbers of "NNNNNN<ext>" files in `dir`, sorted.
std::vector<std::uint32_t> numbered_files(const std::string& dir, const std::string& ext) {
  std::vector<std::uint32_t> frames;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& path = it->path();
    if (path.extension() != ext) continue;
    const std::string stem = path.stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    const std::uint32_t frame = detail::frame_from_file_name(path.filename().string());
    if (frame > 0) frames.push_back(frame);
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

}  // namespace

std::vector<std::uint32_t> radar_frames(const SequencePaths& paths) {
  return numbered_files(paths.radar_dir, ".csv");
}

Expected<Calibration> load_calibration(const SequencePaths& paths, const SeqInfo& info, std::uint32_t frame) {
  std::error_code ec;
  Expected<Calibration> calib = error(StatusCode::kNotFound, "");
  if (fs::is_regular_file(paths.calib_yaml, ec)) {
    calib = read_calibration_yaml(paths.calib_yaml);
  } else if (fs::is_regular_file(paths.calib_txt(frame), ec)) {
    calib = read_calibration_txt(paths.calib_txt(frame));
  } else {
    const auto frames = numbered_files(paths.calib_txt_dir, ".txt");
    if (frames.empty()) {
      return error(StatusCode::kNotFound, "no calibration for sequence '" + paths.name + "': neither '" +
                                              paths.calib_yaml + "' nor '" + paths.calib_txt_dir +
                                              "/NNNNNN.txt' exists");
    }
    calib = read_calibration_txt(paths.calib_txt(frames.front()));
  }
  if (!calib) return calib.status();
  if (calib->image_width_px == 0) calib->image_width_px = info.im_width_px;
  if (calib->image_height_px == 0) calib->image_height_px = info.im_height_px;
  return calib;
}

std::vector<std::int64_t> derived_timestamps(const SeqInfo& info, std::int64_t start_ns) {
  std::vector<std::int64_t> stamps(info.seq_length);
  const double period_ns = 1e9 / info.frame_rate_hz;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    stamps[i] = start_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(i) * period_ns));
  }
  return stamps;
}

Expected<std::vector<std::int64_t>> camera_timestamps(const SequencePaths& paths, const SeqInfo& info,
                                                      std::int64_t start_ns, ParseReport* report) {
  std::error_code ec;
  const std::string path = paths.sequence_dir + "/" + info.im_dir + "/timestamps.csv";
  if (!fs::is_regular_file(path, ec)) return derived_timestamps(info, start_ns);
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  detail::ReportSink sink(report, path);
  std::vector<std::int64_t> stamps(info.seq_length, 0);
  std::vector<bool> known(info.seq_length, false);
  detail::LineCursor cursor(*text);
  std::string_view line;
  std::vector<std::string_view> fields;
  std::size_t good = 0;
  while (cursor.next(line)) {
    if (detail::is_blank_or_comment(line)) continue;
    detail::split_fields(line, ',', fields);
    detail::drop_trailing_empty(fields, 2);
    std::int64_t frame = 0;
    if (fields.size() == 2 && detail::normalize_column_name(fields[0]) == "frame") continue;  // header
    std::int64_t stamp = 0;
    if (fields.size() != 2) {
      sink.bad(cursor.line_number(),
               "expected 2 fields (frame,timestamp_ns), got " + std::to_string(fields.size()));
    } else if (!detail::parse_int64(fields[0], frame) || frame < 1) {
      sink.bad(cursor.line_number(), "frame: '" + std::string(fields[0]) + "' is not a frame number >= 1");
    } else if (!detail::parse_int64(fields[1], stamp)) {
      sink.bad(cursor.line_number(), "timestamp_ns: '" + std::string(fields[1]) + "' is not an integer");
    } else if (frame > static_cast<std::int64_t>(info.seq_length)) {
      sink.bad(cursor.line_number(),
               "frame " + std::to_string(frame) + " beyond seqLength " + std::to_string(info.seq_length));
    } else {
      stamps[static_cast<std::size_t>(frame - 1)] = stamp;
      known[static_cast<std::size_t>(frame - 1)] = true;
      ++good;
    }
  }
  sink.good(good);
  if (good == 0) {
    return error(StatusCode::kParseError, path + ": no valid frame,timestamp_ns rows");
  }
  // Fill frames the file lacks from the nearest earlier known frame (or the first known one) at frameRate.
  const double period_ns = 1e9 / info.frame_rate_hz;
  const std::size_t first_known =
      static_cast<std::size_t>(std::find(known.begin(), known.end(), true) - known.begin());
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (known[i]) continue;
    std::size_t anchor = first_known;
    for (std::size_t j = i; j-- > 0;) {
      if (known[j]) {
        anchor = j;
        break;
      }
    }
    const double frames_apart = static_cast<double>(i) - static_cast<double>(anchor);
    stamps[i] = stamps[anchor] + static_cast<std::int64_t>(std::llround(frames_apart * period_ns));
  }
  return stamps;
}

Status write_camera_timestamps(const std::string& path, const std::vector<std::int64_t>& stamps) {
  std::string out = "frame,timestamp_ns\n";
  out.reserve(out.size() + stamps.size() * 28);
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    detail::append_int(out, static_cast<std::int64_t>(i + 1));
    out += ',';
    detail::append_int(out, stamps[i]);
    out += '\n';
  }
  return detail::write_text_file(path, out);
}

Expected<std::vector<std::uint8_t>> read_file_bytes(const std::string& path) {
  auto text = detail::read_text_file(path);
  if (!text) return text.status();
  return std::vector<std::uint8_t>(text->begin(), text->end());
}

Status write_file_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  return detail::write_text_file(path,
                                 std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Expected<CameraFrame> read_camera_frame(const SequencePaths& paths, const SeqInfo& info, std::uint32_t frame,
                                        std::int64_t stamp_ns) {
  auto bytes = read_file_bytes(paths.image_in(info, frame));
  if (!bytes) return bytes.status();
  CameraFrame out = camera_frame_without_pixels(paths, info, frame, stamp_ns);
  out.data = std::move(*bytes);
  return out;
}

CameraFrame camera_frame_without_pixels(const SequencePaths& paths, const SeqInfo& info, std::uint32_t frame,
                                        std::int64_t stamp_ns) {
  CameraFrame out;
  out.sequence = paths.name;
  out.frame = frame;
  out.stamp_ns = stamp_ns;
  out.encoding = ImageEncoding::kJpeg;
  out.width_px = info.im_width_px;
  out.height_px = info.im_height_px;
  return out;
}

std::vector<std::uint32_t> image_frames(const SequencePaths& paths, const SeqInfo& info) {
  return numbered_files(paths.sequence_dir + "/" + info.im_dir, info.im_ext);
}

}  // namespace usvt::dataset
