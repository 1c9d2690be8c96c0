#include "usvt/eval/trackeval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace usvt::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();  // np.finfo('float').eps

// numpy's pairwise summation (pairwise_sum_DOUBLE) over a contiguous run, as np.sum uses it along a
// contiguous axis. Partial sums are grouped as numpy groups them, so the result is bit-identical.
double numpy_pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      sum += a[i];
    return sum;
  }
  if (n <= 128) {
    double r[8];
    for (std::size_t j = 0; j < 8; ++j)
      r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (std::size_t j = 0; j < 8; ++j)
        r[j] += a[i + j];
    }
    double sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i)
      sum += a[i];
    return sum;
  }
  std::size_t half = n / 2;
  half -= half % 8;
  return numpy_pairwise_sum(a, half) + numpy_pairwise_sum(a + half, n - half);
}

// numpy_pairwise_sum of a length-n array that is zero except at `entries` (position relative to `start`,
// value), sorted by position. Adding zeros is exact, so skipping them gives the same bits as the dense sum.
using SparseEntry = std::pair<std::size_t, double>;
double sparse_pairwise_sum(const SparseEntry* e, std::size_t count, std::size_t start, std::size_t n) {
  if (count == 0) return 0.0;
  if (n < 8) {
    double sum = 0.0;
    for (std::size_t k = 0; k < count; ++k)
      sum += e[k].second;
    return sum;
  }
  if (n <= 128) {
    double r[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    const std::size_t blocked = n - (n % 8);
    std::size_t k = 0;
    for (; k < count && e[k].first - start < blocked; ++k)
      r[(e[k].first - start) % 8] += e[k].second;
    double sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; k < count; ++k)
      sum += e[k].second;
    return sum;
  }
  std::size_t half = n / 2;
  half -= half % 8;
  std::size_t split = 0;
  while (split < count && e[split].first < start + half)
    ++split;
  return sparse_pairwise_sum(e, split, start, half) +
         sparse_pairwise_sum(e + split, count - split, start + half, n - half);
}

std::size_t idx(std::size_t row, std::size_t col, std::size_t cols) {
  return row * cols + col;
}

// Solves -score (maximising score) with scipy's tie rules; the matrix is finite by construction.
void solve_max(geometry::LinearSumAssignmentSolver& solver, std::vector<double>& negated, const double* score,
               int rows, int cols, geometry::Assignment& out) {
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  negated.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    negated[k] = -score[k];
  // A finite matrix with rows, cols > 0 always has a solution.
  if (!solver.solve(negated.data(), rows, cols, false, out).is_ok()) {
    out.row_indices.clear();
    out.col_indices.clear();
  }
}

void hota_final_fields(HotaResult& r) {
  for (int a = 0; a < kNumAlphas; ++a) {
    r.det_re[a] = r.tp[a] / std::max(1.0, r.tp[a] + r.fn[a]);
    r.det_pr[a] = r.tp[a] / std::max(1.0, r.tp[a] + r.fp[a]);
    r.det_a[a] = r.tp[a] / std::max(1.0, r.tp[a] + r.fn[a] + r.fp[a]);
    r.hota[a] = std::sqrt(r.det_a[a] * r.ass_a[a]);
    r.owta[a] = std::sqrt(r.det_re[a] * r.ass_a[a]);
  }
  r.hota0 = r.hota[0];
  r.loc_a0 = r.loc_a[0];
  r.hota_loc_a0 = r.hota0 * r.loc_a0;
}

void clear_final_fields(ClearResult& r) {
  const double num_gt_ids = r.mt + r.ml + r.pt;
  r.mtr = r.mt / std::max(1.0, num_gt_ids);
  r.mlr = r.ml / std::max(1.0, num_gt_ids);
  r.ptr = r.pt / std::max(1.0, num_gt_ids);
  r.recall = r.tp / std::max(1.0, r.tp + r.fn);
  r.precision = r.tp / std::max(1.0, r.tp + r.fp);
  r.moda = (r.tp - r.fp) / std::max(1.0, r.tp + r.fn);
  r.mota = (r.tp - r.fp - r.idsw) / std::max(1.0, r.tp + r.fn);
  r.motp = r.motp_sum / std::max(1.0, r.tp);
  r.smota = (r.motp_sum - r.fp - r.idsw) / std::max(1.0, r.tp + r.fn);
  r.f1 = r.tp / std::max(1.0, r.tp + 0.5 * r.fn + 0.5 * r.fp);
  r.fp_per_frame = r.fp / std::max(1.0, r.frames);
  const double safe_log_idsw = r.idsw > 0 ? std::log10(r.idsw) : r.idsw;
  r.motal = (r.tp - r.fp - safe_log_idsw) / std::max(1.0, r.tp + r.fn);
}

void identity_final_fields(IdentityResult& r) {
  r.idr = r.idtp / std::max(1.0, r.idtp + r.idfn);
  r.idp = r.idtp / std::max(1.0, r.idtp + r.idfp);
  r.idf1 = r.idtp / std::max(1.0, r.idtp + 0.5 * r.idfp + 0.5 * r.idfn);
}

