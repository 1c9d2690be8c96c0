#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/radar_csv.hpp"
#include "usvt/viz/radar_uv.hpp"
#include "usvt/viz/render.hpp"

namespace fs = std::filesystem;

namespace {

bool same_colour(const cv::Vec3b& pixel, const cv::Scalar& colour, int tolerance = 2) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(pixel[c] - static_cast<int>(std::lround(colour[c]))) > tolerance) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("a drawn box colours its edge pixels with the id's colour", "[viz]") {
  cv::Mat image(200, 300, CV_8UC3, cv::Scalar(0, 0, 0));
  const usvt::viz::RenderStyle style;
  usvt::viz::draw_boxes(image, {{{100.0, 80.0, 60.0, 40.0}, 5, 1}}, style);
  const cv::Scalar colour = usvt::viz::id_colour(5);
  CHECK(same_colour(image.at<cv::Vec3b>(100, 100), colour));               // left edge
  CHECK(same_colour(image.at<cv::Vec3b>(120, 160), colour));               // right edge
  CHECK(same_colour(image.at<cv::Vec3b>(100, 130), cv::Scalar(0, 0, 0)));  // inside stays empty
  CHECK(same_colour(image.at<cv::Vec3b>(70, 101), colour, 60));            // label background above the box

  SECTION("scale maps full-resolution boxes onto a smaller image") {
    cv::Mat half(100, 150, CV_8UC3, cv::Scalar(0, 0, 0));
    usvt::viz::draw_boxes(half, {{{100.0, 80.0, 60.0, 40.0}, 5, -1}}, style, 0.5);
    CHECK(same_colour(half.at<cv::Vec3b>(50, 50), colour));
  }
}

