#include "usvt/record/raw_cdr.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#include "usvt/dds/entity.hpp"

namespace usvt::record {

namespace {

// A serdata that only holds bytes; Cyclone's dds_writecdr re-creates it in the writer's type through
// to_ser_ref + from_ser_iov when the types differ (ddsi_serdata_ref_as_type).
struct CarrierSerdata {
  ddsi_serdata c;
  std::vector<std::uint8_t> bytes;
};

CarrierSerdata* carrier(const ddsi_serdata* d) {
  return reinterpret_cast<CarrierSerdata*>(const_cast<ddsi_serdata*>(d));
}

uint32_t carrier_size(const ddsi_serdata* d) {
  return static_cast<uint32_t>(carrier(d)->bytes.size());
}

bool carrier_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  return a == b;
}

void carrier_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, carrier(d)->bytes.data() + off, sz);
}

ddsi_serdata* carrier_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = carrier(d)->bytes.data() + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void carrier_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) {
  ddsi_serdata_unref(d);
}

void carrier_free(ddsi_serdata* d) {
  delete carrier(d);
}

size_t carrier_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  const int n = std::snprintf(buf, size, "(%zu raw bytes)", carrier(d)->bytes.size());
  return n < 0 ? 0 : static_cast<size_t>(n);
}

void carrier_type_free(ddsi_sertype*) {}  // static lifetime

bool carrier_type_equal(const ddsi_sertype* a, const ddsi_sertype* b) {
  return a == b;
}

uint32_t carrier_type_hash(const ddsi_sertype*) {
  return 0x75737674U;
}

ddsi_serdata_ops make_serdata_ops() {
  ddsi_serdata_ops ops{};
  ops.eqkey = carrier_eqkey;
  ops.get_size = carrier_size;
  ops.to_ser = carrier_to_ser;
  ops.to_ser_ref = carrier_to_ser_ref;
  ops.to_ser_unref = carrier_to_ser_unref;
  ops.free = carrier_free;
  ops.print = carrier_print;
  return ops;
}

ddsi_sertype_ops make_sertype_ops() {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;
  ops.free = carrier_type_free;
  ops.equal = carrier_type_equal;
  ops.hash = carrier_type_hash;
  return ops;
}

const ddsi_sertype* carrier_type() {
  static const ddsi_serdata_ops serdata_ops = make_serdata_ops();
  static const ddsi_sertype_ops sertype_ops = make_sertype_ops();
  static ddsi_sertype type{};
  static const bool initialised = [] {
    ddsi_sertype_init(&type, "usvt::record::raw", &sertype_ops, &serdata_ops, true);
    return true;
  }();
  (void)initialised;
  return &type;
}

}  // namespace

Status write_raw_cdr(dds_entity_t writer, const std::uint8_t* data, std::size_t size) {
  if (size < 4) return error(StatusCode::kInvalidArgument, "raw CDR sample shorter than its 4-byte header");
  auto* d = new (std::nothrow) CarrierSerdata();
  if (d == nullptr) return error(StatusCode::kInternal, "out of memory for a raw sample");
  ddsi_serdata_init(&d->c, carrier_type(), SDK_DATA);
  d->bytes.assign(data, data + size);
  // dds_writecdr consumes the reference ddsi_serdata_init gave us, in all paths.
  const dds_return_t rc = dds_writecdr(writer, &d->c);
  if (rc != DDS_RETCODE_OK) return dds::dds_error(rc, "write raw sample");
  return Status::ok();
}

}  // namespace usvt::record