bool contains(const std::vector<int>& values, int v) {
  return std::find(values.begin(), values.end(), v) != values.end();
}

// Relabels ids to 0..n-1 in ascending order; returns n.
int relabel(std::vector<PreparedFrame>& frames, bool gt) {
  std::vector<int> unique;
  for (const PreparedFrame& f : frames) {
    const auto& ids = gt ? f.gt_ids : f.tracker_ids;
    unique.insert(unique.end(), ids.begin(), ids.end());
  }
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  for (PreparedFrame& f : frames) {
    auto& ids = gt ? f.gt_ids : f.tracker_ids;
    for (int& id : ids) {
      id = static_cast<int>(std::lower_bound(unique.begin(), unique.end(), id) - unique.begin());
    }
  }
  return static_cast<int>(unique.size());
}

}  // namespace

AlphaArray hota_alphas() {
  AlphaArray alphas{};
  for (int k = 0; k < kNumAlphas; ++k)
    alphas[static_cast<std::size_t>(k)] = 0.05 + k * 0.05;
  return alphas;
}

Expected<int> detect_first_class_id(const std::vector<SequenceInput>& sequences, bool& ambiguous) {
  std::string zero_at;
  std::string three_at;
  for (const SequenceInput& s : sequences) {
    for (const MotFrame& f : s.gt.frames) {
      for (std::size_t k = 0; k < f.classes.size(); ++k) {
        if (f.classes[k] == 0 && zero_at.empty()) zero_at = s.gt.source + ":" + std::to_string(f.lines[k]);
        if (f.classes[k] == 3 && three_at.empty()) three_at = s.gt.source + ":" + std::to_string(f.lines[k]);
      }
    }
  }
  ambiguous = zero_at.empty() && three_at.empty();
  if (!zero_at.empty() && !three_at.empty()) {
    return error(StatusCode::kInvalidArgument, "gt uses class 0 (" + zero_at + ") and class 3 (" + three_at +
                                                   "): not one numbering of ship/boat/vessel");
  }
  return zero_at.empty() ? 1 : 0;
}

ClassScheme mot_challenge_scheme(bool mot20) {
  ClassScheme scheme;
  scheme.mode = ClassMode::kMotChallenge;
  scheme.classes = {{"pedestrian", 1}};
  for (int id = 1; id <= 13; ++id)
    scheme.valid_file_ids.push_back(id);
  scheme.distractor_file_ids = {2, 7, 8, 12};  // person_on_vehicle, static_person, distractor, reflection
  if (mot20) scheme.distractor_file_ids.push_back(6);  // non_mot_vehicle
  return scheme;
}

ClassScheme usvtrack_scheme(int first_id, bool class_agnostic) {
  ClassScheme scheme;
  scheme.mode = class_agnostic ? ClassMode::kClassAgnostic : ClassMode::kPerClass;
  const EvalClass ship{"ship", first_id};
  const EvalClass boat{"boat", first_id + 1};
  const EvalClass vessel{"vessel", first_id + 2};
  if (class_agnostic) {
    scheme.classes = {{"all", -1}};
  } else {
    scheme.classes = {ship, boat, vessel};
  }
  scheme.valid_file_ids = {ship.file_id, boat.file_id, vessel.file_id};
  return scheme;
}

std::vector<double> box_iou_matrix(const std::vector<BoxTlwh>& gt, const std::vector<BoxTlwh>& tracker) {
  std::vector<double> iou;
  std::vector<double> area2;
  box_iou_matrix(gt, tracker, iou, area2);
  return iou;
}

void box_iou_matrix(const std::vector<BoxTlwh>& gt, const std::vector<BoxTlwh>& tracker,
                    std::vector<double>& iou, std::vector<double>& area2) {
  const std::size_t g = gt.size();
  const std::size_t t = tracker.size();
  iou.resize(g * t);
  area2.resize(t);
  for (std::size_t j = 0; j < t; ++j) {
    const BoxTlwh& b = tracker[j];
    area2[j] = ((b.left + b.width) - b.left) * ((b.top + b.height) - b.top);
  }
  for (std::size_t i = 0; i < g; ++i) {
    const BoxTlwh& a = gt[i];
    const double ax1 = a.left + a.width;
    const double ay1 = a.top + a.height;
    const double area1 = (ax1 - a.left) * (ay1 - a.top);
    for (std::size_t j = 0; j < t; ++j) {
      const BoxTlwh& b = tracker[j];
      const double bx1 = b.left + b.width;
      const double by1 = b.top + b.height;
      const double iw = std::max(std::min(ax1, bx1) - std::max(a.left, b.left), 0.0);
      const double ih = std::max(std::min(ay1, by1) - std::max(a.top, b.top), 0.0);
      double intersection = iw * ih;
      double uni = area1 + area2[j] - intersection;
      if (area1 <= kEps || area2[j] <= kEps || uni <= kEps) intersection = 0.0;
      if (uni <= kEps) uni = 1.0;
      iou[idx(i, j, t)] = intersection / uni;
    }
  }
}

