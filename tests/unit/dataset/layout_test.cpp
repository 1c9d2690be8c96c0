#include <filesystem>

#include <catch2/catch.hpp>

#include "test_util.hpp"
#include "usvt/dataset/calibration_io.hpp"
#include "usvt/dataset/layout.hpp"
#include "usvt/dataset/radar_csv.hpp"

using namespace usvt;
using namespace usvt::dataset;

TEST_CASE("sequence paths follow the USVTrack layout", "[dataset][layout]") {
  const SequencePaths p = SequencePaths::make("/data/usvtrack", Split::kTest, "canal-03");
  CHECK(p.seqinfo == "/data/usvtrack/images/test/canal-03/seqinfo.ini");
  CHECK(p.image(7) == "/data/usvtrack/images/test/canal-03/img1/000007.jpg");
  CHECK(p.gt == "/data/usvtrack/images/test/canal-03/gt/gt.txt");
  CHECK(p.det == "/data/usvtrack/images/test/canal-03/det/det.txt");
  CHECK(p.radar(12) == "/data/usvtrack/radar/canal-03/000012.csv");
  CHECK(p.gps == "/data/usvtrack/gps/canal-03.csv");
  CHECK(p.imu == "/data/usvtrack/imu/canal-03.csv");
  CHECK(p.calib_yaml == "/data/usvtrack/calib/canal-03.yaml");
  CHECK(p.calib_txt(1) == "/data/usvtrack/calib/canal-03/000001.txt");
  CHECK(p.timestamps == "/data/usvtrack/images/test/canal-03/img1/timestamps.csv");
  CHECK(frame_file_stem(1234567) == "1234567");
  SeqInfo info;
  info.im_dir = "frames";
  info.im_ext = ".png";
  CHECK(p.image_in(info, 3) == "/data/usvtrack/images/test/canal-03/frames/000003.png");
}

