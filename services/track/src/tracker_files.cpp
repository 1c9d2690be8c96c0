#include "tracker_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace usvt::track {

namespace {

constexpr char kMagic[] = "usvt-track-state 1\n";

Status io_error(const std::string& what, const std::string& path, int err) {
  return error(StatusCode::kIoError, path + ": " + what + ": " + std::strerror(err));
}

// write(2) until done, EINTR retried; the bytes written in `done`.
Status write_all(int fd, const char* data, std::size_t size, std::size_t& done, const std::string& path) {
  done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return io_error("write", path, errno);
    if (n == 0) return io_error("write", path, EIO);
    done += static_cast<std::size_t>(n);
  }
  return Status::ok();
}

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

Status fsync_directory(const std::string& path) {
  const std::string dir = directory_of(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return io_error("open the directory", dir, errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  return rc == 0 ? Status::ok() : io_error("fsync the directory", dir, err);
}

// The frame of the last complete row in `tail` (text ending with '\n'); 0 if none.
std::uint32_t last_row_frame(const std::string& tail) {
  if (tail.empty() || tail.back() != '\n') return 0;
  const auto start = tail.find_last_of('\n', tail.size() - 2);
  const std::string row = tail.substr(start == std::string::npos ? 0 : start + 1);
  char* end = nullptr;
  const unsigned long frame = std::strtoul(row.c_str(), &end, 10);
  return end != row.c_str() && *end == ',' && frame <= 0xFFFFFFFFul ? static_cast<std::uint32_t>(frame) : 0;
}

// Cuts a partial last line (text after the last '\n') and reads the last complete row's frame.
Status repair_tail(int fd, const std::string& path, std::uint64_t& cut, std::uint32_t& last_frame) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return io_error("fstat", path, errno);
  const auto size = static_cast<std::size_t>(st.st_size);
  const std::size_t window = size < 65536 ? size : 65536;
  std::string tail(window, '\0');
  const ssize_t n = ::pread(fd, tail.data(), window, static_cast<off_t>(size - window));
  if (n != static_cast<ssize_t>(window)) return io_error("read the end", path, n < 0 ? errno : EIO);
  const auto newline = tail.find_last_of('\n');
  if (newline == std::string::npos && window < size) return Status::ok();  // a 64 KiB line: not ours
  const std::size_t keep = newline == std::string::npos ? 0 : newline + 1;
  cut = window - keep;
  if (cut > 0 && ::ftruncate(fd, static_cast<off_t>(size - cut)) != 0)
    return io_error("cut a torn last line", path, errno);
  tail.resize(keep);
  last_frame = last_row_frame(tail);
  return Status::ok();
}

}  // namespace

TracksFile::TracksFile(std::string path, int fd, std::int64_t now_ns)
    : path_(std::move(path)), fd_(fd), last_sync_ns_(now_ns) {}

TracksFile::TracksFile(TracksFile&& other) noexcept {
  *this = std::move(other);
}

TracksFile& TracksFile::operator=(TracksFile&& other) noexcept {
  if (this == &other) return *this;
  if (fd_ >= 0) ::close(fd_);
  path_ = std::move(other.path_);
  fd_ = std::exchange(other.fd_, -1);
  pending_ = std::move(other.pending_);
  pending_rows_ = other.pending_rows_;
  last_sync_ns_ = other.last_sync_ns_;
  dirty_ = other.dirty_;
  last_frame_at_open_ = other.last_frame_at_open_;
  counters_ = other.counters_;
  return *this;
}

TracksFile::~TracksFile() {
  if (fd_ >= 0) ::close(fd_);
}

Expected<TracksFile> TracksFile::open(const std::string& path, bool fresh, std::int64_t now_ns) {
  const int flags = O_CREAT | O_CLOEXEC | (fresh ? O_WRONLY | O_TRUNC : O_RDWR | O_APPEND);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) return io_error(fresh ? "create" : "open to append", path, errno);
  TracksFile file(path, fd, now_ns);
  if (!fresh) {
    USVT_RETURN_IF_ERROR(repair_tail(fd, path, file.counters_.torn_bytes_cut, file.last_frame_at_open_));
  }
  return file;
}

Status TracksFile::write_pending() {
  if (pending_.empty()) return Status::ok();
  std::size_t done = 0;
  const Status s = write_all(fd_, pending_.data(), pending_.size(), done, path_);
  if (done > 0) dirty_ = true;
  if (s.is_ok()) {
    counters_.rows_written += pending_rows_;
    pending_.clear();
    pending_rows_ = 0;
    return s;
  }
  ++counters_.write_errors;
  // Keep the unwritten text from its first unwritten line's start: rows are counted whole.
  std::size_t rows_done = 0;
  for (std::size_t i = 0; i < done; ++i)
    rows_done += pending_[i] == '\n' ? 1 : 0;
  counters_.rows_written += rows_done;
  pending_rows_ -= rows_done;
  pending_.erase(0, done);
  if (pending_.size() > kMaxPendingBytes) {
    counters_.rows_dropped += pending_rows_;
    pending_.clear();
    pending_rows_ = 0;
  }
  return s;
}

Status TracksFile::fsync_now(std::int64_t now_ns) {
  last_sync_ns_ = now_ns;
  if (!dirty_) return Status::ok();
  if (::fsync(fd_) != 0) {
    ++counters_.fsync_errors;
    return io_error("fsync", path_, errno);
  }
  dirty_ = false;
  ++counters_.fsyncs;
  return Status::ok();
}

