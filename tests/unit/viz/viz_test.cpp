#include <catch2/catch.hpp>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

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