Expected<PreparedSequence> prepare_sequence(const SequenceInput& input, const ClassScheme& scheme,
                                            std::size_t class_index, const EvalOptions& options,
                                            geometry::LinearSumAssignmentSolver& solver) {
  if (class_index >= scheme.classes.size()) {
    return error(StatusCode::kInvalidArgument, "class index out of range");
  }
  const int cls_id = scheme.classes[class_index].file_id;
  PreparedSequence out;
  out.name = input.name;
  const auto num_frames = static_cast<std::size_t>(input.num_frames);
  if (input.gt.frames.size() != num_frames || input.tracker.frames.size() != num_frames) {
    return error(StatusCode::kInvalidArgument, input.name + ": frame count differs from seqLength");
  }
  out.frames.resize(num_frames);
  geometry::Assignment assignment;
  std::vector<double> matching;
  std::vector<double> negated;
  std::vector<char> remove_tracker;
  std::vector<std::size_t> kept_gt;
  std::vector<std::size_t> kept_tracker;
  std::vector<double> similarity;
  std::vector<double> area_buffer;
  for (std::size_t t = 0; t < num_frames; ++t) {
    const MotFrame& gt = input.gt.frames[t];
    const MotFrame& tr = input.tracker.frames[t];
    const std::size_t g = gt.ids.size();
    const std::size_t n = tr.ids.size();
    if (scheme.mode == ClassMode::kMotChallenge && n > 0) {
      const auto max_it = std::max_element(tr.classes.begin(), tr.classes.end());
      if (*max_it > 1) {
        const auto k = static_cast<std::size_t>(max_it - tr.classes.begin());
        return error(StatusCode::kInvalidArgument,
                     input.tracker.source + ":" + std::to_string(tr.lines[k]) + ": tracker class " +
                         std::to_string(*max_it) +
                         " in MOT-challenge mode, which evaluates pedestrians (1) only");
      }
    }
    box_iou_matrix(gt.boxes, tr.boxes, similarity, area_buffer);
    remove_tracker.assign(n, 0);
    if (options.preprocessing && g > 0 && n > 0) {
      for (std::size_t i = 0; i < g; ++i) {
        if (!contains(scheme.valid_file_ids, gt.classes[i])) {
          return error(StatusCode::kInvalidArgument,
                       input.gt.source + ":" + std::to_string(gt.lines[i]) + ": gt class " +
                           std::to_string(gt.classes[i]) +
                           " is not a valid class (check the class numbering, or disable preprocessing)");
        }
      }
      if (!scheme.distractor_file_ids.empty()) {
        matching = similarity;
        for (double& s : matching) {
          if (s < 0.5 - kEps) s = 0.0;
        }
        solve_max(solver, negated, matching.data(), static_cast<int>(g), static_cast<int>(n), assignment);
        for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
          const auto r = static_cast<std::size_t>(assignment.row_indices[k]);
          const auto c = static_cast<std::size_t>(assignment.col_indices[k]);
          if (matching[idx(r, c, n)] > 0.0 + kEps && contains(scheme.distractor_file_ids, gt.classes[r])) {
            remove_tracker[c] = 1;
          }
        }
      }
    }
    if (scheme.mode == ClassMode::kPerClass) {
      if (n > 0 && !input.tracker.has_class_column) {
        return error(StatusCode::kInvalidArgument,
                     input.tracker.source + ":" + std::to_string(tr.lines[0]) +
                         ": per-class evaluation needs the class in field 8 of every tracker row (or use "
                         "--class-agnostic)");
      }
      for (std::size_t j = 0; j < n; ++j) {
        if (!contains(scheme.valid_file_ids, tr.classes[j])) {
          return error(StatusCode::kInvalidArgument,
                       input.tracker.source + ":" + std::to_string(tr.lines[j]) + ": tracker class " +
                           std::to_string(tr.classes[j]) + " is not ship, boat or vessel in this numbering");
        }
        if (tr.classes[j] != cls_id) remove_tracker[j] = 1;
      }
    }
    kept_gt.clear();
    for (std::size_t i = 0; i < g; ++i) {
      bool keep = gt.zero_marked[i] != 0;
      switch (scheme.mode) {
        case ClassMode::kMotChallenge:
          if (options.preprocessing) keep = keep && gt.classes[i] == cls_id;
          break;
        case ClassMode::kPerClass:
          keep = keep && gt.classes[i] == cls_id;
          break;
        case ClassMode::kClassAgnostic:
          if (options.preprocessing) keep = keep && contains(scheme.valid_file_ids, gt.classes[i]);
          break;
      }
      if (keep) kept_gt.push_back(i);
    }
    kept_tracker.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (remove_tracker[j] == 0) kept_tracker.push_back(j);
    }
    PreparedFrame& f = out.frames[t];
    f.gt_ids.reserve(kept_gt.size());
    for (std::size_t i : kept_gt)
      f.gt_ids.push_back(gt.ids[i]);
    f.tracker_ids.reserve(kept_tracker.size());
    for (std::size_t j : kept_tracker)
      f.tracker_ids.push_back(tr.ids[j]);
    f.similarity.resize(kept_gt.size() * kept_tracker.size());
    for (std::size_t a = 0; a < kept_gt.size(); ++a) {
      for (std::size_t b = 0; b < kept_tracker.size(); ++b) {
        f.similarity[idx(a, b, kept_tracker.size())] = similarity[idx(kept_gt[a], kept_tracker[b], n)];
      }
    }
    out.num_gt_dets += static_cast<int>(kept_gt.size());
    out.num_tracker_dets += static_cast<int>(kept_tracker.size());
  }
  out.num_gt_ids = relabel(out.frames, true);
  out.num_tracker_ids = relabel(out.frames, false);
  return out;
}

