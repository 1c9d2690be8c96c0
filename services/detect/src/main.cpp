// usvt-detect: runs the detector library. Today one mode, offline: a directory of images (or a MOT sequence
// directory with seqinfo.ini) in, MOT det rows out. The DDS process (subscribe camera frames, publish
// detections) is a second mode beside run_offline() sharing the same configuration loading.
//
//   usvt-detect --images SEQ_OR_DIR --backend auto|classic|onnx|file [--model M.onnx] [--config detect.yaml]
//               [--det det.txt] [--classes usvt|model] [--dump-tensors DIR] --out det.txt

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds_node.hpp"
#include "usvt/common/cli.hpp"
#include "usvt/common/config.hpp"
#include "usvt/common/log.hpp"
#include "usvt/dataset/classes.hpp"
#include "usvt/dataset/seqinfo.hpp"
#include "usvt/detect/detector.hpp"
#include "usvt/runtime/allocator.hpp"
#include "usvt/runtime/exit_codes.hpp"

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string config_path;        // optional YAML with a `detect:` section
  std::string images;             // image directory or sequence directory
  std::string backend;            // overrides detect.backend
  std::string model;              // overrides detect.onnx.model
  std::string det;                // overrides detect.file.det_path
  std::string classic_debug_dir;  // overrides detect.classic.debug_dir
  std::string classes = "usvt";   // usvt: ship/boat/vessel; model: the model's own class ids and names
  std::string dump_tensors;       // onnx: write each frame's input blob and raw outputs here
  std::string out;
  std::string log_level = "info";
  int class_numbering = 1;  // class column of the output: 1 (1/2/3, README) or 0 (0/1/2)
};

struct ImageItem {
  std::uint32_t frame = 0;
  std::string path;
};

struct ImageSource {
  std::string sequence;
  std::string det_path;  // <seq>/det/det.txt when the input is a sequence
  std::vector<ImageItem> images;
};

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

// Frame number from a numeric file stem ("000042.jpg" -> 42), else 0.
std::uint32_t frame_from_stem(const fs::path& p) {
  const std::string stem = p.stem().string();
  if (stem.empty() || stem.size() > 9 || !std::all_of(stem.begin(), stem.end(), ::isdigit)) return 0;
  return static_cast<std::uint32_t>(std::stoul(stem));
}

usvt::Expected<ImageSource> list_images(const std::string& input) {
  std::error_code ec;
  if (!fs::is_directory(input, ec)) {
    return usvt::Status(usvt::StatusCode::kNotFound, "--images '" + input + "': not a directory");
  }
  ImageSource source;
  fs::path image_dir = input;
  source.sequence = fs::path(input).filename().string();
  if (source.sequence.empty()) source.sequence = fs::path(input).parent_path().filename().string();
  const fs::path seqinfo = fs::path(input) / "seqinfo.ini";
  if (fs::exists(seqinfo, ec)) {
    auto info = usvt::dataset::read_seqinfo(seqinfo.string());
    if (!info) return info.status();
    source.sequence = info->name;
    image_dir = fs::path(input) / info->im_dir;
    source.det_path = (fs::path(input) / "det" / "det.txt").string();
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(image_dir, ec)) {
    if (entry.is_regular_file() && is_image(entry.path())) files.push_back(entry.path());
  }
  if (ec) return usvt::Status(usvt::StatusCode::kIoError, "'" + image_dir.string() + "': " + ec.message());
  std::sort(files.begin(), files.end());
  bool numbered = !files.empty();
  for (const auto& f : files)
    numbered = numbered && frame_from_stem(f) > 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto frame = numbered ? frame_from_stem(files[i]) : static_cast<std::uint32_t>(i + 1);
    source.images.push_back(ImageItem{frame, files[i].string()});
  }
  std::sort(source.images.begin(), source.images.end(),
            [](const ImageItem& a, const ImageItem& b) { return a.frame < b.frame; });
  if (source.images.empty()) {
    return usvt::Status(usvt::StatusCode::kNotFound,
                        "'" + image_dir.string() + "': no .jpg/.jpeg/.png images");
  }
  return source;
}