TEST_CASE("a dataset on disk is listed and its files found", "[dataset][layout]") {
  const std::string root = testing::scratch_dir("layout_dataset");
  SeqInfo info;
  info.name = "lake-01";
  info.frame_rate_hz = 10.0;
  info.seq_length = 5;
  info.im_width_px = 640;
  info.im_height_px = 480;
  const SequencePaths train = SequencePaths::make(root, Split::kTrain, "lake-01");
  const SequencePaths test = SequencePaths::make(root, Split::kTest, "dock-02");
  for (const auto& paths : {train, test}) {
    REQUIRE(paths.create_directories().is_ok());
    info.name = paths.name;
    REQUIRE(write_seqinfo(paths.seqinfo, info).is_ok());
  }
  std::filesystem::create_directories(root + "/images/train/not-a-sequence");
  RadarScan scan;
  REQUIRE(write_radar_csv(train.radar(1), scan).is_ok());
  REQUIRE(write_radar_csv(train.radar(3), scan).is_ok());
  REQUIRE(write_file_bytes(train.radar_dir + "/notes.txt", {'x'}).is_ok());

  auto dataset = Dataset::open(root);
  REQUIRE(dataset.has_value());
  REQUIRE(dataset->sequences().size() == 2);
  CHECK(dataset->sequences(Split::kTrain).at(0).name == "lake-01");
  CHECK(dataset->sequences(Split::kTest).at(0).name == "dock-02");
  REQUIRE(dataset->sequence("dock-02").has_value());
  CHECK(dataset->sequence("nope").status().code() == StatusCode::kNotFound);
  CHECK(dataset->sequence("nope").status().message() ==
        "no sequence 'nope' under '" + root + "/images/{train,test}'");
  // A folder without seqinfo.ini is not a sequence, and asking for it names the missing file.
  const std::string no_seqinfo =
      (std::filesystem::path(root) / "images/train/not-a-sequence/seqinfo.ini").string();
  CHECK(dataset->missing_seqinfo() == std::vector<std::string>{no_seqinfo});
  const auto incomplete = dataset->sequence("not-a-sequence");
  REQUIRE_FALSE(incomplete.has_value());
  CHECK(incomplete.status().code() == StatusCode::kNotFound);
  CHECK(incomplete.status().message() == "sequence 'not-a-sequence': '" + no_seqinfo +
                                             "' is missing (the folder exists, but a sequence needs its "
                                             "seqinfo.ini)");
  CHECK(radar_frames(train) == std::vector<std::uint32_t>{1, 3});
  CHECK(radar_frames(test).empty());

  SECTION("a missing root is kNotFound") {
    auto none = Dataset::open(root + "/absent");
    REQUIRE_FALSE(none.has_value());
    CHECK(none.status().code() == StatusCode::kNotFound);
  }
  SECTION("calibration: YAML preferred, text per frame as fallback, size from seqinfo") {
    auto missing = load_calibration(train, info);
    REQUIRE_FALSE(missing.has_value());
    CHECK(missing.status().code() == StatusCode::kNotFound);
    CHECK(missing.status().message().find(train.calib_yaml) != std::string::npos);

    Calibration c;
    c.camera_matrix = {500, 0, 320, 0, 500, 240, 0, 0, 1};
    c.radar_to_camera = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    std::filesystem::create_directories(train.calib_txt_dir);
    REQUIRE(write_calibration_txt(train.calib_txt(2), c).is_ok());
    auto from_txt = load_calibration(train, info, 1);  // frame 1 has none: lowest numbered file is used
    REQUIRE(from_txt.has_value());
    CHECK(from_txt->camera_matrix[0] == 500.0);
    CHECK(from_txt->image_width_px == 640);
    CHECK(from_txt->image_height_px == 480);

    c.camera_matrix[0] = 600;
    c.image_width_px = 1920;
    c.image_height_px = 1080;
    REQUIRE(write_calibration_yaml(train.calib_yaml, c).is_ok());
    auto from_yaml = load_calibration(train, info, 2);
    REQUIRE(from_yaml.has_value());
    CHECK(from_yaml->camera_matrix[0] == 600.0);
    CHECK(from_yaml->image_width_px == 1920);
  }
  SECTION("camera timestamps: derived from frameRate, or read from img1/timestamps.csv") {
    auto derived = camera_timestamps(train, info, 1000);
    REQUIRE(derived.has_value());
    CHECK(*derived == std::vector<std::int64_t>{1000, 100001000, 200001000, 300001000, 400001000});

    REQUIRE(write_camera_timestamps(train.timestamps, {5, 105, 205, 305, 405}).is_ok());
    auto read = camera_timestamps(train, info);
    REQUIRE(read.has_value());
    CHECK(*read == std::vector<std::int64_t>{5, 105, 205, 305, 405});

    REQUIRE(write_file_bytes(train.timestamps, std::vector<std::uint8_t>{}).is_ok());
    const std::string gappy = "frame,timestamp_ns\n2,1000000000\n4,bad\n9,5\n";
    REQUIRE(
        write_file_bytes(train.timestamps, std::vector<std::uint8_t>(gappy.begin(), gappy.end())).is_ok());
    ParseReport report;
    auto filled = camera_timestamps(train, info, 0, &report);
    REQUIRE(filled.has_value());
    CHECK(*filled == std::vector<std::int64_t>{900000000, 1000000000, 1100000000, 1200000000, 1300000000});
    CHECK(report.bad_rows() == 2);
    REQUIRE(report.messages().size() == 2);
    CHECK(report.messages()[0] == train.timestamps + ":3: timestamp_ns: 'bad' is not an integer");
    CHECK(report.messages()[1] == train.timestamps + ":4: frame 9 beyond seqLength 5");
  }
  SECTION("camera frames are read as bytes") {
    const std::vector<std::uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xD9};
    REQUIRE(write_file_bytes(train.image(2), jpeg).is_ok());
    auto frame = read_camera_frame(train, info, 2, 77);
    REQUIRE(frame.has_value());
    CHECK(frame->data == jpeg);
    CHECK(frame->stamp_ns == 77);
    CHECK(frame->width_px == 640);
    auto absent = read_camera_frame(train, info, 3, 0);
    REQUIRE_FALSE(absent.has_value());
    CHECK(absent.status().code() == StatusCode::kNotFound);
  }
}
