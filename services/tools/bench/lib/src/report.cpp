#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "usvt/bench/bench.hpp"

namespace usvt::bench {

namespace {

std::string join_groups(const std::vector<ConditionGroup>& groups) {
  std::string out;
  for (const auto g : groups)
    out += (out.empty() ? "" : ", ") + std::string(to_string(g));
  return out;
}

std::vector<std::string> sequences_in(const BenchResult& result, ConditionGroup group) {
  std::vector<std::string> names;
  for (const auto& s : result.sequences) {
    if (std::find(s.groups.begin(), s.groups.end(), group) != s.groups.end()) names.push_back(s.label);
  }
  return names;
}

bool same_scores(const TrackingScores& a, const TrackingScores& b) {
  return a.class_hota == b.class_hota && a.hota == b.hota && a.mota == b.mota && a.idf1 == b.idf1 &&
         a.idsw == b.idsw;
}

// Scope index 0 = all sequences, 1.. = condition groups.
struct Scope {
  std::string name;
  std::vector<TrackingRow> rows;
};

std::vector<Scope> main_scopes(const BenchResult& result) {
  std::vector<Scope> scopes;
  scopes.push_back({"all", tracking_rows(result, false, nullptr)});
  for (const auto g : all_condition_groups()) {
    if (sequences_in(result, g).empty()) continue;
    scopes.push_back({to_string(g), tracking_rows(result, false, &g)});
  }
  return scopes;
}

}  // namespace

namespace {

std::string seed_words(const BenchResult& result) {
  if (result.seeds.size() <= 1) return "seed " + std::to_string(result.seed);
  std::string words = "seeds ";
  for (std::size_t k = 0; k < result.seeds.size(); ++k)
    words += (k == 0 ? "" : ", ") + std::to_string(result.seeds[k]);
  return words + " pooled";
}

}  // namespace

namespace {

// Medians of the fusion tracks' radar position and range errors against the simulator's truth, by true range.
std::string format_radar_errors(const BenchResult& result) {
  std::ostringstream out;
  bool any = false;
  for (const auto& v : result.variants) {
    for (const auto& bin : v.radar_errors.position_m)
      any = any || !bin.empty();
  }
  if (!any) return "";
  out << "## Radar position of the tracks (fusion)\n\nMedian distance [m] between a track's radar position "
         "(its last cluster's centroid) and the true hull centre of the gt object it overlaps (IoU >= 0.5), "
         "then the median range error [m], by true range; in brackets the track rows measured.\n\n"
         "| variant | 0-50 m | 50-100 m | 100-150 m | >= 150 m |\n|---|---|---|---|---|\n";
  for (const auto& v : result.variants) {
    const RadarErrors& e = v.radar_errors;
    bool has = false;
    for (const auto& bin : e.position_m)
      has = has || !bin.empty();
    if (!has) continue;
    out << "| " << v.variant.name << " |";
    for (std::size_t b = 0; b < kRadarErrorBins; ++b) {
      if (e.position_m[b].empty()) {
        out << " |";
        continue;
      }
      out << " " << fixed3(median(e.position_m[b])) << " / " << fixed3(median(e.range_m[b])) << " ("
          << e.position_m[b].size() << ") |";
    }
    out << "\n";
  }
  out << "\n";
  return out.str();
}

// Medians of the fusion tracks' world-frame state errors (latitude / longitude, speed, course) by true range.
std::string format_world_errors(const BenchResult& result) {
  std::ostringstream out;
  bool any = false;
  for (const auto& v : result.variants)
    for (const auto& bin : v.radar_errors.world_position_m)
      any = any || !bin.empty();
  if (!any) return "";
  out << "## World-frame state of the tracks (fusion)\n\nMedian errors of a track's filtered state "
         "(TrackOutput::world: latitude / longitude, speed and course over ground) against the true hull "
         "centre "
         "and motion of the gt object it overlaps (IoU >= 0.5), by true range: position [m] / speed [m/s] / "
         "course [deg, objects moving >= 1 m/s] / position error over the stated 1-sigma; in brackets the "
         "track rows measured.\n\n| variant | 0-50 m | 50-100 m | 100-150 m | >= 150 m "
         "|\n|---|---|---|---|---|\n";
  for (const auto& v : result.variants) {
    const RadarErrors& e = v.radar_errors;
    bool has = false;
    for (const auto& bin : e.world_position_m)
      has = has || !bin.empty();
    if (!has) continue;
    out << "| " << v.variant.name << " |";
    for (std::size_t b = 0; b < kRadarErrorBins; ++b) {
      if (e.world_position_m[b].empty()) {
        out << " |";
        continue;
      }
      out << " " << fixed3(median(e.world_position_m[b])) << " / " << fixed3(median(e.speed_mps[b])) << " / "
          << fixed3(median(e.course_deg[b])) << " / " << fixed3(median(e.position_z[b])) << " ("
          << e.world_position_m[b].size() << ") |";
    }
    out << "\n";
  }
  out << "\n";
  return out.str();
}

}  // namespace

std::string format_results_markdown(const BenchResult& result, const std::string& chart_path,
                                    const std::string& command_line) {
  std::ostringstream out;
  std::uint64_t frames = 0;
  for (const auto& s : result.sequences)
    frames += s.frames;
  out << "# Benchmark results: the paper's Tables III and IV on the simulated suite\n\n";
  out << "Written by `usvt-bench` (services/tools/bench); every number below was measured by it. Suite `"
      << result.suite << "`, " << seed_words(result) << ", " << result.split
      << " half: " << result.sequences.size() << " sequences, " << frames
      << " camera frames. Command:\n\n    " << command_line << "\n\n";
  out << "The same suite, seed and configuration give this page byte for byte (tested on the mini suite). "
         "docs/evaluation.md (\"Benchmark and pictures\") explains the method and discusses the figures.\n\n";
  out << "Setup: the in-process pipeline (usvt::pipeline: replay, sync, DBSCAN clustering, tracking) with "
         "the "
         "configuration of deploy/config (tracker preset `usvtrack`: high 0.5, low 0.1, new track 0.2, "
         "buffer "
         "100 frames, per-class tracking), detections from the simulator's detection model (`det/det.txt` "
         "with "
         "its class column, file backend). Scores: usvt::eval (TrackEval definitions), combined over "
         "sequences the TrackEval way. HOTA, MOTA, IDF1, IDSW, DetA, AssA: class-agnostic (all classes as "
         "one). "
         "Ship/Boat/Vessel: HOTA of that class, TrackEval's per-class evaluation (the class's track rows, "
         "each "
         "with its track's most likely class, against the class's gt). Deltas in brackets: with RCM or "
         "fusion minus "
         "camera-only (the same tracker without radar).\n\n";

  out << "## Sequences and condition groups\n\n| sequence | preset | frames | groups |\n|---|---|---:|---|\n";
  for (const auto& s : result.sequences) {
    out << "| " << s.label << " | " << s.preset << " | " << s.frames << " | " << join_groups(s.groups)
        << " |\n";
  }
  out << "\nGroups overlap (a night rain sequence with droplets is in three); `clear` holds the sequences in "
         "no other group. `bridge`: the ego comes within 80 m of a bridge.\n\n";

  const auto scopes = main_scopes(result);
  out << "## Table IV: tracking, all " << result.split << " sequences\n\n"
      << format_tracking_table(scopes[0].rows) << "\n";
  if (!chart_path.empty())
    out << "![HOTA per tracker without and with RCM, per condition group](" << chart_path << ")\n\n";

  out << "## Radar effect per condition group\n\nΔHOTA / ΔIDF1 / ΔIDSW of each tracker with RCM (and with "
         "fusion, docs/fusion.md) against camera-only; `=` marks identical results (radar changed nothing "
         "measurable).\n\n| tracker |";
  for (const auto& sc : scopes)
    out << " " << sc.name << " |";
  out << "\n|---|";
  for (std::size_t i = 0; i < scopes.size(); ++i)
    out << "---|";
  out << "\n";
  std::vector<std::string> no_help;
  for (std::size_t r = 0; r < scopes[0].rows.size(); ++r) {
    if (!scopes[0].rows[r].has_baseline) continue;
    // The camera-only row this one is measured against is the last row above it without a baseline.
    std::size_t base = r;
    while (base > 0 && scopes[0].rows[base].has_baseline)
      --base;
    const std::string tracker = scopes[0].rows[base].label + " " + scopes[0].rows[r].label;
    out << "| " << tracker << " |";
    for (const auto& sc : scopes) {
      if (r >= sc.rows.size()) {
        out << " |";
        continue;
      }
      const auto& row = sc.rows[r];
      if (same_scores(row.scores, row.baseline)) {
        out << " = |";
        no_help.push_back(tracker + ", " + sc.name + ": identical to camera-only");
        continue;
      }
      const double dh = row.scores.hota - row.baseline.hota;
      const double di = row.scores.idf1 - row.baseline.idf1;
      const double ds = row.scores.idsw - row.baseline.idsw;
      out << " " << delta_text(dh, false) << " / " << delta_text(di, false) << " / " << delta_text(ds, true)
          << " |";
      std::vector<std::string> worse;
      if (dh <= 0) worse.push_back("HOTA " + delta_text(dh, false));
      if (di <= 0) worse.push_back("IDF1 " + delta_text(di, false));
      if (ds >= 0) worse.push_back("IDSW " + delta_text(ds, true));
      if (!worse.empty()) {
        std::string text = tracker + ", " + sc.name + ":";
        for (const auto& w : worse)
          text += " " + w;
        no_help.push_back(text);
      }
    }
    out << "\n";
  }
  out << "\n### Where radar does not help (HOTA or IDF1 not higher, or IDSW not lower)\n\n";
  if (no_help.empty()) out << "Nowhere in these runs.\n";
  for (const auto& line : no_help)
    out << "- " << line << "\n";
  out << "\n";

  out << "## Per condition group\n\n";
  for (std::size_t i = 1; i < scopes.size(); ++i) {
    const auto g = all_condition_groups();
    std::string names;
    for (const auto gr : g) {
      if (scopes[i].name == to_string(gr)) {
        for (const auto& n : sequences_in(result, gr))
          names += (names.empty() ? "" : ", ") + n;
      }
    }
    out << "### " << scopes[i].name << " (" << names << ")\n\n"
        << format_tracking_table(scopes[i].rows) << "\n";
  }

  const auto ablation_all = tracking_rows(result, true, nullptr);
  if (ablation_all.size() > 2) {
    out << "## RCM ablations (ByteTrack unless named, all " << result.split
        << " sequences)\n\nDeltas against the same tracker "
           "without RCM. The "
           "switches are docs/rcm.md's: the distance used when a side has no radar evidence, the floor of "
           "the cluster velocity std, the track radar-velocity process noise, radial-only evidence from "
           "ill-conditioned clusters off, D_radar without the chi-square scaling, the stage-1 radar gate and "
           "the "
           "radar keep-alive (both beyond the paper), a control run with RCM on but no radar input, and "
           "OC-SORT "
           "and Hybrid-SORT with RCM's IoU gate opened to their BYTE stage's own IoU threshold.\n\n"
        << format_tracking_table(ablation_all) << "\n";
    out << "HOTA of the ablations per condition group (delta against the tracker without RCM):\n\n| variant "
           "|";
    std::vector<std::pair<std::string, std::vector<TrackingRow>>> per_group;
    for (const auto g : all_condition_groups()) {
      if (sequences_in(result, g).empty()) continue;
      per_group.emplace_back(to_string(g), tracking_rows(result, true, &g));
      out << " " << to_string(g) << " |";
    }
    out << "\n|---|";
    for (std::size_t i = 0; i < per_group.size(); ++i)
      out << "---:|";
    out << "\n";
    for (std::size_t r = 0; r < ablation_all.size(); ++r) {
      out << "| " << ablation_all[r].label << " |";
      for (const auto& [name, rows] : per_group) {
        if (r >= rows.size()) {
          out << " |";
          continue;
        }
        out << " " << fixed3(rows[r].scores.hota);
        if (rows[r].has_baseline)
          out << " " << delta_text(rows[r].scores.hota - rows[r].baseline.hota, false);
        out << " |";
      }
      out << "\n";
    }
    out << "\n";
  }

  if (!result.detection.empty()) {
    out << "## Table III: detection, all test sequences\n\nCOCO-style AP (usvt::eval, COCOeval rules) of the "
           "detector backends in the tree, per frame of the test sequences. Ship/Boat/Vessel: AP50 of that "
           "class: for a backend that reports classes (file, onnx), the class's detections against its gt "
           "(COCO); the classic backend gives every box one configured class, so for it all detections count "
           "against the class's gt with the other classes' gt ignored (its recall-precision curve on that "
           "class "
           "alone). mAP50 and mAP50-95 average the classes; class-agnostic: every gt class and detection as "
           "one.\n\n"
        << format_detection_table(result.detection) << "\n";
  }
  if (!result.notes.empty()) {
    out << "Notes:\n\n";
    for (const auto& n : result.notes)
      out << "- " << n << "\n";
    out << "\n";
  }

  out << format_radar_errors(result);
  out << format_world_errors(result);
  out << "## Counts\n\nProblems: replay errors (missing or bad files and rows) and detector failures the "
         "pipeline counted.\n\n| variant | track rows | detections | clusters | problems |\n"
         "|---|---:|---:|---:|---:|\n";
  for (const auto& v : result.variants) {
    out << "| " << v.variant.name << " | " << v.track_rows << " | " << v.detections << " | " << v.clusters
        << " | " << v.problems << " |\n";
  }
  return out.str();
}

Status write_chart_png(const BenchResult& result, const std::string& path) {
  const auto scopes = main_scopes(result);
  const int bars_per_scope = static_cast<int>(scopes[0].rows.size());
  const int bar_w = 12, gap = 26, left = 60, top = 50, plot_h = 300;
  const int width = left + static_cast<int>(scopes.size()) * (bars_per_scope * bar_w + gap) + 20;
  const int height = top + plot_h + 90;
  cv::Mat image(height, std::max(width, 640), CV_8UC3, cv::Scalar(255, 255, 255));
  const auto y_of = [&](double value) {
    return top + plot_h - static_cast<int>(std::lround(value / 100.0 * plot_h));
  };
  for (int v = 0; v <= 100; v += 20) {
    cv::line(image, {left, y_of(v)}, {image.cols - 10, y_of(v)}, cv::Scalar(225, 225, 225), 1);
    cv::putText(image, std::to_string(v), {left - 34, y_of(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  // One hue per tracker (BGR); without RCM lighter.
  const std::vector<cv::Scalar> hues{{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}};
  const auto lighter = [](const cv::Scalar& c) {
    return cv::Scalar(255 - (255 - c[0]) * 0.45, 255 - (255 - c[1]) * 0.45, 255 - (255 - c[2]) * 0.45);
  };
  for (std::size_t s = 0; s < scopes.size(); ++s) {
    const int x0 = left + 10 + static_cast<int>(s) * (bars_per_scope * bar_w + gap);
    for (std::size_t r = 0; r < scopes[s].rows.size(); ++r) {
      const auto& row = scopes[s].rows[r];
      const cv::Scalar hue = hues[(r / 2) % hues.size()];
      const cv::Scalar colour = row.has_baseline ? hue : lighter(hue);
      const int x = x0 + static_cast<int>(r) * bar_w;
      const double value = std::isnan(row.scores.hota) ? 0.0 : std::clamp(row.scores.hota, 0.0, 100.0);
      cv::rectangle(image, cv::Point(x, y_of(value)), cv::Point(x + bar_w - 2, y_of(0)), colour, cv::FILLED);
    }
    cv::putText(image, scopes[s].name, {x0, top + plot_h + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  cv::line(image, {left, y_of(0)}, {image.cols - 10, y_of(0)}, cv::Scalar(0, 0, 0), 1);
  cv::putText(image, "HOTA (%) per condition group: light = camera only, dark = + RCM", {left, 28},
              cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int lx = left;
  for (std::size_t r = 0; r + 1 < scopes[0].rows.size(); r += 2) {
    const cv::Scalar hue = hues[(r / 2) % hues.size()];
    const int ly = top + plot_h + 50;
    cv::rectangle(image, cv::Point(lx, ly - 10), cv::Point(lx + 10, ly), lighter(hue), cv::FILLED);
    cv::rectangle(image, cv::Point(lx + 11, ly - 10), cv::Point(lx + 21, ly), hue, cv::FILLED);
    cv::putText(image, scopes[0].rows[r].label, {lx + 26, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    lx += 150;
  }
  try {
    if (!cv::imwrite(path, image)) return Status(StatusCode::kIoError, path + ": cannot write the chart");
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kIoError, path + ": " + e.what());
  }
  return Status::ok();
}

}  // namespace usvt::bench