HotaResult evaluate_hota(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver) {
  HotaResult res;
  if (seq.num_tracker_dets == 0) {
    res.fn.fill(static_cast<double>(seq.num_gt_dets));
    res.loc_a.fill(1.0);
    res.loc_a0 = 1.0;
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.fp.fill(static_cast<double>(seq.num_tracker_dets));
    res.loc_a.fill(1.0);
    res.loc_a0 = 1.0;
    return res;
  }
  const auto G = static_cast<std::size_t>(seq.num_gt_ids);
  const auto T = static_cast<std::size_t>(seq.num_tracker_ids);
  std::vector<double> potential(G * T, 0.0);
  std::vector<double> gt_count(G, 0.0);
  std::vector<double> tr_count(T, 0.0);
  std::vector<double> row_sum;
  std::vector<double> col_sum;
  for (const PreparedFrame& f : seq.frames) {
    const std::size_t g = f.gt_ids.size();
    const std::size_t n = f.tracker_ids.size();
    if (g > 0 && n > 0) {
      row_sum.assign(g, 0.0);
      col_sum.assign(n, 0.0);
      for (std::size_t i = 0; i < g; ++i)
        row_sum[i] = numpy_pairwise_sum(&f.similarity[idx(i, 0, n)], n);
      if (n == 1) {
        col_sum[0] = numpy_pairwise_sum(f.similarity.data(), g);  // a single column is contiguous
      } else {
        for (std::size_t i = 0; i < g; ++i) {
          for (std::size_t j = 0; j < n; ++j)
            col_sum[j] += f.similarity[idx(i, j, n)];
        }
      }
      for (std::size_t i = 0; i < g; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
          const double s = f.similarity[idx(i, j, n)];
          const double denom = col_sum[j] + row_sum[i] - s;
          const double sim_iou = denom > 0.0 + kEps ? s / denom : 0.0;
          potential[idx(static_cast<std::size_t>(f.gt_ids[i]), static_cast<std::size_t>(f.tracker_ids[j]),
                        T)] += sim_iou;
        }
      }
    }
    for (int id : f.gt_ids)
      gt_count[static_cast<std::size_t>(id)] += 1.0;
    for (int id : f.tracker_ids)
      tr_count[static_cast<std::size_t>(id)] += 1.0;
  }
  std::vector<double> alignment(G * T);
  for (std::size_t i = 0; i < G; ++i) {
    for (std::size_t j = 0; j < T; ++j) {
      const double p = potential[idx(i, j, T)];
      alignment[idx(i, j, T)] = p / (gt_count[i] + tr_count[j] - p);
    }
  }
  // Match counts per alpha, kept only for (gt id, tracker id) pairs that matched at some alpha: a pair
  // matched at alpha k also matched at every lower alpha, so the pairs of alpha 0 are all there are.
  std::unordered_map<std::size_t, std::size_t> slot_of_pair;
  std::vector<std::size_t> pair_of_slot;
  std::vector<AlphaArray> slot_counts;
  const AlphaArray alphas = hota_alphas();
  std::vector<double> score;
  std::vector<double> negated;
  geometry::Assignment assignment;
  for (const PreparedFrame& f : seq.frames) {
    const std::size_t g = f.gt_ids.size();
    const std::size_t n = f.tracker_ids.size();
    if (g == 0) {
      for (double& fp : res.fp)
        fp += static_cast<double>(n);
      continue;
    }
    if (n == 0) {
      for (double& fn : res.fn)
        fn += static_cast<double>(g);
      continue;
    }
    score.resize(g * n);
    for (std::size_t i = 0; i < g; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        score[idx(i, j, n)] = alignment[idx(static_cast<std::size_t>(f.gt_ids[i]),
                                            static_cast<std::size_t>(f.tracker_ids[j]), T)] *
                              f.similarity[idx(i, j, n)];
      }
    }
    solve_max(solver, negated, score.data(), static_cast<int>(g), static_cast<int>(n), assignment);
    for (int a = 0; a < kNumAlphas; ++a) {
      const double threshold = alphas[static_cast<std::size_t>(a)] - kEps;
      double num_matches = 0;
      double loc_sum = 0.0;
      for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
        const auto r = static_cast<std::size_t>(assignment.row_indices[k]);
        const auto c = static_cast<std::size_t>(assignment.col_indices[k]);
        const double s = f.similarity[idx(r, c, n)];
        if (s >= threshold) {
          num_matches += 1;
          loc_sum += s;
          const std::size_t pair =
              idx(static_cast<std::size_t>(f.gt_ids[r]), static_cast<std::size_t>(f.tracker_ids[c]), T);
          auto [it, inserted] = slot_of_pair.emplace(pair, pair_of_slot.size());
          if (inserted) {
            pair_of_slot.push_back(pair);
            slot_counts.emplace_back();
            slot_counts.back().fill(0.0);
          }
          slot_counts[it->second][static_cast<std::size_t>(a)] += 1.0;
        }
      }
      res.tp[a] += num_matches;
      res.fn[a] += static_cast<double>(g) - num_matches;
      res.fp[a] += static_cast<double>(n) - num_matches;
      if (num_matches > 0) res.loc_a[a] += loc_sum;
    }
  }
  // AssA/AssRe/AssPr: np.sum over the dense G x T products, summed in numpy's pairwise order.
  std::vector<std::size_t> order(pair_of_slot.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t x, std::size_t y) { return pair_of_slot[x] < pair_of_slot[y]; });
  std::vector<SparseEntry> ass_a_terms, ass_re_terms, ass_pr_terms;
  for (int a = 0; a < kNumAlphas; ++a) {
    ass_a_terms.clear();
    ass_re_terms.clear();
    ass_pr_terms.clear();
    for (std::size_t slot : order) {
      const double m = slot_counts[slot][static_cast<std::size_t>(a)];
      if (m == 0.0) continue;
      const std::size_t pair = pair_of_slot[slot];
      const std::size_t i = pair / T;
      const std::size_t j = pair % T;
      ass_a_terms.emplace_back(pair, m * (m / std::max(1.0, gt_count[i] + tr_count[j] - m)));
      ass_re_terms.emplace_back(pair, m * (m / std::max(1.0, gt_count[i])));
      ass_pr_terms.emplace_back(pair, m * (m / std::max(1.0, tr_count[j])));
    }
    const double tp_div = std::max(1.0, res.tp[a]);
    res.ass_a[a] = sparse_pairwise_sum(ass_a_terms.data(), ass_a_terms.size(), 0, G * T) / tp_div;
    res.ass_re[a] = sparse_pairwise_sum(ass_re_terms.data(), ass_re_terms.size(), 0, G * T) / tp_div;
    res.ass_pr[a] = sparse_pairwise_sum(ass_pr_terms.data(), ass_pr_terms.size(), 0, G * T) / tp_div;
  }
  for (int a = 0; a < kNumAlphas; ++a)
    res.loc_a[a] = std::max(1e-10, res.loc_a[a]) / std::max(1e-10, res.tp[a]);
  hota_final_fields(res);
  return res;
}

