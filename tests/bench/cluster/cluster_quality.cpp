// Cluster quality sweep: purity and completeness per class against per-point instance labels, over a grid of
// eps / min_points, on simulator output (--dataset ROOT, reads ROOT/radar/<seq>/*.csv) or on labelled
// synthetic scans (--synthetic N). Writes the sweep as CSV and a PNG plot of F = 2PC / (P + C) against eps.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "synthetic_scan.hpp"
#include "usvt/cluster/clusterer.hpp"
#include "usvt/dataset/radar_csv.hpp"

namespace {

namespace fs = std::filesystem;
constexpr int kClasses = 3;
const char* const kClassNames[kClasses] = {"ship", "boat", "vessel"};

struct Quality {
  double purity[kClasses + 1] = {};  // last: all classes
  double completeness[kClasses + 1] = {};
  double clutter_clusters_per_scan = 0.0;  // clusters whose majority is unlabelled clutter
};

struct Tally {
  double pure[kClasses + 1] = {}, clustered[kClasses + 1] = {};
  double complete_sum[kClasses + 1] = {}, instances[kClasses + 1] = {};
  double clutter_clusters = 0.0, scans = 0.0;
};

void score_scan(const std::vector<usvt::RadarPoint>& pts, const std::vector<int>& labels, Tally& t) {
  std::map<int, std::map<int, int>> by_cluster;   // cluster -> instance -> count
  std::map<int, std::map<int, int>> by_instance;  // instance -> cluster -> count
  std::map<int, int> instance_size, instance_class;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int inst = pts[i].instance;
    if (labels[i] >= 0) ++by_cluster[labels[i]][inst];
    if (inst >= 0 && pts[i].label >= 0 && pts[i].label < kClasses) {
      ++instance_size[inst];
      instance_class[inst] = pts[i].label;
      if (labels[i] >= 0) ++by_instance[inst][labels[i]];
    }
  }
  for (const auto& [cluster, counts] : by_cluster) {
    int best_inst = -1, best = 0, total = 0;
    for (const auto& [inst, n] : counts) {
      total += n;
      if (n > best) best = n, best_inst = inst;
    }
    if (best_inst < 0 || instance_class.count(best_inst) == 0) {
      t.clutter_clusters += 1.0;
      continue;
    }
    const int cls = instance_class[best_inst];
    for (const int k : {cls, kClasses}) {
      t.pure[k] += best;
      t.clustered[k] += total;
    }
  }
  for (const auto& [inst, size] : instance_size) {
    int best = 0;
    for (const auto& [cluster, n] : by_instance[inst])
      best = std::max(best, n);
    for (const int k : {instance_class[inst], kClasses}) {
      t.complete_sum[k] += static_cast<double>(best) / size;
      t.instances[k] += 1.0;
    }
  }
  t.scans += 1.0;
}

Quality finish(const Tally& t) {
  Quality q;
  for (int k = 0; k <= kClasses; ++k) {
    q.purity[k] = t.clustered[k] > 0 ? t.pure[k] / t.clustered[k] : 0.0;
    q.completeness[k] = t.instances[k] > 0 ? t.complete_sum[k] / t.instances[k] : 0.0;
  }
  q.clutter_clusters_per_scan = t.scans > 0 ? t.clutter_clusters / t.scans : 0.0;
  return q;
}

