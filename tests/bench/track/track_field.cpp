// usvt_track_field: field-robustness runs of the trackers (docs/performance.md, Tracking).
//   rates DET_TXT OUT_DIR TRACKER [frames]
//                                   full rate, 30 % of the frames dropped (seed 1) and every third frame
//                                   (10 Hz) of a 30 Hz det.txt, stamps from the frame index; writes
//                                   OUT_DIR/{full,drop30,10hz}/<name>.txt and the kept frames (.frames);
//                                   `frames`: time base frames instead of the preset's seconds
//   soak FRAMES TRACKER [OBJECTS]   generated scene with births and deaths; RSS and time per frame every
//                                   100,000 frames, and their least-squares slope per 100,000 frames
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "usvt/track/tracker.hpp"

namespace {

using usvt::track::FrameInput;
using usvt::track::Preset;
using usvt::track::TrackerKind;

std::unique_ptr<usvt::track::Tracker> make(TrackerKind kind, bool frames_time_base = false) {
  usvt::track::TrackerConfig config = usvt::track::make_preset(kind, Preset::kUsvtrack);
  if (frames_time_base) config.time_base = usvt::track::TimeBase::kFrames;
  auto tracker = usvt::track::make_tracker(config);
  if (!tracker) {
    std::fprintf(stderr, "%s\n", tracker.status().to_string().c_str());
    std::exit(2);
  }
  return std::move(*tracker);
}

int rates(const std::string& det_path, const std::string& out_dir, TrackerKind kind, bool frames_time_base) {
  std::map<std::uint32_t, std::vector<usvt::Detection>> dets;
  std::ifstream in(det_path);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open\n", det_path.c_str());
    return 2;
  }
  std::string line;
  std::uint32_t last_frame = 0;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream ss(line);
    double frame = 0, id = 0;
    usvt::Detection d;
    if (!(ss >> frame >> id >> d.box.left >> d.box.top >> d.box.width >> d.box.height >> d.score)) {
      std::fprintf(stderr, "%s:%d: not a det.txt row\n", det_path.c_str(), line_no);
      continue;
    }
    const auto f = static_cast<std::uint32_t>(frame);
    dets[f].push_back(d);
    last_frame = std::max(last_frame, f);
  }
  std::string name = det_path;
  // <root>/images/<split>/<seq>/det/det.txt -> <seq>
  const auto det_dir = name.rfind("/det/");
  if (det_dir != std::string::npos) {
    name = name.substr(0, det_dir);
    while (!name.empty() && name.back() == '/')
      name.pop_back();
    name = name.substr(name.rfind('/') + 1);
  }
  std::mt19937 rng(1);
  std::bernoulli_distribution drop(0.3);
  std::vector<bool> dropped(last_frame + 1, false);
  for (std::uint32_t f = 2; f <= last_frame; ++f)
    dropped[f] = drop(rng);
  for (const std::string mode : {"full", "drop30", "10hz"}) {
    auto tracker = make(kind, frames_time_base);
    const std::string dir = out_dir + "/" + mode;
    std::ofstream out(dir + "/" + name + ".txt");
    std::ofstream kept(dir + "/" + name + ".frames");
    if (!out || !kept) {
      std::fprintf(stderr, "%s: cannot write (create the folder first)\n", dir.c_str());
      return 2;
    }
    std::uint32_t index = 0;  // the frame number the (slower) camera itself would give
    for (std::uint32_t f = 1; f <= last_frame; ++f) {
      if (mode == std::string("drop30") && dropped[f]) continue;
      if (mode == std::string("10hz") && (f - 1) % 3 != 0) continue;
      FrameInput input;
      input.frame = mode == std::string("10hz") ? ++index : f;
      input.stamp_ns = 1'000'000'000LL + static_cast<std::int64_t>(std::llround((f - 1) * 1e9 / 30.0));
      input.detections = dets[f];
      kept << f << "\n";
      for (const auto& t : tracker->update(input))
        out << f << "," << t.id << "," << t.box.left << "," << t.box.top << "," << t.box.width << ","
            << t.box.height << "," << t.score << ",-1,-1,-1\n";
    }
  }
  return 0;
}

double rss_mib() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double slope(const std::vector<double>& y) {
  // Least-squares slope per sample (= per 100,000 frames).
  const auto n = static_cast<double>(y.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const auto x = static_cast<double>(i);
    sx += x;
    sy += y[i];
    sxx += x * x;
    sxy += x * y[i];
  }
  const double den = n * sxx - sx * sx;
  return den == 0.0 ? 0.0 : (n * sxy - sx * sy) / den;
}