TEST_CASE("radar points are drawn with range colour and power radius, invalid ones skipped", "[viz]") {
  cv::Mat image(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  usvt::viz::RenderStyle style;
  usvt::RadarPoint near_point;
  near_point.u_px = 20;
  near_point.v_px = 20;
  near_point.range_m = 0.0F;
  near_point.power_db = 30.0F;
  near_point.flags = usvt::kPointHasUv;
  usvt::RadarPoint far_point = near_point;
  far_point.u_px = 70;
  far_point.range_m = 200.0F;
  far_point.power_db = 0.0F;
  usvt::RadarPoint hidden = near_point;
  hidden.u_px = 50;
  hidden.v_px = 80;
  hidden.flags = usvt::kPointHasUv | usvt::kPointBehindCamera;
  CHECK(usvt::viz::draw_radar_points(image, {near_point, far_point, hidden}, style) == 2);
  CHECK(same_colour(image.at<cv::Vec3b>(20, 20), cv::Scalar(128, 0, 0), 3));  // dark blue at 0 m (jet)
  CHECK(same_colour(image.at<cv::Vec3b>(20, 70), cv::Scalar(0, 0, 128), 3));  // dark red at max range
  CHECK(same_colour(image.at<cv::Vec3b>(20, 26), cv::Scalar(128, 0, 0), 3));  // strong: radius 8
  CHECK(same_colour(image.at<cv::Vec3b>(20, 76), cv::Scalar(0, 0, 0)));       // weak: radius 2
  CHECK(same_colour(image.at<cv::Vec3b>(80, 50), cv::Scalar(0, 0, 0)));       // behind the camera
  CHECK(usvt::viz::power_radius(-10.0, style) == style.min_radius_px);
  CHECK(usvt::viz::power_radius(99.0, style) == style.max_radius_px);
}

TEST_CASE("bird's-eye view places a track on its supporting cluster", "[viz]") {
  usvt::RadarCluster cluster;
  cluster.centroid_x_m = 100.0;
  cluster.centroid_y_m = 0.0;
  cluster.image_box = {110.0, 110.0, 20.0, 20.0};
  cluster.flags = usvt::kClusterImageBoxValid;
  usvt::RadarCluster elsewhere = cluster;
  elsewhere.image_box = {500.0, 500.0, 20.0, 20.0};
  const auto placed = usvt::viz::place_tracks({{{100.0, 100.0, 50.0, 50.0}, 3, 0}, {{0, 0, 10, 10}, 4, 0}},
                                              {elsewhere, cluster});
  REQUIRE(placed.size() == 1);
  CHECK(placed[0].id == 3);
  CHECK(placed[0].x_m == 100.0);
  usvt::viz::BevStyle style;
  style.width_px = 200;
  style.height_px = 220;
  const cv::Mat bev = usvt::viz::render_bev({}, {}, {cluster}, placed, style);
  REQUIRE(bev.size() == cv::Size(200, 220));
  // 1 px/m: the track ring of radius 7 around (100, 210 - 100).
  CHECK(same_colour(bev.at<cv::Vec3b>(110, 107), usvt::viz::id_colour(3), 40));
  SECTION("placed where the tracker's radar position puts them, with their speed") {
    usvt::dataset::TrackRadarRow own;
    own.frame = 1;
    own.id = 3;
    own.x_m = 60.0;
    own.y_m = -5.0;
    own.world.valid = true;
    own.world.speed_mps = 2.5;
    usvt::dataset::TrackRadarRow unknown = own;
    unknown.id = 4;
    unknown.position_valid = false;
    const auto by_radar =
        usvt::viz::place_tracks_by_radar({{{100.0, 100.0, 50.0, 50.0}, 3, 2}}, {own, unknown});
    REQUIRE(by_radar.size() == 1);
    CHECK(by_radar[0].id == 3);
    CHECK(by_radar[0].class_id == 2);
    CHECK(by_radar[0].x_m == 60.0);
    CHECK(by_radar[0].speed_mps == 2.5);
  }
}

TEST_CASE("frames written as PNG and video decode again", "[viz]") {
  const fs::path dir = fs::temp_directory_path() / "usvt_viz_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(10, 20, 30));
  usvt::viz::draw_boxes(frame, {{{20, 20, 50, 40}, 1, 2}}, usvt::viz::RenderStyle{});
  const cv::Mat pair = usvt::viz::side_by_side(frame, frame);
  CHECK(pair.size() == cv::Size(320, 120));
  const std::string png = (dir / "frame.png").string();
  REQUIRE(cv::imwrite(png, pair));
  const cv::Mat back = cv::imread(png);
  REQUIRE_FALSE(back.empty());
  CHECK(cv::norm(back, pair, cv::NORM_INF) == 0.0);

  usvt::viz::VideoSink sink;
  REQUIRE(sink.open((dir / "clip.mp4").string(), 10.0, pair.size()).is_ok());
  for (int i = 0; i < 5; ++i)
    REQUIRE(sink.write(pair).is_ok());
  sink.close();
  REQUIRE(fs::exists(sink.path()));
  cv::VideoCapture capture(sink.path());
  REQUIRE(capture.isOpened());
  cv::Mat decoded;
  CHECK(capture.read(decoded));
  CHECK(decoded.size() == pair.size());

  SECTION("a path that is not .mp4 gets Motion-JPEG in an .avi") {
    usvt::viz::VideoSink avi;
    REQUIRE(avi.open((dir / "clip.mkv").string(), 10.0, pair.size()).is_ok());
    CHECK(avi.fourcc() == "MJPG");
    CHECK(fs::path(avi.path()).extension() == ".avi");
    CHECK_FALSE(avi.fell_back());
    REQUIRE(avi.write(frame).is_ok());  // other sizes are resized to the video's
    avi.close();
    cv::VideoCapture again(avi.path());
    cv::Mat first;
    REQUIRE(again.read(first));
    CHECK(first.size() == pair.size());
  }
  SECTION("writing to a closed sink is an error") {
    usvt::viz::VideoSink closed;
    CHECK_FALSE(closed.write(pair).is_ok());
  }
  fs::remove_all(dir);
}

namespace {

// Radar x forward, y left, z up -> camera x right, y down, z forward; 1920x1080 px.
usvt::Calibration forward_camera() {
  usvt::Calibration c;
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  c.camera_matrix = {1000, 0, 960, 0, 1000, 540, 0, 0, 1};
  c.radar_to_camera = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  return c;
}

usvt::RadarPoint radar_point(float x, float y, float z) {
  usvt::RadarPoint p;
  p.x_m = x;
  p.y_m = y;
  p.z_m = z;
  p.range_m = std::sqrt(x * x + y * y + z * z);
  p.power_db = 10.0F;
  return p;
}

}  // namespace

TEST_CASE("radar points without u,v are projected with the calibration, the others kept", "[viz][radar]") {
  auto camera = usvt::geometry::CameraModel::from_calibration(forward_camera());
  REQUIRE(camera.has_value());
  std::vector<usvt::RadarPoint> points = {radar_point(10.0F, -1.0F, 0.5F), radar_point(-5.0F, 0.0F, 0.0F),
                                          radar_point(1.0F, 30.0F, 0.0F), radar_point(20.0F, 0.0F, 0.0F)};
  points[3].u_px = 12.0F;  // the file's own projection
  points[3].v_px = 34.0F;
  points[3].flags = usvt::kPointHasUv;
  SECTION("with a camera") {
    const usvt::viz::UvFill fill = usvt::viz::fill_missing_uv(points, &*camera);
    CHECK(fill.from_file == 1);
    CHECK(fill.projected == 1);
    CHECK(fill.behind_camera == 1);
    CHECK(fill.outside_image == 1);
    CHECK(fill.no_calibration == 0);
    // Radar (10, -1, 0.5) is camera (1, -0.5, 10).
    CHECK((points[0].flags & usvt::kPointHasUv) != 0);
    CHECK(points[0].u_px == Approx(1060.0F));
    CHECK(points[0].v_px == Approx(490.0F));
    CHECK((points[1].flags & usvt::kPointBehindCamera) != 0);
    CHECK((points[2].flags & usvt::kPointOutsideImage) != 0);
    CHECK(points[3].u_px == 12.0F);
    CHECK(points[3].v_px == 34.0F);
    CHECK(fill.summary() ==
          "4 radar points: 1 with the CSV's u,v, 1 projected with the calibration, 1 behind the camera, 1 "
          "outside the image");
    // Now drawn: the projected point and the file's point.
    cv::Mat image(1080, 1920, CV_8UC3, cv::Scalar(0, 0, 0));
    CHECK(usvt::viz::draw_radar_points(image, points, usvt::viz::RenderStyle{}) == 2);
  }
  SECTION("without a calibration the points are counted as skipped, with the reason") {
    const usvt::viz::UvFill fill =
        usvt::viz::fill_missing_uv(points, nullptr, "no calib/s.yaml or calib/s/000001.txt");
    CHECK(fill.from_file == 1);
    CHECK(fill.no_calibration == 3);
    CHECK(fill.summary() ==
          "4 radar points: 1 with the CSV's u,v, 3 skipped (no calibration: no calib/s.yaml or "
          "calib/s/000001.txt)");
  }
}

TEST_CASE("a sequence's camera comes from its calibration file, or an error naming the files",
          "[viz][radar]") {
  const fs::path root = fs::path(USVT_BINARY_DIR) / "test-scratch" / "viz" / "sequence_camera";
  fs::remove_all(root);
  const auto paths = usvt::dataset::SequencePaths::make(root.string(), usvt::dataset::Split::kTrain, "s");
  REQUIRE(paths.create_directories().is_ok());
  usvt::dataset::SeqInfo info;
  info.name = "s";
  info.seq_length = 1;
  info.im_width_px = 1920;
  info.im_height_px = 1080;
  auto missing = usvt::viz::sequence_camera(paths, info, 1);
  REQUIRE_FALSE(missing.has_value());
  CHECK_THAT(missing.status().message(), Catch::Contains("s.yaml"));
  fs::create_directories(paths.calib_txt_dir);
  REQUIRE(usvt::dataset::write_calibration_txt(paths.calib_txt(1), forward_camera()).is_ok());
  auto camera = usvt::viz::sequence_camera(paths, info, 1);
  REQUIRE(camera.has_value());
  CHECK(camera->project_radar_point({10.0, -1.0, 0.5}).u_px == Approx(1060.0));
  fs::remove_all(root);
}

namespace {

std::string run_stdout(const std::string& command) {
  std::string out;
  std::FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0)
    out.append(buffer, got);
  ::pclose(pipe);
  return out;
}

}  // namespace