usvt::Expected<usvt::detect::DetectorConfig> load_config(const Options& opt, const ImageSource& source) {
  std::string yaml;
  if (!opt.config_path.empty()) {
    std::ifstream in(opt.config_path);
    if (!in)
      return usvt::Status(usvt::StatusCode::kNotFound, "--config '" + opt.config_path + "': not readable");
    yaml.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto reader = usvt::config::ConfigReader::from_string(
      yaml.empty() ? "{}\n" : yaml, opt.config_path.empty() ? "<defaults>" : opt.config_path);
  if (!reader) return reader.status();
  auto cfg = usvt::detect::load_detect_config(*reader, "detect");
  USVT_RETURN_IF_ERROR(reader->finish());
  if (!cfg) return cfg.status();
  if (!opt.backend.empty() && opt.backend != "auto") {
    cfg->backend_note.clear();
    if (opt.backend == "classic") {
      cfg->backend = usvt::detect::Backend::kClassic;
    } else if (opt.backend == "onnx") {
      cfg->backend = usvt::detect::Backend::kOnnx;
    } else if (opt.backend == "file") {
      cfg->backend = usvt::detect::Backend::kFile;
    } else {
      return usvt::Status(usvt::StatusCode::kInvalidArgument,
                          "--backend '" + opt.backend + "' is not auto, classic, onnx or file");
    }
  }
  if (!opt.model.empty()) cfg->onnx.model_path = opt.model;
  cfg->onnx.raw_classes = opt.classes == "model";
  cfg->onnx.dump_dir = opt.dump_tensors;
  if (cfg->onnx.raw_classes && cfg->backend != usvt::detect::Backend::kOnnx) {
    return usvt::Status(usvt::StatusCode::kInvalidArgument,
                        "--classes model needs the onnx backend (the " +
                            std::string(usvt::detect::to_string(cfg->backend)) +
                            " backend has no model classes)");
  }
  if (!opt.dump_tensors.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.dump_tensors, ec);
    if (ec) {
      return usvt::Status(usvt::StatusCode::kInvalidArgument,
                          "--dump-tensors '" + opt.dump_tensors + "': " + ec.message());
    }
  }
  if (!opt.det.empty()) cfg->file.det_path = opt.det;
  if (!opt.classic_debug_dir.empty()) cfg->classic.debug_dir = opt.classic_debug_dir;
  if (!cfg->classic.debug_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cfg->classic.debug_dir, ec);
    if (ec) {
      return usvt::Status(usvt::StatusCode::kInvalidArgument,
                          "classic debug folder '" + cfg->classic.debug_dir + "': " + ec.message());
    }
  }
  if (cfg->file.det_path.empty()) cfg->file.det_path = source.det_path;
  if (cfg->backend == usvt::detect::Backend::kOnnx && cfg->onnx.model().empty()) {
    return usvt::Status(usvt::StatusCode::kInvalidArgument,
                        "backend onnx needs --model or detect.onnx.model");
  }
  if (cfg->backend == usvt::detect::Backend::kFile && cfg->file.det_path.empty()) {
    return usvt::Status(
        usvt::StatusCode::kInvalidArgument,
        "backend file needs --det, detect.file.det_path or a sequence directory with det/det.txt");
  }
  return cfg;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// MOT det row with the class in the 8th column (as usvt-eval det reads it), world x/y unknown. With the
// model's own classes: its class index (0-based) in the 8th column and, when the model's class names are
// known, the name as an 11th column.
void write_row(std::FILE* out, std::uint32_t frame, const usvt::Detection& d,
               const usvt::detect::OnnxConfig& onnx, usvt::dataset::ClassNumbering numbering) {
  const int cls = onnx.raw_classes ? d.class_id : usvt::dataset::class_to_file(d.class_id, numbering);
  std::fprintf(out, "%u,-1,%.2f,%.2f,%.2f,%.2f,%.4f,%d,-1,-1", frame, d.box.left, d.box.top, d.box.width,
               d.box.height, d.score, cls);
  if (onnx.raw_classes && d.class_id >= 0 && d.class_id < static_cast<int>(onnx.class_names.size())) {
    std::fprintf(out, ",%s", onnx.class_names[static_cast<std::size_t>(d.class_id)].c_str());
  }
  std::fputc('\n', out);
}

