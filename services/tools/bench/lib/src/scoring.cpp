#include "usvt/bench/scoring.hpp"

#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

namespace usvt::bench {

namespace {

constexpr std::array<const char*, kNumClasses> kClassNames{"ship", "boat", "vessel"};

double mean_over_alphas(const eval::AlphaArray& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double mean_of(const std::array<double, eval::kNumIouThresholds>& values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace

const char* class_name(int class_index) {
  return class_index >= 0 && class_index < kNumClasses ? kClassNames[static_cast<std::size_t>(class_index)]
                                                       : "?";
}

Expected<SequenceTruth> load_truth(const std::string& name, const std::string& seqinfo_path,
                                   const std::string& gt_path) {
  auto length = eval::read_seq_length(seqinfo_path);
  if (!length) return length.status();
  auto gt = eval::read_mot_file(gt_path, *length, eval::MotFileKind::kGroundTruth);
  if (!gt) return gt.status();
  SequenceTruth truth;
  truth.name = name;
  truth.num_frames = *length;
  truth.gt = std::move(*gt);
  return truth;
}

Expected<SequenceMetrics> evaluate_tracks(const SequenceTruth& truth,
                                          const std::vector<dataset::TrackRow>& tracks,
                                          const std::string& source) {
  auto parsed = eval::parse_mot_file(dataset::format_tracks(tracks), source, truth.num_frames,
                                     eval::MotFileKind::kTracker);
  if (!parsed) return parsed.status();
  std::vector<eval::SequenceInput> inputs(1);
  inputs[0].name = truth.name;
  inputs[0].num_frames = truth.num_frames;
  inputs[0].gt = truth.gt;
  inputs[0].tracker = std::move(*parsed);
  const eval::EvalOptions options;
  SequenceMetrics metrics;
  auto agnostic = eval::evaluate(inputs, eval::usvtrack_scheme(1, true), options);
  if (!agnostic) return agnostic.status();
  metrics.all = agnostic->classes.at(0).per_sequence.at(0);
  // Per class the TrackEval way: class c's track rows against class c's gt (the trackers report each track's
  // most likely class).
  auto per_class = eval::evaluate(inputs, eval::usvtrack_scheme(1), options);
  if (!per_class) return per_class.status();
  for (int c = 0; c < kNumClasses; ++c)
    metrics.per_class[static_cast<std::size_t>(c)] =
        per_class->classes.at(static_cast<std::size_t>(c)).per_sequence.at(0);
  return metrics;
}

SequenceMetrics combine(const std::vector<const SequenceMetrics*>& parts) {
  SequenceMetrics out;
  std::vector<eval::MetricSet> sets;
  for (int c = 0; c < kNumClasses; ++c) {
    sets.clear();
    for (const auto* p : parts)
      sets.push_back(p->per_class[static_cast<std::size_t>(c)]);
    out.per_class[static_cast<std::size_t>(c)] = eval::combine_sequences(sets);
  }
  sets.clear();
  for (const auto* p : parts)
    sets.push_back(p->all);
  out.all = eval::combine_sequences(sets);
  return out;
}

TrackingScores scores_of(const SequenceMetrics& metrics) {
  TrackingScores s;
  for (std::size_t c = 0; c < kNumClasses; ++c) {
    // A class without gt in these sequences has no HOTA (TrackEval would print 0).
    s.class_hota[c] = metrics.per_class[c].count.gt_dets > 0
                          ? 100.0 * mean_over_alphas(metrics.per_class[c].hota.hota)
                          : std::nan("");
  }
  s.hota = 100.0 * mean_over_alphas(metrics.all.hota.hota);
  s.det_a = 100.0 * mean_over_alphas(metrics.all.hota.det_a);
  s.ass_a = 100.0 * mean_over_alphas(metrics.all.hota.ass_a);
  s.mota = 100.0 * metrics.all.clear.mota;
  s.idf1 = 100.0 * metrics.all.identity.idf1;
  s.idsw = metrics.all.clear.idsw;
  return s;
}

std::string fixed3(double value) {
  if (std::isnan(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  return buffer;
}

std::string delta_text(double delta, bool is_count) {
  char buffer[64];
  if (is_count) {
    std::snprintf(buffer, sizeof(buffer), "(%+.0f)", delta);
  } else {
    // Avoid "-0.000" for tiny negative differences.
    const double shown = std::fabs(delta) < 0.0005 ? 0.0 : delta;
    std::snprintf(buffer, sizeof(buffer), "(%+.3f)", shown);
  }
  return buffer;
}

std::string format_tracking_table(const std::vector<TrackingRow>& rows) {
  std::ostringstream out;
  out << "| Tracker | Modalities | Ship | Boat | Vessel | HOTA ↑ | MOTA ↑ | IDF1 ↑ | IDSW ↓ | DetA | AssA "
         "|\n";
  out << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& row : rows) {
    const auto& s = row.scores;
    const auto with_delta = [&](double value, double base, bool is_count) {
      std::string text =
          is_count ? std::to_string(static_cast<long long>(std::llround(value))) : fixed3(value);
      if (row.has_baseline) text += " " + delta_text(value - base, is_count);
      return text;
    };
    out << "| " << row.label << " | " << row.modalities << " | " << fixed3(s.class_hota[0]) << " | "
        << fixed3(s.class_hota[1]) << " | " << fixed3(s.class_hota[2]) << " | "
        << with_delta(s.hota, row.baseline.hota, false) << " | "
        << with_delta(s.mota, row.baseline.mota, false) << " | "
        << with_delta(s.idf1, row.baseline.idf1, false) << " | "
        << with_delta(s.idsw, row.baseline.idsw, true) << " | " << fixed3(s.det_a) << " | " << fixed3(s.ass_a)
        << " |\n";
  }
  return out.str();
}

DetectionScores score_detections(const std::string& detector, const std::vector<const SequenceTruth*>& truths,
                                 const std::vector<std::vector<FrameDetectionList>>& detections,
                                 bool class_aware) {
  DetectionScores out;
  out.detector = detector;
  out.class_aware = class_aware;
  // class index kNumClasses = class-agnostic.
  for (int c = 0; c <= kNumClasses; ++c) {
    std::vector<eval::DetectionImage> images;
    for (std::size_t s = 0; s < truths.size(); ++s) {
      const auto& gt_frames = truths[s]->gt.frames;
      for (std::size_t t = 0; t < gt_frames.size(); ++t) {
        eval::DetectionImage image;
        const eval::MotFrame& gt = gt_frames[t];
        const bool per_class = c < kNumClasses;
        for (std::size_t i = 0; i < gt.ids.size(); ++i) {
          const bool other_class = per_class && gt.classes[i] != c + 1;
          if (other_class && class_aware) continue;
          image.gt.push_back(gt.boxes[i]);
          image.gt_ignore.push_back(gt.zero_marked[i] == 0 || other_class ? 1 : 0);
        }
        if (t < detections[s].size()) {
          const FrameDetectionList& list = detections[s][t];
          for (std::size_t d = 0; d < list.boxes.size(); ++d) {
            if (per_class && class_aware && (d >= list.classes.size() || list.classes[d] != c)) continue;
            image.dets.push_back(list.boxes[d]);
            image.scores.push_back(list.scores[d]);
          }
        }
        if (c == 0) {
          ++out.frames;
          out.detections += t < detections[s].size() ? detections[s][t].boxes.size() : 0;
        }
        images.push_back(std::move(image));
      }
    }
    const auto ap = eval::coco_average_precision(images);
    if (c < kNumClasses) {
      out.ap50[static_cast<std::size_t>(c)] = 100.0 * ap[0];
      out.ap50_95[static_cast<std::size_t>(c)] = 100.0 * mean_of(ap);
    } else {
      out.agnostic_ap50 = 100.0 * ap[0];
      out.agnostic_ap50_95 = 100.0 * mean_of(ap);
    }
  }
  double sum50 = 0, sum50_95 = 0;
  int with_gt = 0;
  for (std::size_t c = 0; c < kNumClasses; ++c) {
    if (out.ap50[c] < 0) {  // no gt of the class: -1 from COCOeval, not averaged
      out.ap50[c] = out.ap50_95[c] = std::nan("");
      continue;
    }
    sum50 += out.ap50[c];
    sum50_95 += out.ap50_95[c];
    ++with_gt;
  }
  out.map50 = with_gt > 0 ? sum50 / with_gt : std::nan("");
  out.map50_95 = with_gt > 0 ? sum50_95 / with_gt : std::nan("");
  return out;
}

std::string format_detection_table(const std::vector<DetectionScores>& rows) {
  std::ostringstream out;
  out << "| Detector | Modalities | Ship | Boat | Vessel | mAP50 ↑ | mAP50-95 ↑ | class-agnostic AP50 | "
         "frames | detections |\n";
  out << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    out << "| " << r.detector << " | " << r.modalities << " | " << fixed3(r.ap50[0]) << " | "
        << fixed3(r.ap50[1]) << " | " << fixed3(r.ap50[2]) << " | " << fixed3(r.map50) << " | "
        << fixed3(r.map50_95) << " | " << fixed3(r.agnostic_ap50) << " | " << r.frames << " | "
        << r.detections << " |\n";
  }
  return out.str();
}

}  // namespace usvt::bench