int soak(std::uint64_t frames, TrackerKind kind, int objects) {
  struct Boat {
    double x, y, vx, w;
    int life;
    int cls;
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.7);
  auto spawn = [&]() {
    return Boat{u(rng) * 1800.0,
                200.0 + u(rng) * 700.0,
                (u(rng) - 0.5) * 6.0,
                30.0 + u(rng) * 80.0,
                60 + static_cast<int>(u(rng) * 600.0),
                static_cast<int>(u(rng) * 3.0)};
  };
  std::vector<Boat> boats;
  for (int k = 0; k < objects; ++k)
    boats.push_back(spawn());
  auto tracker = make(kind);
  constexpr std::uint64_t kWindow = 100000;
  std::vector<double> rss, us_per_frame;
  std::printf("%s, %d objects, %llu frames\n%10s %10s %12s %10s\n", usvt::track::to_string(kind), objects,
              static_cast<unsigned long long>(frames), "frames", "RSS MiB", "us/frame", "last id");
  auto started = std::chrono::steady_clock::now();
  FrameInput input;
  for (std::uint64_t f = 1; f <= frames; ++f) {
    input.frame = static_cast<std::uint32_t>(f);
    input.stamp_ns = static_cast<std::int64_t>(f) * 33'333'333LL;
    input.detections.clear();
    for (Boat& b : boats) {
      b.x += b.vx;
      if (--b.life <= 0 || b.x < -200.0 || b.x > 2100.0) b = spawn();
      const double r = u(rng);
      if (r < 0.1) continue;  // missed
      usvt::Detection d;
      d.box = {b.x + noise(rng), b.y + noise(rng), b.w, 0.5 * b.w};
      d.score = r < 0.3 ? 0.1 + 0.4 * u(rng) : 0.5 + 0.5 * u(rng);
      d.class_id = b.cls;
      input.detections.push_back(d);
    }
    for (int k = 0; k < objects / 10; ++k) {  // clutter
      usvt::Detection d;
      d.box = {u(rng) * 1900.0, u(rng) * 1000.0, 20.0, 10.0};
      d.score = 0.1 + 0.8 * u(rng);
      d.class_id = k % 3;
      input.detections.push_back(d);
    }
    (void)tracker->update(input);
    if (f % kWindow == 0) {
      const auto now = std::chrono::steady_clock::now();
      const double us = std::chrono::duration<double, std::micro>(now - started).count() / kWindow;
      started = now;
      rss.push_back(rss_mib());
      us_per_frame.push_back(us);
      std::printf("%10llu %10.2f %12.2f %10llu\n", static_cast<unsigned long long>(f), rss.back(), us,
                  static_cast<unsigned long long>(tracker->last_id()));
      std::fflush(stdout);
    }
  }
  // The first window includes start-up allocation; slopes over the rest.
  if (rss.size() > 2) {
    rss.erase(rss.begin());
    us_per_frame.erase(us_per_frame.begin());
  }
  std::printf("slope per 100k frames: RSS %+.4f MiB, time %+.3f us/frame (mean %.2f us/frame)\n", slope(rss),
              slope(us_per_frame), [&] {
                double s = 0;
                for (double v : us_per_frame)
                  s += v;
                return us_per_frame.empty() ? 0.0 : s / static_cast<double>(us_per_frame.size());
              }());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto kind_of = [](const std::string& name) {
    const auto kind = usvt::track::tracker_kind_from_string(name);
    if (!kind) {
      std::fprintf(stderr, "unknown tracker '%s'\n", name.c_str());
      std::exit(2);
    }
    return *kind;
  };
  if ((args.size() == 4 || args.size() == 5) && args[0] == "rates")
    return rates(args[1], args[2], kind_of(args[3]), args.size() == 5 && args[4] == "frames");
  if ((args.size() == 3 || args.size() == 4) && args[0] == "soak")
    return soak(std::stoull(args[1]), kind_of(args[2]), args.size() == 4 ? std::stoi(args[3]) : 20);
  std::fprintf(stderr,
               "usage: usvt_track_field rates DET_TXT OUT_DIR TRACKER [frames]\n"
               "       usvt_track_field soak FRAMES TRACKER [OBJECTS]\n");
  return 2;
}