int run_offline(const Options& opt) {
  auto& logger = usvt::log::get();
  auto source = list_images(opt.images);
  if (!source) {
    logger.error("{}", source.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  auto cfg = load_config(opt, *source);
  if (!cfg) {
    logger.error("{}", cfg.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  auto detector = usvt::detect::make_detector(*cfg);
  if (!detector) {
    logger.error("{}", detector.status().to_string());
    return usvt::runtime::kExitUsage;
  }
  if (!cfg->backend_note.empty()) logger.info("{}", cfg->backend_note);
  logger.info("{}", (*detector)->describe());
  std::FILE* out = std::fopen(opt.out.c_str(), "w");
  if (out == nullptr) {
    logger.error("--out '{}': cannot open for writing", opt.out);
    return usvt::runtime::kExitUsage;
  }
  const auto numbering = opt.class_numbering == 0 ? usvt::dataset::ClassNumbering::kZeroBased
                                                  : usvt::dataset::ClassNumbering::kOneBased;
  double total_ms = 0.0;
  std::vector<double> frame_times;
  std::size_t rows = 0;
  std::size_t failed = 0;
  for (const auto& item : source->images) {
    usvt::CameraFrame frame;
    frame.sequence = source->sequence;
    frame.frame = item.frame;
    frame.encoding = usvt::ImageEncoding::kJpeg;  // PNG decodes through the same call
    std::ifstream in(item.path, std::ios::binary);
    frame.data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    const auto start = std::chrono::steady_clock::now();
    auto result = (*detector)->detect(frame);
    const double frame_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    total_ms += frame_ms;
    frame_times.push_back(frame_ms);
    if (!result) {
      ++failed;
      logger.warn("{}: {}", item.path, result.status().to_string());
      continue;
    }
    for (const auto& d : result->detections) {
      write_row(out, item.frame, d, cfg->onnx, numbering);
      ++rows;
    }
  }
  if (std::fclose(out) != 0) {
    logger.error("--out '{}': write failed", opt.out);
    return usvt::runtime::kExitUsage;
  }
  const auto health = (*detector)->health();
  std::printf("%.2f ms/frame median; %s\n", median(frame_times), (*detector)->timing().c_str());
  std::printf(
      "%zu frames, %zu detections, %zu failed (%llu decode), %.2f ms/frame mean, motion valid %llu/%llu\n",
      source->images.size(), rows, failed, static_cast<unsigned long long>(health.decode_failures),
      source->images.empty() ? 0.0 : total_ms / static_cast<double>(source->images.size()),
      static_cast<unsigned long long>(health.motion_valid),
      static_cast<unsigned long long>(health.motion_valid + health.motion_invalid));
  return failed == source->images.size() ? usvt::runtime::kExitFailure : usvt::runtime::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  if (usvt::cli::print_version_if_requested(argc, argv, "usvt-detect")) return 0;
  (void)usvt::runtime::keep_large_allocations_in_heap();  // as every stage process does
  // Offline mode over files when --images is given; otherwise the DDS process.
  const bool help = usvt::cli::help_requested(argc, argv);
  if (!help && !usvt::cli::has_option(argc, argv, {"--images"}))
    return usvt::detect::run_dds_node(argc, argv);
  CLI::App app{"usvt-detect: camera detection (classic, onnx or file backend)"};
  Options opt;
  app.add_option("--images", opt.images, "image directory, or a MOT sequence directory (seqinfo.ini, img1/)")
      ->required();
  app.add_option("--out", opt.out, "output MOT det file: frame,-1,left,top,width,height,score,class,-1,-1")
      ->required();
  app.add_option("--backend", opt.backend,
                 "auto, classic, onnx or file (overrides detect.backend; auto: the installed model if any)");
  app.add_option("--classes", opt.classes,
                 "usvt: ship/boat/vessel (default); model: the onnx model's own class ids and names")
      ->check(CLI::IsMember({"usvt", "model"}));
  app.add_option("--dump-tensors", opt.dump_tensors,
                 "onnx: write each frame's input blob and raw outputs (float32 files) into this folder");
  app.add_option("--model", opt.model, "ONNX model (overrides detect.onnx.model)");
  app.add_option("--det", opt.det, "det.txt for the file backend (default: <sequence>/det/det.txt)");
  app.add_option(
      "--classic-debug-dir", opt.classic_debug_dir,
      "classic backend: write each frame's water mask, shoreline and boxes as PNG into this folder");
  app.add_option("--config", opt.config_path, "YAML file with a detect: section (deploy/config/detect.yaml)");
  app.add_option("--class-numbering", opt.class_numbering, "class column numbering: 1 (1/2/3) or 0 (0/1/2)")
      ->check(CLI::IsMember({0, 1}));
  app.add_option("--log-level", opt.log_level, "trace, debug, info, warn, error");
  if (help) {
    return usvt::cli::print_two_mode_help(app, argv, "--images",
                                          [&] { return usvt::detect::run_dds_node(argc, argv); });
  }
  CLI11_PARSE(app, argc, argv);
  usvt::log::init("usvt-detect", opt.log_level);
  return run_offline(opt);
}