ClearResult evaluate_clear(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver) {
  constexpr double kThreshold = 0.5;
  constexpr double kContinuationBonus = 1000.0;
  ClearResult res;
  if (seq.num_tracker_dets == 0) {
    res.fn = seq.num_gt_dets;
    res.ml = seq.num_gt_ids;
    res.mlr = 1.0;
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.fp = seq.num_tracker_dets;
    res.mlr = 1.0;
    return res;
  }
  const auto G = static_cast<std::size_t>(seq.num_gt_ids);
  std::vector<double> gt_count(G, 0.0);
  std::vector<double> matched_count(G, 0.0);
  std::vector<double> frag_count(G, 0.0);
  std::vector<int> prev_tracker(G, -1);           // last tracker id each gt was matched to (-1: none yet)
  std::vector<int> prev_timestep_tracker(G, -1);  // tracker id matched in the previous evaluated frame
  std::vector<int> was_tracked(G, 0);
  std::vector<double> score;
  std::vector<double> negated;
  geometry::Assignment assignment;
  std::vector<std::size_t> match_rows;
  std::vector<std::size_t> match_cols;
  for (const PreparedFrame& f : seq.frames) {
    const std::size_t g = f.gt_ids.size();
    const std::size_t n = f.tracker_ids.size();
    if (g == 0) {
      res.fp += static_cast<double>(n);
      continue;
    }
    if (n == 0) {
      res.fn += static_cast<double>(g);
      for (int id : f.gt_ids)
        gt_count[static_cast<std::size_t>(id)] += 1.0;
      continue;
    }
    score.resize(g * n);
    for (std::size_t i = 0; i < g; ++i) {
      const int prev = prev_timestep_tracker[static_cast<std::size_t>(f.gt_ids[i])];
      for (std::size_t j = 0; j < n; ++j) {
        const double s = f.similarity[idx(i, j, n)];
        const double bonus = (prev >= 0 && f.tracker_ids[j] == prev) ? kContinuationBonus : 0.0;
        score[idx(i, j, n)] = s < kThreshold - kEps ? 0.0 : bonus + s;
      }
    }
    solve_max(solver, negated, score.data(), static_cast<int>(g), static_cast<int>(n), assignment);
    match_rows.clear();
    match_cols.clear();
    for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
      const auto r = static_cast<std::size_t>(assignment.row_indices[k]);
      const auto c = static_cast<std::size_t>(assignment.col_indices[k]);
      if (score[idx(r, c, n)] > 0.0 + kEps) {
        match_rows.push_back(r);
        match_cols.push_back(c);
      }
    }
    for (std::size_t k = 0; k < match_rows.size(); ++k) {
      const auto gid = static_cast<std::size_t>(f.gt_ids[match_rows[k]]);
      const int tid = f.tracker_ids[match_cols[k]];
      if (prev_tracker[gid] >= 0 && prev_tracker[gid] != tid) res.idsw += 1;
    }
    for (int id : f.gt_ids)
      gt_count[static_cast<std::size_t>(id)] += 1.0;
    for (std::size_t k = 0; k < match_rows.size(); ++k) {
      matched_count[static_cast<std::size_t>(f.gt_ids[match_rows[k]])] += 1.0;
    }
    for (std::size_t k = 0; k < G; ++k)
      was_tracked[k] = prev_timestep_tracker[k] >= 0 ? 1 : 0;
    std::fill(prev_timestep_tracker.begin(), prev_timestep_tracker.end(), -1);
    for (std::size_t k = 0; k < match_rows.size(); ++k) {
      const auto gid = static_cast<std::size_t>(f.gt_ids[match_rows[k]]);
      const int tid = f.tracker_ids[match_cols[k]];
      prev_tracker[gid] = tid;
      prev_timestep_tracker[gid] = tid;
    }
    for (std::size_t k = 0; k < G; ++k) {
      if (was_tracked[k] == 0 && prev_timestep_tracker[k] >= 0) frag_count[k] += 1.0;
    }
    const auto num_matches = static_cast<double>(match_rows.size());
    res.tp += num_matches;
    res.fn += static_cast<double>(g) - num_matches;
    res.fp += static_cast<double>(n) - num_matches;
    if (!match_rows.empty()) {
      double sum = 0.0;
      for (std::size_t k = 0; k < match_rows.size(); ++k)
        sum += f.similarity[idx(match_rows[k], match_cols[k], n)];
      res.motp_sum += sum;
    }
  }
  double mt = 0;
  double pt_or_mt = 0;
  for (std::size_t k = 0; k < G; ++k) {
    if (gt_count[k] > 0) {
      const double ratio = matched_count[k] / gt_count[k];
      if (ratio > 0.8) mt += 1;
      if (ratio >= 0.2) pt_or_mt += 1;
    }
    if (frag_count[k] > 0) res.frag += frag_count[k] - 1.0;
  }
  res.mt = mt;
  res.pt = pt_or_mt - mt;
  res.ml = static_cast<double>(G) - res.mt - res.pt;
  res.frames = static_cast<double>(seq.frames.size());
  clear_final_fields(res);
  return res;
}