Status TracksFile::append(const std::vector<dataset::TrackRow>& rows, std::int64_t now_ns) {
  if (!rows.empty()) {
    pending_ += dataset::format_tracks(rows);
    pending_rows_ += rows.size();
  }
  USVT_RETURN_IF_ERROR(write_pending());
  if (now_ns - last_sync_ns_ >= kSyncPeriodNs) return fsync_now(now_ns);
  return Status::ok();
}

Status TracksFile::sync(std::int64_t now_ns) {
  USVT_RETURN_IF_ERROR(write_pending());
  return fsync_now(now_ns);
}

std::vector<std::uint8_t> encode_state(const TrackerState& state) {
  const auto clean = [](std::string s) {
    for (char& c : s)
      if (c == '\n') c = ' ';
    return s;
  };
  const std::string head = std::string(kMagic) + "run " + clean(state.run_id) + "\nsequence " +
                           clean(state.sequence) + "\nframe " + std::to_string(state.frame) + "\nstamp " +
                           std::to_string(state.stamp_ns) + "\n\n";
  std::vector<std::uint8_t> out(head.begin(), head.end());
  out.insert(out.end(), state.snapshot.begin(), state.snapshot.end());
  return out;
}

Expected<TrackerState> decode_state(const std::vector<std::uint8_t>& bytes) {
  TrackerState state;
  const std::size_t magic = sizeof kMagic - 1;
  if (bytes.size() < magic || std::memcmp(bytes.data(), kMagic, magic) != 0) {
    state.enveloped = false;
    state.snapshot = bytes;
    return state;
  }
  const std::string text(bytes.begin(), bytes.end());
  const auto end = text.find("\n\n", magic - 1);
  if (end == std::string::npos) return error(StatusCode::kParseError, "state envelope without its end");
  bool have_frame = false;
  for (std::size_t at = magic; at < end + 1;) {
    const auto nl = text.find('\n', at);
    const std::string line = text.substr(at, nl - at);
    at = nl + 1;
    const auto space = line.find(' ');
    const std::string key = line.substr(0, space),
                      value = space == std::string::npos ? "" : line.substr(space + 1);
    if (key == "run") {
      state.run_id = value;
    } else if (key == "sequence") {
      state.sequence = value;
    } else if (key == "frame") {
      char* stop = nullptr;
      const unsigned long frame = std::strtoul(value.c_str(), &stop, 10);
      have_frame = !value.empty() && *stop == '\0' && frame <= 0xFFFFFFFFul;
      state.frame = static_cast<std::uint32_t>(frame);
    } else if (key == "stamp") {
      char* stop = nullptr;
      state.stamp_ns = std::strtoll(value.c_str(), &stop, 10);
      if (value.empty() || *stop != '\0') return error(StatusCode::kParseError, "state envelope: bad stamp");
    } else if (!key.empty()) {
      return error(StatusCode::kParseError, "state envelope: unknown field '" + key + "'");
    }
  }
  if (!have_frame) return error(StatusCode::kParseError, "state envelope: no valid frame");
  state.snapshot.assign(bytes.begin() + static_cast<std::ptrdiff_t>(end + 2), bytes.end());
  return state;
}

Expected<std::optional<std::vector<std::uint8_t>>> read_whole_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 && errno == ENOENT) return std::optional<std::vector<std::uint8_t>>();
  if (fd < 0) return io_error("open", path, errno);
  std::vector<std::uint8_t> bytes;
  std::uint8_t buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return io_error("read", path, err);
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  ::close(fd);
  return std::optional<std::vector<std::uint8_t>>(std::move(bytes));
}

Status replace_file(const std::string& path, const std::vector<std::uint8_t>& bytes, bool durable) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return io_error("create", tmp, errno);
  std::size_t done = 0;
  Status s = write_all(fd, reinterpret_cast<const char*>(bytes.data()), bytes.size(), done, tmp);
  if (s.is_ok() && durable && ::fsync(fd) != 0) s = io_error("fsync", tmp, errno);
  if (::close(fd) != 0 && s.is_ok()) s = io_error("close", tmp, errno);
  if (s.is_ok() && std::rename(tmp.c_str(), path.c_str()) != 0) s = io_error("rename to " + path, tmp, errno);
  if (!s.is_ok()) {
    (void)::unlink(tmp.c_str());
    return s;
  }
  return durable ? fsync_directory(path) : Status::ok();
}

Expected<std::string> move_aside(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return std::string();
    return io_error("stat", path, errno);
  }
  for (int n = 1; n < 10000; ++n) {
    const std::string target = path + "." + std::to_string(n);
    if (::stat(target.c_str(), &st) == 0) continue;
    if (std::rename(path.c_str(), target.c_str()) != 0) return io_error("rename to " + target, path, errno);
    return target;
  }
  return error(StatusCode::kIoError, path + ": no free name " + path + ".N to move it aside");
}

StartDecision decide_start(const Expected<std::optional<std::vector<std::uint8_t>>>& file,
                           const std::string& run_id) {
  using Mode = StartDecision::Mode;
  StartDecision d;
  if (!file) return {Mode::kFreshKeepOld, file.status().message(), {}};
  if (!file->has_value()) return {Mode::kFresh, "no state file", {}};
  auto state = decode_state(**file);
  if (!state) return {Mode::kFreshKeepOld, state.status().message(), {}};
  if (!run_id.empty() && state->run_id != run_id) {
    d.mode = Mode::kFresh;
    d.why = state->enveloped && !state->run_id.empty() ? "the state file is of run " + state->run_id
                                                       : "the state file names no run";
    return d;
  }
  d.mode = Mode::kResume;
  d.state = std::move(*state);
  return d;
}

}  // namespace usvt::track
