#pragma once
// Status and Expected: the error-return types of usvt. Every fallible call returns one and the caller must
// look.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace usvt {

enum class StatusCode {
  kOk,
  kInvalidArgument,  // bad input: a malformed row, an out-of-range value
  kNotFound,         // missing file, topic or key
  kParseError,       // a file that is not in the expected format
  kIoError,          // read/write failure
  kDdsError,         // a Cyclone DDS call failed; message carries dds_strretcode()
  kTimeout,
  kUnsupported,
  kCancelled,  // shutdown requested
  kInternal,
};

const char* to_string(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status ok() { return {}; }

  [[nodiscard]] bool is_ok() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return is_ok(); }
  [[nodiscard]] StatusCode code() const { return code_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  // "parse error: radar/s1/000001.csv:3: ..." style text.
  [[nodiscard]] std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status error(StatusCode code, std::string message) {
  return {code, std::move(message)};
}

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : storage_(std::move(value)) {}         // NOLINT(google-explicit-constructor)
  Expected(Status status) : storage_(std::move(status)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool has_value() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return has_value(); }

  T& value() & { return std::get<T>(storage_); }
  const T& value() const& { return std::get<T>(storage_); }
  T&& value() && { return std::get<T>(std::move(storage_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // The error; Status::ok() when a value is held.
  [[nodiscard]] Status status() const { return has_value() ? Status::ok() : std::get<Status>(storage_); }

 private:
  std::variant<T, Status> storage_;
};

}  // namespace usvt

// Returns from the enclosing function if the Status expression is not ok.
#define USVT_RETURN_IF_ERROR(expr)                          \
  do {                                                      \
    ::usvt::Status usvt_status_tmp_ = (expr);               \
    if (!usvt_status_tmp_.is_ok()) return usvt_status_tmp_; \
  } while (false)