IdentityResult evaluate_identity(const PreparedSequence& seq, geometry::LinearSumAssignmentSolver& solver) {
  constexpr double kThreshold = 0.5;
  IdentityResult res;
  if (seq.num_tracker_dets == 0) {
    res.idfn = seq.num_gt_dets;
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.idfp = seq.num_tracker_dets;
    return res;
  }
  const auto G = static_cast<std::size_t>(seq.num_gt_ids);
  const auto T = static_cast<std::size_t>(seq.num_tracker_ids);
  std::vector<double> potential(G * T, 0.0);
  double total_gt = 0;
  double total_tracker = 0;
  for (const PreparedFrame& f : seq.frames) {
    const std::size_t n = f.tracker_ids.size();
    for (std::size_t i = 0; i < f.gt_ids.size(); ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        if (f.similarity[idx(i, j, n)] >= kThreshold) {
          potential[idx(static_cast<std::size_t>(f.gt_ids[i]), static_cast<std::size_t>(f.tracker_ids[j]),
                        T)] += 1.0;
        }
      }
    }
    total_gt += static_cast<double>(f.gt_ids.size());
    total_tracker += static_cast<double>(n);
  }
  // TrackEval solves the (G+T)^2 matrix of FN+FP costs; its optimum is the matching of gt to tracker ids with
  // the most co-occurrences, whose value (and so IDTP/IDFN/IDFP) is the same for every optimal solution.
  std::vector<double> negated;
  geometry::Assignment assignment;
  solve_max(solver, negated, potential.data(), static_cast<int>(G), static_cast<int>(T), assignment);
  double idtp = 0;
  for (std::size_t k = 0; k < assignment.row_indices.size(); ++k) {
    idtp += potential[idx(static_cast<std::size_t>(assignment.row_indices[k]),
                          static_cast<std::size_t>(assignment.col_indices[k]), T)];
  }
  res.idtp = idtp;
  res.idfn = total_gt - idtp;
  res.idfp = total_tracker - idtp;
  identity_final_fields(res);
  return res;
}

CountResult evaluate_count(const PreparedSequence& seq) {
  CountResult res;
  res.dets = seq.num_tracker_dets;
  res.gt_dets = seq.num_gt_dets;
  res.ids = seq.num_tracker_ids;
  res.gt_ids = seq.num_gt_ids;
  return res;
}