double f_score(const Quality& q) {
  const double p = q.purity[kClasses], c = q.completeness[kClasses];
  return p + c > 0 ? 2 * p * c / (p + c) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cluster quality sweep (purity / completeness per class)"};
  std::string dataset, csv_out = "cluster_quality.csv", png_out = "cluster_quality.png";
  int synthetic = 0;
  std::size_t max_scans = 400;
  app.add_option("--dataset", dataset,
                 "dataset root with radar/<seq>/*.csv carrying label and instance columns");
  app.add_option("--synthetic", synthetic, "number of labelled synthetic scans instead of a dataset");
  app.add_option("--max-scans", max_scans, "at most this many scans from the dataset");
  app.add_option("--csv", csv_out, "sweep table");
  app.add_option("--plot", png_out, "PNG plot");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::vector<usvt::RadarPoint>> scans;
  if (!dataset.empty()) {
    std::vector<fs::path> files;
    for (const auto& seq : fs::directory_iterator(fs::path(dataset) / "radar")) {
      if (!seq.is_directory()) continue;
      for (const auto& f : fs::directory_iterator(seq.path())) {
        if (f.path().extension() == ".csv") files.push_back(f.path());
      }
    }
    std::sort(files.begin(), files.end());
    const std::size_t step = std::max<std::size_t>(1, files.size() / std::max<std::size_t>(1, max_scans));
    for (std::size_t i = 0; i < files.size() && scans.size() < max_scans; i += step) {
      auto scan = usvt::dataset::read_radar_csv(files[i].string());
      if (!scan) {
        std::fprintf(stderr, "%s\n", scan.status().to_string().c_str());
        return 1;
      }
      scans.push_back(std::move(scan->points));
    }
  } else {
    for (int s = 0; s < std::max(1, synthetic); ++s) {
      scans.push_back(
          usvt::cluster::bench::synthetic_scan(1000 + static_cast<std::uint64_t>(s), 12, 40, 300));
    }
  }
  if (scans.empty()) {
    std::fprintf(stderr, "no scans\n");
    return 1;
  }

  const std::vector<double> eps_values = {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0};
  const std::vector<std::size_t> min_values = {2, 3, 5, 8};
  std::FILE* out = std::fopen(csv_out.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "%s: cannot write\n", csv_out.c_str());
    return 1;
  }
  std::fprintf(out, "eps,min_points,purity,completeness,f,clutter_clusters_per_scan");
  for (const char* name : kClassNames)
    std::fprintf(out, ",purity_%s,completeness_%s", name, name);
  std::fprintf(out, "\n");
  std::map<std::size_t, std::vector<double>> curves;
  double best_f = -1.0, best_eps = 0.0;
  std::size_t best_min = 0;
  for (const std::size_t m : min_values) {
    for (const double eps : eps_values) {
      usvt::cluster::ClusterConfig cfg;
      cfg.dbscan = {eps, m};
      cfg.features.weight_z = 0.5;
      usvt::cluster::Clusterer clusterer(cfg);
      Tally tally;
      for (const auto& pts : scans)
        score_scan(pts, clusterer.cluster_points(pts).labels, tally);
      const Quality q = finish(tally);
      const double f = f_score(q);
      curves[m].push_back(f);
      if (f > best_f) best_f = f, best_eps = eps, best_min = m;
      std::fprintf(out, "%.2f,%zu,%.4f,%.4f,%.4f,%.2f", eps, m, q.purity[kClasses], q.completeness[kClasses],
                   f, q.clutter_clusters_per_scan);
      for (int k = 0; k < kClasses; ++k)
        std::fprintf(out, ",%.4f,%.4f", q.purity[k], q.completeness[k]);
      std::fprintf(out, "\n");
    }
  }
  std::fclose(out);

  // Plot: F against eps, one line per min_points.
  const int w = 900, h = 520, left = 80, right = 200, top = 40, bottom = 70;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double eps_max = eps_values.back();
  auto px = [&](double eps) { return left + static_cast<int>((w - left - right) * eps / eps_max); };
  auto py = [&](double f) { return h - bottom - static_cast<int>((h - top - bottom) * f); };
  cv::line(img, {left, h - bottom}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, {left, h - bottom}, {left, top}, cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 10; ++i) {
    const double f = i / 10.0;
    cv::line(img, {left - 4, py(f)}, {left, py(f)}, cv::Scalar(0, 0, 0), 1);
    cv::line(img, {left + 1, py(f)}, {w - right, py(f)}, cv::Scalar(230, 230, 230), 1);
    cv::putText(img, cv::format("%.1f", f), {left - 40, py(f) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0},
                1);
  }
  for (int e = 0; e <= static_cast<int>(eps_max); ++e) {
    cv::line(img, {px(e), h - bottom}, {px(e), h - bottom + 4}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, std::to_string(e), {px(e) - 5, h - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                {0, 0, 0}, 1);
  }
  cv::putText(img, "eps [m] (weighted x, y, 0.5 z)", {left + 200, h - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
              {0, 0, 0}, 1);
  cv::putText(img, "F = 2PC/(P+C)", {10, top - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1);
  const cv::Scalar colours[] = {{200, 60, 40}, {40, 150, 40}, {30, 30, 200}, {150, 40, 150}};
  int legend_y = top + 20, ci = 0;
  for (const auto& [m, fs_values] : curves) {
    const cv::Scalar colour = colours[ci++ % 4];
    for (std::size_t i = 0; i + 1 < fs_values.size(); ++i) {
      cv::line(img, {px(eps_values[i]), py(fs_values[i])}, {px(eps_values[i + 1]), py(fs_values[i + 1])},
               colour, 2, cv::LINE_AA);
    }
    for (std::size_t i = 0; i < fs_values.size(); ++i)
      cv::circle(img, {px(eps_values[i]), py(fs_values[i])}, 3, colour, -1);
    cv::line(img, {w - right + 20, legend_y}, {w - right + 50, legend_y}, colour, 2);
    cv::putText(img, "min_points " + std::to_string(m), {w - right + 58, legend_y + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1);
    legend_y += 24;
  }
  cv::putText(img, cv::format("%zu scans", scans.size()), {w - right + 20, legend_y + 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1);
  if (!cv::imwrite(png_out, img)) {
    std::fprintf(stderr, "%s: cannot write\n", png_out.c_str());
    return 1;
  }
  std::printf("%zu scans; best F %.4f at eps %.2f, min_points %zu; table %s, plot %s\n", scans.size(), best_f,
              best_eps, best_min, csv_out.c_str(), png_out.c_str());
  return 0;
}
