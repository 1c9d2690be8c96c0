#pragma once
// seqinfo.ini of a MOT-challenge sequence:
//   [Sequence]
//   name=<seq>  imDir=img1  frameRate=30  seqLength=600  imWidth=1920  imHeight=1080  imExt=.jpg
// Keys are matched case-insensitively, whitespace and CRLF are tolerated, unknown keys are kept in `extra`.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::dataset {

struct SeqInfo {
  std::string name;
  std::string im_dir = "img1";
  double frame_rate_hz = 30.0;
  std::uint32_t seq_length = 0;  // frames
  std::uint32_t im_width_px = 0;
  std::uint32_t im_height_px = 0;
  std::string im_ext = ".jpg";
  std::vector<std::pair<std::string, std::string>> extra;  // other keys of [Sequence], in file order
};

// kParseError "source:line: what" for a malformed line, a missing [Sequence] section or missing required key
// (name, frameRate, seqLength); imDir/imExt/imWidth/imHeight default as above when absent.
// frameRate must be > 0.
Expected<SeqInfo> parse_seqinfo(std::string_view text, const std::string& source);
// kNotFound naming the path if the file cannot be opened.
Expected<SeqInfo> read_seqinfo(const std::string& path);

std::string format_seqinfo(const SeqInfo& info);
Status write_seqinfo(const std::string& path, const SeqInfo& info);

}  // namespace usvt::dataset