MetricSet combine_sequences(const std::vector<MetricSet>& parts) {
  MetricSet out;
  HotaResult& h = out.hota;
  AlphaArray ass_a_sum{}, ass_re_sum{}, ass_pr_sum{}, loc_sum{};
  for (const MetricSet& p : parts) {
    for (int a = 0; a < kNumAlphas; ++a) {
      h.tp[a] += p.hota.tp[a];
      h.fn[a] += p.hota.fn[a];
      h.fp[a] += p.hota.fp[a];
      ass_a_sum[a] += p.hota.ass_a[a] * p.hota.tp[a];
      ass_re_sum[a] += p.hota.ass_re[a] * p.hota.tp[a];
      ass_pr_sum[a] += p.hota.ass_pr[a] * p.hota.tp[a];
      loc_sum[a] += p.hota.loc_a[a] * p.hota.tp[a];
    }
  }
  for (int a = 0; a < kNumAlphas; ++a) {
    h.ass_a[a] = ass_a_sum[a] / std::max(1.0, h.tp[a]);
    h.ass_re[a] = ass_re_sum[a] / std::max(1.0, h.tp[a]);
    h.ass_pr[a] = ass_pr_sum[a] / std::max(1.0, h.tp[a]);
    h.loc_a[a] = std::max(1e-10, loc_sum[a]) / std::max(1e-10, h.tp[a]);
  }
  hota_final_fields(h);

  ClearResult& c = out.clear;
  IdentityResult& id = out.identity;
  for (const MetricSet& p : parts) {
    c.tp += p.clear.tp;
    c.fn += p.clear.fn;
    c.fp += p.clear.fp;
    c.idsw += p.clear.idsw;
    c.mt += p.clear.mt;
    c.pt += p.clear.pt;
    c.ml += p.clear.ml;
    c.frag += p.clear.frag;
    c.frames += p.clear.frames;
    c.motp_sum += p.clear.motp_sum;
    id.idtp += p.identity.idtp;
    id.idfn += p.identity.idfn;
    id.idfp += p.identity.idfp;
    out.count.dets += p.count.dets;
    out.count.gt_dets += p.count.gt_dets;
    out.count.ids += p.count.ids;
    out.count.gt_ids += p.count.gt_ids;
  }
  clear_final_fields(c);
  identity_final_fields(id);
  return out;
}

MetricSet combine_classes_det_averaged(const std::vector<MetricSet>& classes) {
  return combine_sequences(classes);
}

MetricSet combine_classes_class_averaged(const std::vector<MetricSet>& classes) {
  MetricSet out;
  if (classes.empty()) return out;
  const auto n = static_cast<double>(classes.size());
  auto mean = [&](auto getter) {
    double sum = 0.0;
    for (const MetricSet& m : classes)
      sum += getter(m);
    return sum / n;
  };
  HotaResult& h = out.hota;
  for (int a = 0; a < kNumAlphas; ++a) {
    for (const MetricSet& m : classes) {
      h.tp[a] += m.hota.tp[a];
      h.fn[a] += m.hota.fn[a];
      h.fp[a] += m.hota.fp[a];
    }
    h.hota[a] = mean([a](const MetricSet& m) { return m.hota.hota[a]; });
    h.det_a[a] = mean([a](const MetricSet& m) { return m.hota.det_a[a]; });
    h.ass_a[a] = mean([a](const MetricSet& m) { return m.hota.ass_a[a]; });
    h.det_re[a] = mean([a](const MetricSet& m) { return m.hota.det_re[a]; });
    h.det_pr[a] = mean([a](const MetricSet& m) { return m.hota.det_pr[a]; });
    h.ass_re[a] = mean([a](const MetricSet& m) { return m.hota.ass_re[a]; });
    h.ass_pr[a] = mean([a](const MetricSet& m) { return m.hota.ass_pr[a]; });
    h.loc_a[a] = mean([a](const MetricSet& m) { return m.hota.loc_a[a]; });
    h.owta[a] = mean([a](const MetricSet& m) { return m.hota.owta[a]; });
  }
  h.hota0 = mean([](const MetricSet& m) { return m.hota.hota0; });
  h.loc_a0 = mean([](const MetricSet& m) { return m.hota.loc_a0; });
  h.hota_loc_a0 = mean([](const MetricSet& m) { return m.hota.hota_loc_a0; });

  ClearResult& c = out.clear;
  for (const MetricSet& m : classes) {
    c.tp += m.clear.tp;
    c.fn += m.clear.fn;
    c.fp += m.clear.fp;
    c.idsw += m.clear.idsw;
    c.mt += m.clear.mt;
    c.pt += m.clear.pt;
    c.ml += m.clear.ml;
    c.frag += m.clear.frag;
    c.frames += m.clear.frames;
  }
  c.mota = mean([](const MetricSet& m) { return m.clear.mota; });
  c.motp = mean([](const MetricSet& m) { return m.clear.motp; });
  c.moda = mean([](const MetricSet& m) { return m.clear.moda; });
  c.recall = mean([](const MetricSet& m) { return m.clear.recall; });
  c.precision = mean([](const MetricSet& m) { return m.clear.precision; });
  c.mtr = mean([](const MetricSet& m) { return m.clear.mtr; });
  c.ptr = mean([](const MetricSet& m) { return m.clear.ptr; });
  c.mlr = mean([](const MetricSet& m) { return m.clear.mlr; });
  c.smota = mean([](const MetricSet& m) { return m.clear.smota; });
  c.f1 = mean([](const MetricSet& m) { return m.clear.f1; });
  c.fp_per_frame = mean([](const MetricSet& m) { return m.clear.fp_per_frame; });
  c.motal = mean([](const MetricSet& m) { return m.clear.motal; });
  c.motp_sum = mean([](const MetricSet& m) { return m.clear.motp_sum; });

  IdentityResult& id = out.identity;
  for (const MetricSet& m : classes) {
    id.idtp += m.identity.idtp;
    id.idfn += m.identity.idfn;
    id.idfp += m.identity.idfp;
    out.count.dets += m.count.dets;
    out.count.gt_dets += m.count.gt_dets;
    out.count.ids += m.count.ids;
    out.count.gt_ids += m.count.gt_ids;
  }
  id.idf1 = mean([](const MetricSet& m) { return m.identity.idf1; });
  id.idr = mean([](const MetricSet& m) { return m.identity.idr; });
  id.idp = mean([](const MetricSet& m) { return m.identity.idp; });
  return out;
}