TEST_CASE("usvt-viz projects a raw radar CSV and says when it cannot", "[viz][radar][cli]") {
  const fs::path root = fs::path(USVT_BINARY_DIR) / "test-scratch" / "viz" / "raw_radar";
  fs::remove_all(root);
  const std::string seq = "wide_river_day_clear";
  REQUIRE(std::system((std::string(USVT_SIM_EXE) + " --preset " + seq + " --seed 1 --frames 3 --width 320 " +
                       "--height 180 --threads 1 --quiet --out '" + root.string() + "' > /dev/null 2>&1")
                          .c_str()) == 0);
  // The sensor's CSV has no u, v: rewrite the scans without them.
  const auto paths = usvt::dataset::SequencePaths::make(root.string(), usvt::dataset::Split::kTrain, seq);
  const auto frames = usvt::dataset::radar_frames(paths);
  REQUIRE_FALSE(frames.empty());
  for (const std::uint32_t f : frames) {
    auto scan = usvt::dataset::read_radar_csv(paths.radar(f));
    REQUIRE(scan.has_value());
    for (auto& p : scan->points)
      p.flags = static_cast<std::uint16_t>(p.flags & ~usvt::kPointHasUv);
    REQUIRE(usvt::dataset::write_radar_csv(paths.radar(f), *scan).is_ok());
  }
  const std::string viz = std::string(USVT_VIZ_EXE) + " --dataset '" + root.string() + "' --seq " + seq +
                          " --out '" + (root / "frames").string() + "'";
  const std::string drawn = run_stdout(viz);
  CHECK_THAT(drawn, Catch::Contains("3 frame(s) rendered"));
  CHECK_THAT(drawn, Catch::Contains(", 0 problem(s)"));
  CHECK_THAT(drawn, Catch::Contains("projected with the calibration"));
  CHECK_THAT(drawn, !Catch::Contains("with the CSV's u,v"));

  fs::rename(root / "calib", root / "calib_gone");
  const std::string skipped = run_stdout(viz);
  CHECK_THAT(skipped, Catch::Contains("3 problem(s)"));
  CHECK_THAT(skipped, Catch::Contains("skipped (no calibration: no calibration for sequence '" + seq + "'"));
  fs::remove_all(root);
}
