// XCDR2 <-> XCDR1 re-encoding (usvt/record/xcdr.hpp) on bytes laid out by hand from the XTypes rules.
#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <vector>

#include "usvt/record/xcdr.hpp"

namespace {

namespace bus = usvt::bus;
using usvt::record::CdrVersion;
using Bytes = std::vector<std::uint8_t>;

bus::TypePtr primitive(bus::TypeKind kind) {
  auto t = std::make_shared<bus::Type>();
  t->kind = kind;
  return t;
}

// @final struct Inner { uint16 x; double y; };
// @appendable struct Outer { uint8 a; double d; sequence<Inner> items; string s; };
bus::TypePtr outer_type(bus::Extensibility outer = bus::Extensibility::kAppendable) {
  auto inner = std::make_shared<bus::Type>();
  inner->kind = bus::TypeKind::kStruct;
  inner->name = "t::Inner";
  inner->members = {{"x", 0, false, false, primitive(bus::TypeKind::kUInt16)},
                    {"y", 1, false, false, primitive(bus::TypeKind::kFloat64)}};
  auto seq = std::make_shared<bus::Type>();
  seq->kind = bus::TypeKind::kSequence;
  seq->element = inner;
  auto t = std::make_shared<bus::Type>();
  t->kind = bus::TypeKind::kStruct;
  t->name = "t::Outer";
  t->extensibility = outer;
  t->members = {{"a", 0, false, false, primitive(bus::TypeKind::kUInt8)},
                {"d", 1, false, false, primitive(bus::TypeKind::kFloat64)},
                {"items", 2, false, false, seq},
                {"s", 3, false, false, primitive(bus::TypeKind::kString)}};
  return t;
}

void put_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i)
    b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u16(Bytes& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_f64(Bytes& b, std::size_t at, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  for (std::size_t i = 0; i < 8; ++i)
    b[at + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}
void put_hi(Bytes& b, std::size_t at) {
  put_u32(b, at, 3);
  b[at + 4] = 'h';
  b[at + 5] = 'i';
}

// Outer{a 7, d 1.5, items [{1, 2.5}, {2, -4}], s "hi"} as Cyclone writes it: D_CDR2_LE, a DHEADER before the
// struct and before the sequence of structs, 8-byte values aligned to 4; 55 payload bytes + 1 padding.
Bytes outer_xcdr2() {
  Bytes b(4 + 56, 0);
  b[1] = 0x09;
  b[3] = 0x01;               // one padding byte
  const std::size_t p = 4;   // payload origin
  put_u32(b, p + 0, 51);     // DHEADER of Outer: bytes 4..54
  b[p + 4] = 7;              // a
  put_f64(b, p + 8, 1.5);    // d (aligned to 4)
  put_u32(b, p + 16, 28);    // DHEADER of items: count + 2 x 12 bytes
  put_u32(b, p + 20, 2);     // count
  put_u16(b, p + 24, 1);     // items[0].x
  put_f64(b, p + 28, 2.5);   // items[0].y
  put_u16(b, p + 36, 2);     // items[1].x
  put_f64(b, p + 40, -4.0);  // items[1].y
  put_hi(b, p + 48);         // s
  return b;
}

// The same value as XCDR1 (CDR_LE): no DHEADERs, 8-byte values aligned to 8.
Bytes outer_xcdr1() {
  Bytes b(4 + 56, 0);
  b[1] = 0x01;
  b[3] = 0x01;
  const std::size_t p = 4;
  b[p + 0] = 7;
  put_f64(b, p + 8, 1.5);
  put_u32(b, p + 16, 2);
  put_u16(b, p + 20, 1);
  put_f64(b, p + 24, 2.5);
  put_u16(b, p + 32, 2);
  put_f64(b, p + 40, -4.0);
  put_hi(b, p + 48);
  return b;
}

}  // namespace

TEST_CASE("an appendable struct holding a sequence of structs loses its DHEADERs in XCDR1",
          "[record][xcdr]") {
  const Bytes in = outer_xcdr2();
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(), CdrVersion::kXcdr1);
  REQUIRE(out);
  CHECK(*out == outer_xcdr1());
}

TEST_CASE("XCDR1 converts back to exactly the XCDR2 bytes", "[record][xcdr]") {
  const Bytes in = outer_xcdr1();
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(), CdrVersion::kXcdr2);
  REQUIRE(out);
  CHECK(*out == outer_xcdr2());
}

TEST_CASE("a final top-level type gets the CDR2 identifier and no struct DHEADER", "[record][xcdr]") {
  Bytes in = outer_xcdr1();
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(bus::Extensibility::kFinal),
                                               CdrVersion::kXcdr2);
  REQUIRE(out);
  CHECK((*out)[1] == 0x07);
  // a, d at 4, items' DHEADER at 12: the struct itself has none.
  std::uint32_t dheader = 0;
  std::memcpy(&dheader, out->data() + 4 + 12, 4);
  CHECK(dheader == 28);
}

TEST_CASE("a sample already in the target version is copied", "[record][xcdr]") {
  const Bytes in = outer_xcdr1();
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(), CdrVersion::kXcdr1);
  REQUIRE(out);
  CHECK(*out == in);
}

TEST_CASE("a truncated sample is refused with its offset", "[record][xcdr]") {
  Bytes in = outer_xcdr2();
  in.resize(4 + 30);
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(), CdrVersion::kXcdr1);
  REQUIRE_FALSE(out);
  CHECK(out.status().code() == usvt::StatusCode::kParseError);
  CHECK(out.status().to_string().find("offset") != std::string::npos);
}

TEST_CASE("members appended by a newer writer are refused rather than dropped", "[record][xcdr]") {
  Bytes in = outer_xcdr2();
  in.resize(4 + 60, 0);
  in[3] = 0x00;
  put_u32(in, 4, 51 + 4);  // four more bytes in the struct than this version of the type has
  const auto out = usvt::record::transcode_cdr(in.data(), in.size(), *outer_type(), CdrVersion::kXcdr1);
  REQUIRE_FALSE(out);
  CHECK(out.status().to_string().find("newer writer") != std::string::npos);
}

TEST_CASE("mutable types and parameter lists are not transcoded", "[record][xcdr]") {
  const auto mutable_type = outer_type(bus::Extensibility::kMutable);
  CHECK_FALSE(usvt::record::can_transcode(*mutable_type));
  CHECK(usvt::record::can_transcode(*outer_type()));
  const Bytes in = outer_xcdr2();
  const auto refused = usvt::record::transcode_cdr(in.data(), in.size(), *mutable_type, CdrVersion::kXcdr1);
  REQUIRE_FALSE(refused);
  CHECK(refused.status().code() == usvt::StatusCode::kUnsupported);
  Bytes pl = in;
  pl[1] = 0x0b;  // PL_CDR2_LE
  CHECK(usvt::record::cdr_version(pl.data(), pl.size()).status().code() == usvt::StatusCode::kUnsupported);
  const Bytes short_sample = {0x00, 0x09};
  CHECK(usvt::record::cdr_version(short_sample.data(), short_sample.size()).status().code() ==
        usvt::StatusCode::kParseError);
}