Expected<EvaluationResult> evaluate(const std::vector<SequenceInput>& sequences, const ClassScheme& scheme,
                                    const EvalOptions& options) {
  if (scheme.classes.empty()) return error(StatusCode::kInvalidArgument, "no classes to evaluate");
  std::vector<const SequenceInput*> ordered;
  for (const SequenceInput& s : sequences)
    ordered.push_back(&s);
  std::sort(ordered.begin(), ordered.end(),
            [](const SequenceInput* a, const SequenceInput* b) { return a->name < b->name; });
  EvaluationResult result;
  for (const SequenceInput* s : ordered)
    result.sequences.push_back(s->name);
  result.classes.resize(scheme.classes.size());
  geometry::LinearSumAssignmentSolver solver;
  for (std::size_t c = 0; c < scheme.classes.size(); ++c) {
    ClassResult& cr = result.classes[c];
    cr.name = scheme.classes[c].name;
    for (const SequenceInput* s : ordered) {
      auto prepared = prepare_sequence(*s, scheme, c, options, solver);
      if (!prepared) return prepared.status();
      MetricSet m;
      m.hota = evaluate_hota(*prepared, solver);
      m.clear = evaluate_clear(*prepared, solver);
      m.identity = evaluate_identity(*prepared, solver);
      m.count = evaluate_count(*prepared);
      cr.per_sequence.push_back(m);
    }
    cr.combined = combine_sequences(cr.per_sequence);
  }
  if (scheme.classes.size() > 1) {
    std::vector<MetricSet> per_class;
    for (const ClassResult& cr : result.classes)
      per_class.push_back(cr.combined);
    result.has_class_combinations = true;
    result.class_averaged = combine_classes_class_averaged(per_class);
    result.detection_averaged = combine_classes_det_averaged(per_class);
  }
  return result;
}

namespace {
double mean_of(const AlphaArray& a) {
  // np.mean over 19 values: pairwise sum (19 >= 8) divided by the count.
  return numpy_pairwise_sum(a.data(), a.size()) / static_cast<double>(a.size());
}
}  // namespace

std::vector<NamedValue> summary_fields(const MetricSet& m) {
  const HotaResult& h = m.hota;
  const ClearResult& c = m.clear;
  const IdentityResult& i = m.identity;
  return {
      {"HOTA", mean_of(h.hota)},
      {"DetA", mean_of(h.det_a)},
      {"AssA", mean_of(h.ass_a)},
      {"DetRe", mean_of(h.det_re)},
      {"DetPr", mean_of(h.det_pr)},
      {"AssRe", mean_of(h.ass_re)},
      {"AssPr", mean_of(h.ass_pr)},
      {"LocA", mean_of(h.loc_a)},
      {"OWTA", mean_of(h.owta)},
      {"HOTA(0)", h.hota0},
      {"LocA(0)", h.loc_a0},
      {"HOTALocA(0)", h.hota_loc_a0},
      {"MOTA", c.mota},
      {"MOTP", c.motp},
      {"MODA", c.moda},
      {"CLR_Re", c.recall},
      {"CLR_Pr", c.precision},
      {"MTR", c.mtr},
      {"PTR", c.ptr},
      {"MLR", c.mlr},
      {"sMOTA", c.smota},
      {"CLR_F1", c.f1},
      {"FP_per_frame", c.fp_per_frame},
      {"MOTAL", c.motal},
      {"MOTP_sum", c.motp_sum},
      {"CLR_TP", c.tp},
      {"CLR_FN", c.fn},
      {"CLR_FP", c.fp},
      {"IDSW", c.idsw},
      {"MT", c.mt},
      {"PT", c.pt},
      {"ML", c.ml},
      {"Frag", c.frag},
      {"CLR_Frames", c.frames},
      {"IDF1", i.idf1},
      {"IDR", i.idr},
      {"IDP", i.idp},
      {"IDTP", i.idtp},
      {"IDFN", i.idfn},
      {"IDFP", i.idfp},
      {"Dets", m.count.dets},
      {"GT_Dets", m.count.gt_dets},
      {"IDs", m.count.ids},
      {"GT_IDs", m.count.gt_ids},
  };
}

}  // namespace usvt::eval
