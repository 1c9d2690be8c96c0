#pragma once
// seqinfo.ini of a MOT-challenge sequence:
//   [Sequence]
//   name=<seq>  imDir=img1  frameRate=30  seqLength=600  imWidth=1920  imHeight=1080  imExt=.jpg
// Keys are matched ignoring case, spaces, '_' and '-' (seqLength, SeqLength, "seq length", seq_length), '='
// or ':' separates key and value (as Python's configparser), whitespace and CRLF are tolerated, unknown keys
// are kept in `extra`.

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
// (name, frameRate, seqLength; the message lists the keys that were not recognised); imDir/imExt/imWidth/
// imHeight default as above when absent. frameRate must be > 0.
Expected<SeqInfo> parse_seqinfo(std::string_view text, const std::string& source);
// kNotFound naming the path if the file cannot be opened.
Expected<SeqInfo> read_seqinfo(const std::string& path);

// A [Sequence] key as matched: lower case without spaces, tabs, '_' and '-' ("Seq Length" -> "seqlength").
std::string seqinfo_key(std::string_view key);
// Position of the key/value separator of a line ('=' or ':', whichever comes first), npos if none.
std::size_t seqinfo_separator(std::string_view line);

std::string format_seqinfo(const SeqInfo& info);
Status write_seqinfo(const std::string& path, const SeqInfo& info);

}  // namespace usvt::dataset
